// granseg sweep: a grid of runs over config keys and seeds, in parallel, with resume.
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "run/run.hpp"
#include "run/stop_signal.hpp"
#include "sweep/ranks.hpp"
#include "sweep/sweep.hpp"

namespace granseg::cli {
namespace {

struct SweepOptions {
  std::string sweep_file, out_dir;
  int jobs = 0;
  bool quick = false;
};

void run_sweep_command(const SweepOptions& o) {
  install_stop_handlers();
  const RankSession ranks;
  const SweepSpec spec = read_sweep(o.sweep_file, o.quick ? SweepMode::kQuick : SweepMode::kFull);
  EnsembleOptions eo;
  // Under mpirun every rank is a process of its own: one run at a time each unless told more.
  eo.workers = o.jobs > 0 ? o.jobs : (ranks.size() > 1 ? 1 : 0);
  if (ranks.rank() == 0) {
    fmt::print(stderr, "granseg: sweep of {} points x {} seeds over {}{}\n", spec.points.size(), spec.seeds.size(),
               spec.keys.empty() ? std::string("no keys") : fmt::format("{}", fmt::join(spec.keys, ", ")),
               ranks.size() > 1 ? fmt::format(", on {} MPI ranks", ranks.size()) : std::string());
  }
  SweepShare share;
  share.rank = ranks.rank();
  share.size = ranks.size();
  share.barrier = [&ranks] { ranks.barrier(); };
  const SweepResult r = run_sweep(spec, o.sweep_file, o.out_dir, eo, share);
  if (ranks.rank() != 0) {
    if (r.failed) throw std::runtime_error(fmt::format("rank {}: {} of its {} runs failed", ranks.rank(), r.failed, r.runs));
    return;
  }
  if (const int sig = stop_signal()) {
    throw RunInterrupted(sig, fmt::format("sweep interrupted ({} of {} runs finished; results.csv holds them). Run the "
                                          "same command again to go on.",
                                          r.runs - r.failed, r.runs));
  }
  if (r.failed) {
    throw std::runtime_error(fmt::format("{} of {} runs failed (see the messages above); results.csv and points.csv "
                                         "hold the others",
                                         r.failed, r.runs));
  }
  fmt::print(stderr, "granseg: wrote {}/results.csv and points.csv ({} runs)\n", o.out_dir, r.runs);
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  CLI::App* cmd = app.add_subcommand("sweep", "run a grid of scenarios over config keys and seeds, in parallel");
  cmd->add_option("sweep", o->sweep_file, "sweep TOML: base, seeds, [set], [grid], [zip] (docs in README)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out,-o", o->out_dir,
                  "output directory: results.csv, points.csv, points.json, and each run in runs/<point>/s<seed>/")
      ->required()->check(out_directory())->check(not_a_run_directory());
  cmd->add_option("--jobs,-j", o->jobs, kJobsHelp)->check(jobs_range());
  cmd->add_flag("--quick", o->quick, "apply the sweep file's [quick] table (shorter runs, fewer points or seeds)");
  cmd->footer(
      "Example: granseg sweep studies/fig9_eps_vs_N.toml --quick --out out/fig9 && granseg plot out/fig9\n"
      "The same command again reuses the finished runs and resumes the interrupted ones. The sweep file's\n"
      "tables (base, seeds, [set], [grid], [zip], [quick], [analysis]) are described in README.md.");
  cmd->callback([o]() { run_sweep_command(*o); });
}

}  // namespace granseg::cli
