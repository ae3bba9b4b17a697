#pragma once
// Independent runs (seeds, sweep points, particle counts) spread over worker threads, one run
// per worker, each run single-threaded. Used by `granseg flux` and the studies.
//
// Resume: a run whose directory already holds a summary.json next to a config.toml equal to the
// run's resolved config is not run again; its summary is read back. summary.json is written
// last and atomically, so its presence means the run finished.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/config.hpp"

namespace granseg {

struct EnsembleRun {
  std::string label;  // shown in progress lines, e.g. "N=1200"
  Config config;
  std::filesystem::path dir;
};

struct EnsembleOutcome {
  nlohmann::json summary;  // empty when the run failed
  bool reused = false;     // finished earlier, read back
  std::string error;       // non-empty when the run failed or was interrupted
  bool interrupted = false;  // stopped by SIGINT/SIGTERM (checkpoint written) or not started: resumable
};

struct EnsembleOptions {
  int workers = 0;                 // 0: one per hardware thread, at most one per run
  double progress_interval = 30.0; // wall seconds between progress lines while runs go on (0: only on completion)
  bool quiet = false;              // no progress lines at all
  bool reuse_only = false;         // read finished runs back, run nothing (a run not finished is an error)
  std::string tag;                 // prefix of the progress lines, e.g. "rank 1/4: "
};

// Runs every run (failures do not stop the others) and returns the outcomes in input order.
// Longer runs (particle-steps) start first, so the last worker is not left with the
// biggest run.
std::vector<EnsembleOutcome> run_ensemble(const std::vector<EnsembleRun>& runs, const EnsembleOptions& options = {});

// The indices of `runs`, longest first (particle-steps: N x duration / dt): the order runs are
// started in, and the order MPI ranks deal them out.
std::vector<std::size_t> longest_first(const std::vector<EnsembleRun>& runs);

// A run's cost in particle-steps, N x duration / dt, from its resolved config (for
// run.until_steady: at its run.max_duration).
double particle_steps_of(const Config& config);

// A run's config as the ensemble executes it, and as its config.toml then records it: progress
// lines come from the ensemble (run.progress_interval = 0), not from each run.
Config as_ensemble_run(Config config);

// The summary of a finished run in run.dir with the same resolved config as the ensemble would
// run (as_ensemble_run: one the ensemble would reuse), or null. With refresh_rules, a
// double-cell run analysed under other segregation rules is analysed again and its
// summary.json rewritten (refresh_segregation); without (planning, which only counts), nothing
// is written.
nlohmann::json finished_summary(const EnsembleRun& run, bool refresh_rules = true);

// Worker count the options give for `runs` runs on this machine.
int ensemble_workers(const EnsembleOptions& options, std::size_t runs);

}  // namespace granseg
