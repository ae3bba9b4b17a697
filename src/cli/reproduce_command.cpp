// granseg reproduce: every study of studies/ (one sweep file per figure of the paper) in one
// pooled ensemble, longest runs first across all studies so no core idles at a study's tail;
// then each study's tables, the flux model from the flux study, and the report
// (python/granseg_report.py: figures, and per result of the paper the value granseg measured
// and a verdict). --quick applies each study's [quick] table; --full runs the files as written.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/tool_paths.hpp"
#include "cli/usage.hpp"
#include "core/build_info.hpp"
#include "io/atomic_file.hpp"
#include "run/run.hpp"
#include "run/stop_signal.hpp"
#include "sweep/plan.hpp"
#include "sweep/sweep.hpp"

namespace granseg::cli {
namespace {

struct ReproduceOptions {
  bool quick = false, full = false, no_report = false, plan = false;
  // --interim: run nothing; the tables and the report from the runs finished so far (a
  // reproduction that is still running, here or on another machine whose runs were copied in).
  // It rewrites reproduce.json (without wall time) and the tables, and like any reuse
  // analyses a finished run again only where the segregation rules changed since it ran.
  bool interim = false;
  std::string out_dir, studies_dir, cost_model;
  std::vector<std::string> only;
  // --set: overrides for every run of every study, after each study's own [set] (e.g. the
  // calibrated preset's contact.wall.restitution = 0.95 beside the default reproduction).
  std::vector<std::string> overrides;
  int jobs = 0;
};

struct Study {
  std::string name;  // file stem, e.g. fig9_eps_vs_N
  std::filesystem::path file, dir;
  SweepSpec spec;
};

// The cost model of --plan, kept beside the studies; not a study itself.
constexpr const char* kCostModelFile = "cost_model.toml";

std::filesystem::path shipped_studies_directory() { return source_subdir("studies", "fig9_eps_vs_N.toml"); }

std::filesystem::path studies_directory(const ReproduceOptions& o) {
  return o.studies_dir.empty() ? shipped_studies_directory() : std::filesystem::path(o.studies_dir);
}

std::vector<Study> find_studies(const ReproduceOptions& o, SweepMode mode, const std::filesystem::path& out) {
  const std::filesystem::path dir = studies_directory(o);
  if (!std::filesystem::is_directory(dir)) throw ConfigError("--studies", dir.string() + " is not a directory");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ".toml" && e.path().filename() != kCostModelFile)
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<Study> studies;
  for (const auto& f : files) {
    const std::string name = f.stem().string();
    const bool wanted = o.only.empty() || std::any_of(o.only.begin(), o.only.end(), [&](const std::string& prefix) {
                          return name.rfind(prefix, 0) == 0;
                        });
    if (!wanted) continue;
    try {
      studies.push_back({name, f, out / name, read_sweep(f, mode)});
    } catch (const ConfigError& e) {
      throw ConfigError(e.key(), fmt::format("{} (study {})", e.message(), f.string()));
    }
    SweepSpec& spec = studies.back().spec;
    for (const std::string& o_set : o.overrides) {
      const std::string key = override_key(o_set);
      if (o_set.find('=') == std::string::npos || key.empty())
        throw ConfigError("--set", fmt::format("'{}' is not key=value", o_set));
      // The key itself, or a table holding one (--set drive={...} replaces drive.frequency too).
      const bool swept = std::any_of(spec.keys.begin(), spec.keys.end(), [&](const std::string& k) {
        return k == key || k.rfind(key + ".", 0) == 0;
      });
      if (key == "run" || key == "run.seed" || swept)
        throw ConfigError("--set", fmt::format("{} is swept by study {} (its runs differ in it): --set cannot fix it",
                                               key, name));
      spec.fixed.push_back(o_set);
    }
  }
  if (studies.empty() && files.empty())
    throw ConfigError("--studies", fmt::format("{} holds no study file (*.toml)", dir.string()));
  if (studies.empty()) {
    std::string names;
    for (const auto& f : files) names += (names.empty() ? "" : ", ") + f.stem().string();
    throw ConfigError("--only", fmt::format("no study file in {} matches (the studies: {})", dir.string(), names));
  }
  return studies;
}

int run_subprocess(const std::string& what, const std::string& cmd) {
  fmt::print(stderr, "granseg: {}\n", what);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) fmt::print(stderr, "granseg: {} failed (exit status {})\n", what, rc);
  return rc;
}

// --plan: the runs and their predicted cost; runs nothing, writes nothing.
void print_plan(const ReproduceOptions& o) {
  const SweepMode mode = o.quick ? SweepMode::kQuick : SweepMode::kFull;
  // The studies' own cost model, else (a directory of studies without one, such as
  // docs/reproduction/longer/studies) the shipped studies/cost_model.toml.
  std::filesystem::path model_file =
      o.cost_model.empty() ? studies_directory(o) / kCostModelFile : std::filesystem::path(o.cost_model);
  if (o.cost_model.empty() && !std::filesystem::exists(model_file))
    model_file = shipped_studies_directory() / kCostModelFile;
  if (!std::filesystem::exists(model_file))
    throw ConfigError("--cost-model", model_file.string() + " does not exist (give the cost model with --cost-model)");
  const CostModel model = read_cost_model(model_file);
  std::vector<PlannedStudyRuns> planned;
  for (const auto& s : find_studies(o, mode, o.out_dir)) planned.push_back({s.name, sweep_runs(s.spec, s.dir)});
  EnsembleOptions eo;
  eo.workers = o.jobs;
  // The cores the runs would use: --jobs, or one per core of this machine.
  const int cores = ensemble_workers(eo, std::numeric_limits<std::size_t>::max());
  const ReproductionPlan plan = plan_reproduction(planned, model, cores, !o.out_dir.empty());
  fmt::print("granseg reproduce --{} --plan: {} studies, {} runs{}, cost model {}\n\n{}", o.quick ? "quick" : "full",
             plan.studies.size(), plan.runs,
             o.out_dir.empty() ? std::string(" (no --out: none counted as done)")
                               : fmt::format(" ({} finished in {})", plan.done, o.out_dir),
             model_file.string(), plan_text(plan, model));
}

void run_reproduce(const ReproduceOptions& o) {
  install_stop_handlers();
  const SweepMode mode = o.quick ? SweepMode::kQuick : SweepMode::kFull;
  const std::string mode_name = o.quick ? "quick" : "full";
  const std::filesystem::path out = o.out_dir;
  std::vector<Study> studies = find_studies(o, mode, out);

  // An earlier invocation into the same directory (another --only): its studies stay in the
  // manifest, so the report covers them all, and its overrides must be these (a directory holds
  // one reproduction: the calibrated one goes into its own).
  nlohmann::json earlier;
  if (std::ifstream in(out / "reproduce.json"); in) {
    try {
      in >> earlier;
    } catch (const nlohmann::json::exception&) {
      earlier = nullptr;
    }
  }
  const nlohmann::json overrides = o.overrides;
  if (earlier.is_object()) {
    const nlohmann::json before = earlier.value("set", nlohmann::json::array());
    if (before != overrides)
      throw ConfigError("--set", fmt::format("{} holds a reproduction made with --set {}, not {}: give another --out",
                                             out.string(), before.dump(), overrides.dump()));
    if (earlier.value("mode", mode_name) != mode_name)
      throw ConfigError(o.quick ? "--quick" : "--full",
                        fmt::format("{} holds a --{} reproduction: give another --out", out.string(),
                                    earlier.value("mode", std::string("?"))));
  }

  // Every run of every study, checked before the first starts.
  std::vector<EnsembleRun> pool;
  double particle_steps = 0.0;
  nlohmann::json manifest = {{"mode", mode_name}, {"build", build_version()}, {"set", overrides},
                             {"studies", nlohmann::json::array()}};
  // The report marks each row whose studies have runs missing (it counts them in the tables).
  if (o.interim) manifest["interim"] = true;
  for (const auto& s : studies) {
    auto runs = sweep_runs(s.spec, s.dir);
    for (auto& r : runs) {
      particle_steps += particle_steps_of(r.config);
      r.label = s.name + "/" + r.label;
    }
    manifest["studies"].push_back({{"name", s.name}, {"file", s.file.string()}, {"runs", runs.size()},
                                   {"points", s.spec.points.size()}, {"seeds", s.spec.seeds.size()}});
    pool.insert(pool.end(), runs.begin(), runs.end());
  }
  if (earlier.is_object() && earlier.contains("studies") && earlier["studies"].is_array()) {
    for (const auto& e : earlier["studies"]) {
      const std::string name = e.value("name", std::string());
      const bool again = std::any_of(studies.begin(), studies.end(), [&](const Study& s) { return s.name == name; });
      if (!name.empty() && !again && std::filesystem::is_directory(out / name)) manifest["studies"].push_back(e);
    }
    std::sort(manifest["studies"].begin(), manifest["studies"].end(),
              [](const nlohmann::json& a, const nlohmann::json& b) { return a.value("name", "") < b.value("name", ""); });
  }
  std::filesystem::create_directories(out);
  write_file_atomic(out / "reproduce.json", manifest.dump(2) + "\n");
  if (!o.interim) {
    fmt::print(stderr, "granseg: reproduce --{}: {} studies, {} runs, at most {:.3g} particle-steps (adaptive runs at "
               "their maximum)\n",
               mode_name, studies.size(), pool.size(), particle_steps);
  }

  std::size_t failed = 0;
  if (!o.interim) {
    EnsembleOptions eo;
    eo.workers = o.jobs;
    const auto started = std::chrono::steady_clock::now();
    const auto outcomes = run_ensemble(pool, eo);
    // The runs' wall time (reused runs count zero), for the report.
    manifest["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    manifest["workers"] = ensemble_workers(eo, pool.size());
    std::size_t reused = 0;
    for (const auto& r : outcomes) reused += r.reused ? 1 : 0;
    manifest["runs_reused"] = reused;
    write_file_atomic(out / "reproduce.json", manifest.dump(2) + "\n");
    if (const int sig = stop_signal()) {
      throw RunInterrupted(sig, "reproduce interrupted. Run the same command again to go on: finished runs are reused, "
                                "interrupted ones resume from their checkpoints.");
    }
    for (const auto& r : outcomes) failed += r.error.empty() ? 0 : 1;
  }

  // The tables of each study, read back from the finished runs (with --interim, those finished
  // so far: a run not finished is left out of its table).
  EnsembleOptions gather;
  gather.reuse_only = true;
  gather.quiet = true;
  std::size_t finished = 0;
  std::vector<const Study*> tabulated;
  for (const auto& s : studies) {
    // --interim: a study without a directory has no finished run, and none is made for it.
    if (o.interim && !std::filesystem::exists(s.dir)) continue;
    const SweepResult r = run_sweep(s.spec, s.file, s.dir, gather);
    finished += r.runs - r.failed;
    if (o.interim && r.failed == r.runs) {
      // Nothing finished under its config: its tables are now empty (the report: not run), and
      // a flux table left from earlier runs is stale (a study whose durations changed).
      std::filesystem::remove(s.dir / "flux.csv");
      continue;
    }
    tabulated.push_back(&s);
  }
  if (o.interim) {
    fmt::print(stderr, "granseg: reproduce --interim: {} of {} runs finished in {}, nothing run\n", finished, pool.size(),
               out.string());
  }

  int step_failures = 0;
  for (const Study* study : tabulated) {
    const Study& s = *study;
    if (s.spec.analysis.model_window.empty()) continue;
    if (!std::filesystem::exists(s.dir / "flux.csv")) {
      fmt::print(stderr, "granseg: {}: no flux.csv, so no flux model\n", s.name);
      ++step_failures;
      continue;
    }
    const std::string cmd = shell_quote(self_executable().string()) + " model --flux " +
                            shell_quote((s.dir / "flux.csv").string()) + " --window " +
                            shell_quote(s.spec.analysis.model_window) + " --bifurcation --out " +
                            shell_quote((s.dir / "model").string()) + " > /dev/null";
    if (run_subprocess(fmt::format("{}: flux model (window {})", s.name, s.spec.analysis.model_window), cmd) != 0)
      ++step_failures;
  }
  if (!o.no_report) {
    const std::string cmd = python_interpreter() + " " + shell_quote((python_dir() / "granseg_report.py").string()) +
                            " " + shell_quote(out.string());
    if (run_subprocess("report (figures and report.md)", cmd) != 0) ++step_failures;
  }
  if (failed || step_failures) {
    throw std::runtime_error(fmt::format("{} of {} runs failed and {} analysis steps failed (see above); the report "
                                         "covers what finished",
                                         failed, pool.size(), step_failures));
  }
  if (o.no_report) {
    fmt::print(stderr, "granseg: wrote the tables of each study under {} (no report: --no-report)\n", out.string());
  } else {
    fmt::print(stderr, "granseg: wrote {}\n", (out / "report.md").string());
  }
}

}  // namespace

void add_reproduce_command(CLI::App& app) {
  auto o = std::make_shared<ReproduceOptions>();
  CLI::App* cmd = app.add_subcommand(
      "reproduce", "run every study of studies/ (the paper's figures), the flux model and write DIR/report.md");
  cmd->add_flag("--quick", o->quick, "shorter runs, fewer points and seeds (each study's [quick] table); or --full");
  cmd->add_flag("--full", o->full, "the studies as written: the paper's durations, several seeds; or --quick");
  cmd->add_option("--out,-o", o->out_dir,
                  "output directory: report.md, figures/, reproduce.json, and one directory per study "
                  "(DIR/fig9_eps_vs_N/runs/<point>/s<seed>/, ...); with --plan optional: its finished runs count "
                  "as done")
      ->check(out_directory())->check(not_a_run_directory());
  cmd->add_option("--jobs,-j", o->jobs, kJobsHelp)->check(jobs_range());
  cmd->add_option("--studies", o->studies_dir, "directory of study files (default: the source tree's studies/)");
  cmd->add_option("--only", o->only, "only the studies whose names start with these (e.g. fig9,fig10)")->delimiter(',');
  cmd->add_option("--set", o->overrides,
                  "override a config key for every run of every study, after the study's own [set]: --set "
                  "section.key=value (repeatable; a key a study sweeps is refused)");
  cmd->add_flag("--no-report", o->no_report, "run and tabulate, but do not call the report script");
  cmd->add_flag("--interim", o->interim,
                "run nothing: the tables and the report from the runs finished in --out so far, each row whose "
                "studies miss runs marked as interim (while a reproduction runs into DIR, or on another machine)");
  cmd->add_flag("--plan,--dry-run", o->plan,
                "run nothing: print the runs of each study, their predicted cost (core-hours) and the wall time on "
                "--jobs cores");
  cmd->add_option("--cost-model", o->cost_model,
                  "with --plan: ns per particle-step of each regime (default: cost_model.toml in the studies "
                  "directory, else the shipped studies/cost_model.toml)");
  cmd->footer(
      "Example: granseg reproduce --quick --out out/reproduce_quick   (about 20 minutes on 2 cores)\n"
      "The same command again reuses the finished runs, so an interrupted reproduction goes on.\n"
      "granseg reproduce --full --plan --out DIR --jobs 2   prints what the full reproduction would cost.\n"
      "granseg reproduce --full --interim --out DIR   the report of what has finished so far, running nothing.\n"
      "granseg reproduce --full --only fig8,fig10_ --set contact.wall.restitution=0.95 --out CAL   the calibrated\n"
      "preset's studies; python3 python/granseg_report.py DIR --calibrated CAL puts their rows beside DIR's.");
  cmd->callback([o]() {
    if (o->quick == o->full) {
      throw missing_arguments(o->quick ? "reproduce takes --quick or --full, not both"
                                       : "reproduce needs --quick (short runs) or --full (the studies as written)");
    }
    if (o->plan) {
      print_plan(*o);
      return;
    }
    if (o->out_dir.empty()) throw missing_arguments("reproduce needs --out DIR (optional only with --plan)");
    run_reproduce(*o);
  });
}

}  // namespace granseg::cli
