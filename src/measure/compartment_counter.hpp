#pragma once
// Populations of the two compartments and the traffic through the window (paper Fig. 5, 8):
// N_1, N_2 = N - N_1, eps_1 = (N_1 - N/2)/N, and every crossing of a particle centre
// through the divider plane, per direction (System::plate_crossings). A particle belongs to
// compartment 1 while its centre is below the divider (DividerPlate::upper_side). A crossing
// outside the window is the containment guard's to catch, not this counter's.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "analysis/segregation.hpp"
#include "engine/observer.hpp"
#include "geometry/divider_plate.hpp"
#include "measure/time_series.hpp"

namespace granseg {

class CompartmentCounter : public Observer, public TimeSeriesColumns {
 public:
  // plate_name: the divider plate (DividerPlate::name) that separates the compartments.
  explicit CompartmentCounter(std::string plate_name);

  void start(const System& s) override;
  void after_step(const System& s) override;
  void write_summary(nlohmann::json& summary) const override;

  void column_names(std::vector<std::string>& names) const override;
  void sample(const System& s, std::vector<double>& values) override;

  std::int64_t n1() const { return n1_; }
  std::int64_t n1_initial() const { return n1_initial_; }
  std::uint64_t crossings_12() const { return c12_; }
  std::uint64_t crossings_21() const { return c21_; }
  // eps_1 as sampled at every time-series row, and the analysis of it.
  const std::vector<double>& sample_times() const { return t_; }
  const std::vector<double>& eps1_samples() const { return eps1_; }
  SegregationResult segregation() const;

  void checkpoint(StateArchive& archive) override;
  void resume(const System& s) override;

 private:
  std::string plate_name_;
  std::uint32_t plate_ = 0;  // its index in System::plates(), looked up at start and resume
  std::size_t n_ = 0;
  std::int64_t n1_ = 0, n1_initial_ = 0;
  std::uint64_t c12_ = 0, c21_ = 0;
  std::uint64_t c12_row_ = 0, c21_row_ = 0;  // at the last row
  double t_row_ = 0.0;
  std::vector<double> t_, eps1_;
};

// A finished run's summary whose segregation block was written under other rules than
// kSegregationRulesVersion: the block analysed again from the run's timeseries.csv (eps_1 from
// its N_1 and N_2 columns, exactly as sampled; the crossings from its last row; the times
// snapped back to multiples of summary.json's dt where every row lies within a quarter step of
// one, so that the block equals the one the run itself would write), marked
// "reanalyzed_from": "timeseries.csv" and "reanalyzed_times": "step times" (or "as written").
// A time series that cannot be read or analysed leaves the block as it was, with
// "refresh_error" saying why (once). Returns whether the summary
// changed; false for a summary without a segregation block or one under the current rules.
bool refresh_segregation(const std::filesystem::path& run_dir, nlohmann::json& summary);

}  // namespace granseg
