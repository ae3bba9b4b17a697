// granseg command line: run a scenario, sweep a grid of them, measure the flux function, solve the
// flux model, reproduce the paper's studies, plot a run directory, print the config reference.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cli/commands.hpp"
#include "cli/tool_paths.hpp"
#include "config/config.hpp"
#include "core/build_info.hpp"
#include "flux/flux_table.hpp"
#include "measure/containment_guard.hpp"
#include "run/run.hpp"
#include "run/stop_signal.hpp"

using granseg::cli::python_dir;
using granseg::cli::python_interpreter;
using granseg::cli::shell_quote;

int main(int argc, char** argv) {
  CLI::App app{"granseg: DEM simulation of vibrated granular gases in compartmentalized cells"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "granseg " + granseg::build_version());

  std::string config_file, out_dir, resume_dir;
  std::vector<std::string> overrides;
  CLI::App* run = app.add_subcommand("run", "run one scenario; outputs go to --out DIR");
  auto* config_opt =
      run->add_option("config", config_file, "scenario TOML file (see docs/config.md)")->check(CLI::ExistingFile);
  auto* out_opt = run->add_option("--out,-o", out_dir, "output directory (created)");
  auto* set_opt = run->add_option("--set", overrides, "override a config key: --set section.key=value (repeatable)");
  auto* resume_opt = run->add_option("--resume", resume_dir,
                                     "continue the run in DIR from its last checkpoint (DIR/config.toml is the config)")
                         ->check(CLI::ExistingDirectory);
  resume_opt->excludes(config_opt)->excludes(out_opt)->excludes(set_opt);
  run->callback([&]() {
    if (resume_dir.empty() && (config_file.empty() || out_dir.empty())) {
      throw CLI::RequiredError("run needs a config and --out DIR, or --resume DIR");
    }
  });

  std::string plot_dir;
  CLI::App* plot = app.add_subcommand("plot", "draw PNG figures of a run directory (python3-matplotlib)");
  plot->add_option("dir", plot_dir, "run, sweep, flux or model directory")->required()->check(CLI::ExistingDirectory);
  std::string plot_model;
  plot->add_option("--model", plot_model, "sweep plots: draw this granseg model --bifurcation directory's fixed points too")
      ->check(CLI::ExistingDirectory);

  CLI::App* reference = app.add_subcommand("config-reference", "print every config key as a Markdown table");

  granseg::cli::add_flux_command(app);
  granseg::cli::add_model_command(app);
  granseg::cli::add_sweep_command(app);
  granseg::cli::add_reproduce_command(app);

  try {
    try {
      app.parse(argc, argv);  // flux and model run inside parse(), from their callbacks
    } catch (const CLI::ParseError& e) {
      return app.exit(e);
    }
    if (*run) {
      granseg::install_stop_handlers();  // run and flux only: other commands keep the default Ctrl-C
      nlohmann::json summary;
      if (!resume_dir.empty()) {
        summary = granseg::resume_directory(resume_dir);
        out_dir = resume_dir;
      } else {
        summary = granseg::run_to_directory(granseg::load_config(config_file, overrides), out_dir);
      }
      fmt::print(stderr, "granseg: wrote {} ({} steps, {:.1f} s wall, {:.3g} particle-steps/s)\n", out_dir,
                 summary["steps"].get<std::uint64_t>(), summary["wall_time_s"].get<double>(),
                 summary["particle_steps_per_second"].get<double>());
      return 0;
    }
    if (*plot) {
      const std::string cmd = python_interpreter() + " " + shell_quote((python_dir() / "granseg_plot.py").string()) +
                              " " + shell_quote(plot_dir) + (plot_model.empty() ? "" : " --model " + shell_quote(plot_model));
      const int rc = std::system(cmd.c_str());
      return rc == 0 ? 0 : 1;
    }
    if (*reference) {
      fmt::print("{}", granseg::config_reference_markdown());
      return 0;
    }
  } catch (const granseg::ConfigError& e) {
    fmt::print(stderr, "granseg: config error: {}\n", e.what());
    return 2;
  } catch (const granseg::FluxTableError& e) {
    fmt::print(stderr, "granseg: flux table error: {}\n", e.what());
    return 2;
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
