#pragma once
// Parameter sweeps: a base scenario, a grid over any config keys, seeds per point, run as one
// ensemble (src/ensemble). The sweep file (TOML):
//
//   base = "../scenarios/sj10.toml"   # relative to the sweep file
//   seeds = 3                         # seeds 1..3, or a list: seeds = [1, 7, 9]
//   [set]                             # overrides for every run
//   "run.duration" = 200.0
//   [grid]                            # every combination of these
//   "particles.count" = [800, 1000, 1200]
//   [zip]                             # these lists go together, element by element (one more axis)
//   "cell.length" = [0.07, 0.08]
//   "window.center" = [0.01, 0.02]
//   [quick]                           # optional: what `--quick` changes (shorter, fewer points/seeds)
//   seeds = 1                         #   replaces seeds
//   set = { "run.duration" = 40.0 }   #   added to / replacing [set]
//   grid = { "particles.count" = [800, 1200] }  # replaces the lists of these grid keys
//   zip = { ... }                     #   replaces the zip lists (all zip keys, equal lengths)
//   [analysis]                        # optional
//   flux_table = true                 #   write flux.csv from the runs (particles.count swept; with other
//                                     #   swept keys one table per choice of them: flux/g000/flux.csv, ...,
//                                     #   flux/index.csv)
//   model_window = "x20mm"            #   the flux model from this window: granseg reproduce runs it on
//                                     #   flux.csv; with one table per choice, the sweep writes
//                                     #   flux/critical.csv (N_c and the stable eps per choice)
//   model_totals = [2400]             #   optional: totals N for critical.csv's stable eps
//
// Outputs in DIR: runs/<point>/<seed>/ (each run's usual outputs), results.csv (one row per run:
// point, swept values, seed, the segregation verdict, eps, eps_raw with its error, the
// correlation time, tau or its censoring, segregated, still_changing, wall time, simulated time,
// why the run stopped), points.csv
// (per point: the seeds together by analysis/seed_statistics.hpp), sweep.toml (a copy of the
// sweep file) and points.json (the values of each point). A repeated sweep reuses finished runs.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "ensemble/ensemble.hpp"

namespace granseg {

struct SweepPoint {
  std::string name;                    // p000, p001, ...
  std::vector<std::string> values;     // TOML text of each swept key's value, in SweepSpec::keys order
};

enum class SweepMode { kFull, kQuick };

struct SweepAnalysis {
  bool flux_table = false;   // DIR/flux.csv from the runs' virtual-window rates
  std::string model_window;  // the window the flux model uses (reproduce; critical.csv per choice)
  std::vector<double> model_totals;  // totals N for critical.csv's stable eps
};

struct SweepSpec {
  SweepMode mode = SweepMode::kFull;
  SweepAnalysis analysis;
  std::filesystem::path base;          // scenario file
  std::vector<std::string> fixed;      // "key=value" overrides for every run
  std::vector<std::string> keys;       // swept keys: grid keys in file order, then zip keys
  std::vector<SweepPoint> points;
  std::vector<std::int64_t> seeds;
};

// Reads and checks a sweep file, with its [quick] changes in SweepMode::kQuick. Throws
// ConfigError naming the key.
SweepSpec read_sweep(const std::filesystem::path& file, SweepMode mode = SweepMode::kFull);

// The runs of a sweep (configs loaded and checked) into dir/runs/<point>/s<seed>/.
std::vector<EnsembleRun> sweep_runs(const SweepSpec& spec, const std::filesystem::path& dir);

struct SweepResult {
  std::size_t runs = 0, failed = 0;
};

// How the runs are shared between the processes of an MPI job: rank `rank` of `size` takes
// every size-th run in order of cost (particle-steps, longest first) and runs it with
// its own workers; after `barrier`, rank 0 reads every run back from DIR (a file system all
// ranks share) and writes the tables. A single process is rank 0 of 1.
struct SweepShare {
  int rank = 0, size = 1;
  std::function<void()> barrier;
};

// Runs the sweep and writes results.csv and points.csv (rank 0), and flux.csv when the
// analysis asks for it. Failed runs are left out of
// them and counted; the caller reports them.
SweepResult run_sweep(const SweepSpec& spec, const std::filesystem::path& sweep_file, const std::filesystem::path& dir,
                      const EnsembleOptions& options, const SweepShare& share = {});

}  // namespace granseg
