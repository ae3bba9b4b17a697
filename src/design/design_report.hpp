#pragma once
// `granseg design`'s outputs: design.csv (every candidate), confirm.csv (the DEM beside the
// model for the confirmed ones), summary.json (the best design and the runner-up, or "no
// feasible design" with the nearest candidate) and report.md, in words a flight team can use.
#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/seed_statistics.hpp"
#include "design/design_model.hpp"

namespace granseg {

struct DesignConfirmation {
  std::size_t candidate = 0;  // index into the candidates
  std::size_t seeds = 0, runs = 0;  // asked for, finished
  SeedStatistics stats;
  std::optional<double> eps_at_time, eps_at_time_stderr;  // mean over the seeds, its standard error (>= 2)
  // The tau rule at 90 % of each run's own eps_raw, whatever its verdict: the median over the
  // runs that reached it, and how many did (design_command.cpp, dem_run_view).
  std::optional<double> time_to_level_median;
  std::size_t time_to_level_runs = 0;
  bool base = false;  // the base's own choice ([confirm] base), confirmed beside the best
};

struct DesignResult {
  DesignSpec spec;
  std::vector<DesignCandidate> candidates;
  std::vector<std::optional<ModelPrediction>> predictions;
  std::vector<CandidateVerdict> verdicts;
  std::vector<DesignConfirmation> confirmations;
  std::map<std::string, std::string> flux_sources;  // drive label -> the flux.csv the model used
  // The (drive, window) tables whose smoothed F(N) has no maximum: the model predicts no
  // segregation there at any candidate N, which may be the model's premise failing rather than
  // the cell (flux/flux_function.hpp, kNoMaximumReasons).
  struct FluxWithoutMaximum {
    std::string drive, window;
    double n_max = 0.0;
  };
  std::vector<FluxWithoutMaximum> flux_without_maximum;
  // The base scenario's own choice (e.g. what was flown), when it is one of the candidates.
  std::optional<std::size_t> base_candidate;
  // Candidates chosen for confirmation whose DEM runs are not (all) finished yet: the outputs
  // written before the runs say so; and runs that failed.
  std::size_t confirmations_pending = 0, confirmation_runs_failed = 0;
};

// The model's eps(T) against the DEM's seed mean: "agrees" when they differ by at most
// t x the combined standard error (model bootstrap, DEM seed scatter), t the two-sided 95 %
// quantile of Student's t with seeds - 1 degrees of freedom (12.7 for 2 seeds, 4.30 for 3,
// 2.78 for 5: a scatter of few seeds is itself uncertain); "differs" beyond; "not resolved"
// below 2 seeds or without a DEM value.
double agreement_tolerance_factor(std::size_t seeds);
std::string design_agreement(double model, std::optional<double> model_stderr, std::optional<double> dem,
                             std::optional<double> dem_stderr, std::size_t seeds);

// The DEM's best confirmed design against the base's own choice: d = eps(T) of the best minus
// the base's, over the seeds; "better" when d > t x SE(d), "worse" when d < -t x SE(d), else
// "not distinguishable", t the two-sided 95 % Student-t quantile with (S_best - 1) + (S_base -
// 1) degrees of freedom; "not resolved" below 2 seeds on either side.
struct DemComparison {
  double difference = 0.0, standard_error = 0.0, t = 0.0;
  std::size_t degrees = 0;
  std::string verdict;
};
DemComparison compare_dem(const DesignConfirmation& best, const DesignConfirmation& base);

std::string design_csv_text(const DesignResult& r);
std::string confirm_csv_text(const DesignResult& r);
nlohmann::json design_summary(const DesignResult& r);
std::string design_report_markdown(const DesignResult& r);

// Writes design.csv, confirm.csv (removed when nothing was confirmed, so that no earlier call's
// stays), summary.json and report.md.
void write_design_outputs(const std::filesystem::path& dir, const DesignResult& r);

}  // namespace granseg
