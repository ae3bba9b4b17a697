#pragma once
// Energy columns of timeseries.csv. The balance column is
//   KE_trans + KE_rot + elastic + potential - (work by walls - dissipated),
// constant in exact dynamics; its drift from t = 0 measures the integration error.
#include "engine/observer.hpp"
#include "measure/time_series.hpp"

namespace granseg {

class EnergyBudget : public Observer, public TimeSeriesColumns {
 public:
  void start(const System& s) override;
  void after_step(const System& s) override;

  void column_names(std::vector<std::string>& names) const override;
  void sample(const System& s, std::vector<double>& values) override;

  static double balance(const System& s);

  void checkpoint(StateArchive& archive) override;

 private:
  double initial_balance_ = 0.0;
  double max_overlap_since_row_ = 0.0;
};

}  // namespace granseg
