#pragma once
// Populations of the two compartments and the traffic through the window (paper Fig. 5, 8):
// N_1, N_2 = N - N_1, eps_1 = (N_1 - N/2)/N, and every crossing of a particle centre
// through the divider plane, per direction. A particle belongs to compartment 1 while its
// centre has y < y_divider. A crossing outside the window means a particle went through the
// solid plate: the run stops (ContainmentError).
#include <cstdint>
#include <vector>

#include "analysis/segregation.hpp"
#include "engine/observer.hpp"
#include "geometry/divider_plate.hpp"
#include "measure/time_series.hpp"

namespace granseg {

class CompartmentCounter : public Observer, public TimeSeriesColumns {
 public:
  // tolerance: how far outside the opening (in x or z) a crossing centre may be, to allow
  // for the step's finite motion.
  CompartmentCounter(double divider_y, Rect2 opening, double tolerance);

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
  double y0_;
  Rect2 opening_;
  double tol_;
  std::size_t n_ = 0;
  std::vector<std::uint8_t> in_second_;  // 1 while the centre has y >= y0
  std::int64_t n1_ = 0, n1_initial_ = 0;
  std::uint64_t c12_ = 0, c21_ = 0;
  std::uint64_t c12_row_ = 0, c21_row_ = 0;  // at the last row
  double t_row_ = 0.0;
  std::vector<double> t_, eps1_;
};

}  // namespace granseg
