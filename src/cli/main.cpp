// granseg command line: run a scenario, sweep a grid of them, measure the flux function, solve the
// flux model, reproduce the paper's studies, plot a run directory, print the config reference.
// Every usage or config error exits with status 2, a guard stopping a run with 3, a stop
// signal with 128 + the signal, any other failure with 1.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/wait.h>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/tool_paths.hpp"
#include "cli/usage.hpp"
#include "config/config.hpp"
#include "core/build_info.hpp"
#include "flux/flux_table.hpp"
#include "io/atomic_file.hpp"
#include "measure/containment_guard.hpp"
#include "run/run.hpp"
#include "run/stop_signal.hpp"

using granseg::cli::kUsageErrorExit;
using granseg::cli::missing_arguments;
using granseg::cli::python_dir;
using granseg::cli::python_interpreter;
using granseg::cli::shell_quote;
using granseg::cli::UsageError;

namespace {

struct RunCommandOptions {
  std::string config_file, out_dir, resume_dir;
  std::vector<std::string> overrides;
  bool overwrite = false;
};

// "N = 2000, 60 s simulated" from a run's summary.json, or "" when it cannot be read.
std::string what_the_run_was(const std::filesystem::path& dir) {
  const auto text = granseg::read_whole_file(dir / "summary.json");
  if (!text) return "";
  try {
    const auto s = nlohmann::json::parse(*text);
    return fmt::format(": {} cell, N = {}, {:g} s simulated", s.value("cell", "?"), s.value("N", 0),
                       s.value("simulated_time", 0.0));
  } catch (const nlohmann::json::exception&) {
    return "";
  }
}

// `granseg run --out DIR` never silently replaces a run: DIR must hold none, or --overwrite.
void check_new_run_directory(const std::filesystem::path& dir, bool overwrite) {
  if (std::filesystem::exists(dir) && !std::filesystem::is_directory(dir)) {
    throw UsageError(fmt::format("--out {}: this is a file, not a directory", dir.string()));
  }
  if (overwrite) return;
  const auto held = granseg::inspect_run_directory(dir);
  if (held.finished) {
    throw UsageError(fmt::format("--out {}: the directory holds a finished run (summary.json{}). Give another "
                                 "directory, or --overwrite to replace that run",
                                 dir.string(), what_the_run_was(dir)));
  }
  if (held.guard_stopped) {
    throw UsageError(fmt::format("--out {}: the directory holds a run a guard stopped (failed_state.csv): resumed, it "
                                 "would stop the same way. Change what its message says (the config), then give "
                                 "--overwrite to start again, or another directory",
                                 dir.string()));
  }
  if (held.started) {
    throw UsageError(fmt::format("--out {}: the directory holds an interrupted run (config.toml{}, no summary.json). "
                                 "Continue it with: granseg run --resume {}; or give --overwrite to start again",
                                 dir.string(), held.has_checkpoint ? ", checkpoint.bin" : "", dir.string()));
  }
}

int run_command(const RunCommandOptions& o) {
  granseg::install_stop_handlers();  // run and flux only: other commands keep the default Ctrl-C
  nlohmann::json summary;
  std::string out_dir = o.out_dir;
  if (!o.resume_dir.empty()) {
    auto outcome = granseg::resume_directory(o.resume_dir);
    if (outcome.already_complete) {
      fmt::print(stderr, "granseg: {} holds a finished run ({} steps, {:g} s simulated): nothing to resume, nothing "
                         "changed\n",
                 o.resume_dir, outcome.summary.value("steps", 0), outcome.summary.value("simulated_time", 0.0));
      return 0;
    }
    summary = std::move(outcome.summary);
    out_dir = o.resume_dir;
  } else {
    check_new_run_directory(out_dir, o.overwrite);
    granseg::RunOptions ro;
    ro.replace_earlier_run = o.overwrite;
    summary = granseg::run_to_directory(granseg::load_config(o.config_file, o.overrides), out_dir, ro);
  }
  const auto segments = summary.value("run_segments", 1);
  fmt::print(stderr, "granseg: wrote {} ({} steps, {:.1f} s wall{}, {:.3g} particle-steps/s)\n", out_dir,
             summary["steps"].get<std::uint64_t>(), summary["wall_time_s"].get<double>(),
             segments > 1 ? fmt::format(" over {} segments", segments) : std::string(),
             summary["particle_steps_per_second"].get<double>());
  if (summary.contains("profile") && summary["profile"].value("blocks_with_samples", std::size_t{2}) < 2)
    fmt::print(stderr,
               "granseg: warning: the density profile has {} samples in {} of its blocks: its errors "
               "(profile.csv fraction_stderr) are not estimated; sample more often "
               "(measure.sample_interval), or run longer\n",
               summary["profile"].value("samples", std::uint64_t{0}),
               summary["profile"]["blocks_with_samples"].get<std::size_t>());
  return 0;
}

void add_run_command(CLI::App& app, RunCommandOptions& o) {
  CLI::App* run = app.add_subcommand("run", "run one scenario; the outputs go to --out DIR");
  run->add_option("config", o.config_file, "scenario TOML file (scenarios/ has some; the keys: docs/config.md)")
      ->check(CLI::ExistingFile);
  run->add_option("--out,-o", o.out_dir,
                  "output directory, created; it must not hold a run already (see --overwrite, --resume)")
      ->check(granseg::cli::out_directory());
  run->add_option("--set", o.overrides, "override a config key: --set section.key=value (repeatable)");
  run->add_flag("--overwrite", o.overwrite, "replace the run that --out DIR holds (its outputs are removed first)");
  run->add_option("--resume", o.resume_dir,
                  "continue the interrupted run in DIR from its last checkpoint; DIR/config.toml is its config, so "
                  "no config, --out, --set or --overwrite goes with it")
      ->check(CLI::ExistingDirectory);
  run->footer(
      "Examples:\n"
      "  granseg run scenarios/single_cell.toml --out out/single_cell\n"
      "  granseg run scenarios/sj10.toml --out out/sj10 --set run.duration=100 --set drive.frequency=10\n"
      "  granseg run --resume out/sj10        (after Ctrl-C, a kill or a time limit)\n"
      "DIR then holds config.toml (the resolved config), timeseries.csv, profile.csv, summary.json and\n"
      "final_state.csv; README.md describes them.");
  run->callback([&o]() {
    if (!o.resume_dir.empty()) {
      if (!o.config_file.empty() || !o.out_dir.empty() || !o.overrides.empty() || o.overwrite) {
        throw missing_arguments("run --resume DIR takes no config file, --out, --set or --overwrite: DIR/config.toml "
                                "is the config and DIR the output directory");
      }
      return;
    }
    if (o.config_file.empty() && o.out_dir.empty())
      throw missing_arguments("run needs a config file and --out DIR (a new run), or --resume DIR (an interrupted one)");
    if (o.config_file.empty()) throw missing_arguments("run needs a config file (e.g. scenarios/single_cell.toml)");
    if (o.out_dir.empty()) throw missing_arguments("run needs --out DIR: the directory for the run's outputs");
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"granseg: DEM simulation of vibrated granular gases in compartmentalized cells"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "granseg " + granseg::build_version());
  RunCommandOptions run_options;
  add_run_command(app, run_options);
  CLI::App* run = app.get_subcommand("run");

  std::string plot_dir, plot_model;
  CLI::App* plot = app.add_subcommand("plot", "draw PNG figures of a run, sweep, flux or model directory (python3-matplotlib)");
  plot->add_option("dir", plot_dir,
                   "a run directory (granseg run), a sweep directory (granseg sweep or a study of granseg reproduce), a "
                   "flux directory (granseg flux) or a model directory (granseg model)")
      ->required()
      ->check(CLI::ExistingDirectory);
  plot->add_option("--model", plot_model, "sweep plots: draw this granseg model --bifurcation directory's fixed points too")
      ->check(CLI::ExistingDirectory);
  plot->footer(
      "Writes into DIR: a run: profile.png, energy.png, and for a double cell eps1.png, fluxes.png,\n"
      "topview.png (with snapshots); a sweep: sweep.png; a flux scan: flux.png; a model: model_flux.png,\n"
      "model_eps.png, bifurcation.png.\n"
      "Example: granseg plot out/single_cell");

  CLI::App* reference = app.add_subcommand("config-reference", "print every config key as a Markdown table");
  reference->footer("Example: granseg config-reference > keys.md   (the same table as docs/config.md)");

  granseg::cli::add_flux_command(app);
  granseg::cli::add_model_command(app);
  granseg::cli::add_sweep_command(app);
  granseg::cli::add_reproduce_command(app);
  granseg::cli::add_design_command(app);
  // After the subcommands: CLI11 copies the parent's footer into subcommands made later.
  app.footer(fmt::format(
      "Example: granseg run scenarios/single_cell.toml --out out/single_cell && granseg plot out/single_cell\n"
      "Scenarios to start from: {} (single_cell.toml, double_cell_10hz.toml, sj10.toml).\n"
      "Every config key, its default and what it may be: docs/config.md (or granseg config-reference).\n"
      "granseg SUBCOMMAND --help shows a subcommand's options and an example.\n"
      "Exit status: 0 done, 2 a usage or config error, 3 a guard stopped the run, 128 + n a signal n, 1 other.",
      granseg::cli::source_subdir("scenarios", "single_cell.toml").string()));


  // A first word that is no subcommand (a typo) would read "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-' && app.get_subcommands([&](CLI::App* sub) { return sub->check_name(argv[1]); }).empty()) {
    std::string known;
    for (const CLI::App* sub : app.get_subcommands({})) known += (known.empty() ? "" : ", ") + sub->get_name();
    fmt::print(stderr, "granseg: unknown subcommand '{}' (the subcommands: {})\nRun with --help for more information.\n",
               argv[1], known);
    return kUsageErrorExit;
  }
  try {
    try {
      app.parse(argc, argv);  // flux, model, sweep and reproduce run inside parse(), from their callbacks
    } catch (const CLI::ParseError& e) {
      // --help and --version end here too (status 0); CLI11's own codes (105 for a missing
      // file, 106 a missing option, 109 an unknown one, ...) all become the one usage status.
      return app.exit(e) == 0 ? 0 : kUsageErrorExit;
    }
    if (*run) return run_command(run_options);
    if (*plot) {
      const std::string cmd = python_interpreter() + " " + shell_quote((python_dir() / "granseg_plot.py").string()) +
                              " " + shell_quote(plot_dir) + (plot_model.empty() ? "" : " --model " + shell_quote(plot_model));
      // granseg_plot.py exits 2 for a directory it cannot draw (no summary.json): the usage
      // status, passed on; anything else that fails (python itself, a traceback) is 1.
      const int status = std::system(cmd.c_str());
      if (status == 0) return 0;
      return WIFEXITED(status) && WEXITSTATUS(status) == kUsageErrorExit ? kUsageErrorExit : 1;
    }
    if (*reference) {
      fmt::print("{}", granseg::config_reference_markdown());
      return 0;
    }
  } catch (const UsageError& e) {
    fmt::print(stderr, "granseg: {}\n", e.what());
    return kUsageErrorExit;
  } catch (const granseg::ConfigError& e) {
    fmt::print(stderr, "granseg: config error: {}\n", e.what());
    return kUsageErrorExit;
  } catch (const granseg::FluxTableError& e) {
    fmt::print(stderr, "granseg: flux table error: {}\n", e.what());
    return kUsageErrorExit;
  } catch (const granseg::ContainmentError& e) {
    fmt::print(stderr, "granseg: run stopped: {}\n", e.what());
    return 3;
  } catch (const granseg::RunInterrupted& e) {
    fmt::print(stderr, "granseg: {}\n", e.what());
    return 128 + e.signal();
  } catch (const std::exception& e) {
    fmt::print(stderr, "granseg: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
