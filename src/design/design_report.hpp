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
};

struct DesignResult {
  DesignSpec spec;
  std::vector<DesignCandidate> candidates;
  std::vector<std::optional<ModelPrediction>> predictions;
  std::vector<CandidateVerdict> verdicts;
  std::vector<DesignConfirmation> confirmations;
  std::map<std::string, std::string> flux_sources;  // drive label -> the flux.csv the model used
  // The base scenario's own choice (e.g. what was flown), when it is one of the candidates.
  std::optional<std::size_t> base_candidate;
};

// The model's eps(T) against the DEM's: "agrees" when they differ by at most 2 combined
// standard errors (model bootstrap, DEM seed scatter), "differs" beyond, "not resolved" without
// a DEM error (one seed) or without a DEM value.
std::string design_agreement(double model, std::optional<double> model_stderr, std::optional<double> dem,
                             std::optional<double> dem_stderr);

std::string design_csv_text(const DesignResult& r);
std::string confirm_csv_text(const DesignResult& r);
nlohmann::json design_summary(const DesignResult& r);
std::string design_report_markdown(const DesignResult& r);

// Writes design.csv, confirm.csv (when anything was confirmed), summary.json and report.md.
void write_design_outputs(const std::filesystem::path& dir, const DesignResult& r);

}  // namespace granseg
