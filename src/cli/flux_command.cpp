// granseg flux: the flux function F(N) of the single cell's virtual windows (paper Fig. 6a).
// One single-cell run per particle count, in parallel; each run's steady window collision rate
// with its block standard error becomes a row of DIR/flux.csv.
#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "config/config.hpp"
#include "ensemble/ensemble.hpp"
#include "flux/flux_table.hpp"
#include "io/atomic_file.hpp"
#include "run/run.hpp"
#include "run/stop_signal.hpp"
#include "scenario/scenario.hpp"

namespace granseg::cli {
namespace {

struct FluxOptions {
  std::string config_file, out_dir;
  std::vector<std::string> counts, overrides;
  int jobs = 0;
};

std::int64_t parse_count(const std::string& s) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || v < 1) {
    throw ConfigError("--counts", fmt::format("'{}' is not a positive whole number", s));
  }
  return v;
}

// "100,200,300" or ranges "100:1500:100" (first:last:step, last included), mixed freely.
std::vector<std::int64_t> parse_counts(const std::vector<std::string>& items) {
  std::vector<std::int64_t> out;
  for (const auto& item : items) {
    const auto c1 = item.find(':');
    if (c1 == std::string::npos) {
      out.push_back(parse_count(item));
      continue;
    }
    const auto c2 = item.find(':', c1 + 1);
    if (c2 == std::string::npos) throw ConfigError("--counts", fmt::format("range '{}' must be first:last:step", item));
    const auto first = parse_count(item.substr(0, c1)), last = parse_count(item.substr(c1 + 1, c2 - c1 - 1)),
               step = parse_count(item.substr(c2 + 1));
    if (last < first) throw ConfigError("--counts", fmt::format("range '{}' ends before it starts", item));
    if (last > 100000000) throw ConfigError("--counts", fmt::format("range '{}' goes beyond 1e8 particles", item));
    if ((last - first) / step > 100000) throw ConfigError("--counts", fmt::format("range '{}' has more than 1e5 counts", item));
    for (auto n = first; n <= last; n += step) out.push_back(n);
  }
  std::sort(out.begin(), out.end());
  if (std::adjacent_find(out.begin(), out.end()) != out.end()) {
    throw ConfigError("--counts", "a particle count appears twice");
  }
  if (out.empty()) throw ConfigError("--counts", "no particle counts given");
  return out;
}

void run_flux(const FluxOptions& o) {
  install_stop_handlers();
  const Config base = load_config(o.config_file, o.overrides);
  if (base.cell.kind != "single") {
    throw ConfigError("cell.kind", "granseg flux measures the single cell's virtual windows; the config has cell.kind = \"" +
                                       base.cell.kind + "\"");
  }
  if (base.virtual_windows.empty()) {
    throw ConfigError("virtual_windows", "granseg flux needs at least one [[virtual_windows]] entry in the config");
  }
  const auto counts = parse_counts(o.counts);
  const std::filesystem::path out = o.out_dir;

  std::vector<EnsembleRun> runs;
  for (const auto n : counts) {
    Config c = base;
    c.particles.count = n;
    resolve_config(c);  // every count is checked (e.g. that it fits the box) before anything is written
    runs.push_back({fmt::format("N={}", n), c, out / "runs" / fmt::format("N{:05}", n)});
  }
  std::filesystem::create_directories(out / "runs");
  {
    Config first = base;
    first.particles.count = counts.front();
    write_file_atomic(out / "base_config.toml",
                      "# Resolved base config of this flux scan; particles.count is set per run (runs/N*/config.toml).\n" +
                          config_to_string(resolve_config(first)));
  }

  EnsembleOptions eo;
  eo.workers = o.jobs;
  const auto outcomes = run_ensemble(runs, eo);

  std::vector<std::pair<std::int64_t, std::vector<nlohmann::json>>> finished;
  std::vector<std::string> failures;
  std::size_t interrupted = 0;  // stopped by the signal, or never started: resumable, not failed
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (outcomes[i].interrupted) {
      ++interrupted;
    } else if (!outcomes[i].error.empty()) {
      failures.push_back(runs[i].label + ": " + outcomes[i].error);
    } else {
      finished.push_back({counts[i], {outcomes[i].summary}});
    }
  }
  const FluxTable table = flux_table_from_runs(finished);
  if (!table.windows.empty()) write_file_atomic(out / "flux.csv", flux_csv_text(table));
  if (const int sig = stop_signal()) {
    throw RunInterrupted(sig, fmt::format("flux scan interrupted: {} of {} runs finished (flux.csv holds them), {} "
                                          "interrupted, resumable{}. Run the same command again to go on: finished "
                                          "runs are reused, interrupted ones resume from their checkpoints.",
                                          finished.size(), runs.size(), interrupted,
                                          failures.empty() ? "" : fmt::format(", {} failed", failures.size())));
  }
  if (!failures.empty()) {
    std::string all;
    for (const auto& f : failures) all += "\n  " + f;
    throw std::runtime_error(fmt::format("{} of {} runs failed (flux.csv holds the others):{}", failures.size(),
                                         runs.size(), all));
  }
  std::fprintf(stderr, "granseg: wrote %s (%zu counts x %zu windows)\n", (out / "flux.csv").c_str(), counts.size(),
               table.windows.size());
}

}  // namespace

void add_flux_command(CLI::App& app) {
  auto o = std::make_shared<FluxOptions>();
  CLI::App* cmd = app.add_subcommand(
      "flux", "measure F(N): the single cell's steady virtual-window collision rates for each particle count");
  cmd->add_option("config", o->config_file, "single-cell scenario TOML with [[virtual_windows]]")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--counts", o->counts, "particle counts: 100,200,300 or ranges first:last:step, comma-separated")
      ->required()
      ->delimiter(',');
  cmd->add_option("--out,-o", o->out_dir,
                  "output directory: flux.csv, base_config.toml, and each count's run in runs/N<count, 5 digits>/ "
                  "(runs/N00200/)")
      ->required()->check(out_directory())->check(not_a_run_directory());
  cmd->add_option("--jobs,-j", o->jobs, kJobsHelp)->check(jobs_range());
  cmd->add_option("--set", o->overrides, "override a config key for every run: --set section.key=value (repeatable)");
  cmd->footer(
      "Example: granseg flux scenarios/single_cell.toml --counts 100:1500:100,2000 --set run.duration=40 --out out/flux\n"
      "The same command again reuses the finished runs and resumes the interrupted ones.");
  cmd->callback([o]() { run_flux(*o); });
}

}  // namespace granseg::cli
