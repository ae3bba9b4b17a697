#pragma once
// `granseg reproduce --plan`: what a reproduction would cost, without running anything. Each
// run's cost is its particle-steps (N x duration / dt; an adaptive run, run.until_steady, at its
// run.max_duration) times the measured nanoseconds per particle-step of its regime, read from
// a cost model file (studies/cost_model.toml):
//
//   [single_zero_g]                 # the single cell without gravity (a dilute gas)
//   ns_per_particle_step = 3.7
//   measured = "where and when"     # the source of the figure, printed with the plan
//   [double_zero_g]                 # the double cell without gravity
//   [gravity_bed]                   # gravity, the piston's A (2 pi f)^2 below 2 |g|: a dense bed on it
//   [gravity_fluidized]             # gravity, A (2 pi f)^2 >= 2 |g|: the bed thrown off into a gas
//
// Runs already finished in the output directory (ones the ensemble would reuse) count as done.
// The wall time on K cores is that of the ensemble's schedule: the runs left, longest first,
// each to the first free core.
// The expected cost: an adaptive run left is costed at the fraction of its maximum that the
// finished adaptive runs used (their particle-steps over those their maxima allow), the study's
// own where it has finished ones, else its regime's over every study, else 1 (the maximum).
// An estimate, low while the longest runs are still in progress (finished runs are the ones
// that stopped early more often).
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "ensemble/ensemble.hpp"

namespace granseg {

struct RegimeCost {
  double ns_per_particle_step = 0.0;
  std::string measured;  // where the figure comes from
};

// Regime name -> cost; every regime regime_of() can name must be there.
using CostModel = std::map<std::string, RegimeCost>;

// Reads a cost model file. Throws ConfigError naming the key (a missing regime, a figure
// that is not a positive number, an unknown key).
CostModel read_cost_model(const std::filesystem::path& file);

// With gravity, "gravity_fluidized" when the driven piston's peak acceleration A (2 pi f)^2 is
// at least kFluidizedGamma times |g|, else "gravity_bed"; without, "double_zero_g" or
// "single_zero_g". The threshold is where the SJ-10 cell's bed was measured to lift off
// (docs/performance.md: N = 2400, A = 3 mm, 3-42 contacts at Gamma = 2-10 against 1149 at
// Gamma = 1; Gamma 1-2 is costed as the bed, an upper bound).
inline constexpr double kFluidizedGamma = 2.0;
std::string regime_of(const Config& config);

struct StudyPlan {
  std::string name;
  std::size_t runs = 0, done = 0, adaptive = 0;  // adaptive: runs with run.until_steady
  std::map<std::string, std::size_t> regimes;    // runs per regime
  double particle_steps_left = 0.0;
  double core_hours_left = 0.0;
  double core_hours_all = 0.0;  // done runs included
  double expected_core_hours_left = 0.0;
  // The finished adaptive runs: their particle-steps and those their maxima allow.
  double adaptive_steps_done = 0.0, adaptive_steps_max = 0.0;
  std::size_t adaptive_done = 0;
};

struct ReproductionPlan {
  std::vector<StudyPlan> studies;
  std::size_t runs = 0, done = 0, adaptive = 0;
  double core_hours_left = 0.0, core_hours_all = 0.0, expected_core_hours_left = 0.0;
  int cores = 1;
  double wall_hours_left = 0.0;           // on `cores` cores, longest first
  double expected_wall_hours_left = 0.0;  // the same at the expected costs
};

struct PlannedStudyRuns {
  std::string name;
  std::vector<EnsembleRun> runs;
};

// count_finished: look in the runs' directories for finished runs (false: every run is left).
// Throws ConfigError when a run's regime is missing from the model.
ReproductionPlan plan_reproduction(const std::vector<PlannedStudyRuns>& studies, const CostModel& model, int cores,
                                   bool count_finished = true);

// The wall time of runs of these durations on `cores` workers, each taking the longest run
// left when it is free (the ensemble's order).
double longest_first_makespan(std::vector<double> durations, int cores);
// The same schedule with the order of `order_by` (longest first) and the durations `takes`: the
// ensemble starts runs by their predicted cost at the maximum, whatever they then take.
double makespan_in_order(const std::vector<double>& order_by, const std::vector<double>& takes, int cores);

// The plan as text: a markdown table per study and the totals, with the model's sources.
std::string plan_text(const ReproductionPlan& plan, const CostModel& model);

}  // namespace granseg
