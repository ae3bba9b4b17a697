#include "run/run.hpp"

#include <chrono>
#include <cmath>
#include <fstream>

#include <fmt/format.h>

#include "core/constants.hpp"
#include "io/atomic_file.hpp"
#include "io/particle_csv.hpp"
#include "scenario/scenario.hpp"

namespace granseg {

nlohmann::json run_to_directory(const Config& config, const std::filesystem::path& out_dir) {
  const Config resolved = resolve_config(config);
  std::filesystem::create_directories(out_dir);
  // A summary.json means "finished" (ensembles reuse such runs): a stale one must not outlive
  // the config it belonged to. config.toml is written before the run starts, so even an
  // interrupted run says what it was.
  std::filesystem::remove(out_dir / "summary.json");
  write_file_atomic(out_dir / "config.toml", config_to_string(resolved));

  Scenario sc = build_scenario(resolved, out_dir);
  System& sys = *sc.system;
  const auto observers = sc.observer_list();

  const auto t0 = std::chrono::steady_clock::now();
  for (Observer* o : observers) o->start(sys);
  sys.advance(sc.total_steps, observers);
  for (Observer* o : observers) o->finish(sys);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const double n = static_cast<double>(sys.particles().size());
  const double particle_steps = n * static_cast<double>(sc.total_steps);
  nlohmann::json summary;
  summary["granseg_version"] = GRANSEG_VERSION;
  summary["cell"] = resolved.cell.kind;
  summary["N"] = sys.particles().size();
  summary["dt"] = sys.dt();
  summary["t_c"] = sys.pair_law().duration();
  summary["t_c_wall"] = sys.wall_law().duration();
  summary["gamma_n"] = sys.pair_law().gamma_n;
  summary["gamma_n_wall"] = sys.wall_law().gamma_n;
  summary["steps"] = sc.total_steps;
  summary["simulated_time"] = sys.time();
  summary["wall_time_s"] = wall;
  summary["particle_steps_per_second"] = wall > 0 ? particle_steps / wall : 0.0;
  summary["ns_per_particle_step"] = particle_steps > 0 ? 1e9 * wall / particle_steps : 0.0;
  summary["neighbor_list_builds"] = sys.neighbor_list().builds();
  nlohmann::json geometry = {{"kind", resolved.cell.kind},
                              {"length", resolved.cell.length},
                              {"width", resolved.cell.width},
                              {"height", resolved.cell.height}};
  if (resolved.cell.kind == "double") {
    geometry["window_center"] = resolved.window.center;
    geometry["window_width"] = resolved.window.width;
    geometry["window_bottom"] = resolved.window.bottom;
    geometry["window_height"] = *resolved.window.height;
  }
  summary["geometry"] = geometry;
  summary["drive"] = {{"amplitude", resolved.drive.amplitude},
                      {"frequency", resolved.drive.frequency},
                      {"Gamma", resolved.drive.amplitude * std::pow(2.0 * kPi * resolved.drive.frequency, 2) /
                                    kStandardGravity}};
  summary["steady_interval"] = {{"start", sc.steady.start}, {"end", sc.steady.end}, {"blocks", sc.steady.blocks}};
  summary["energy"] = {{"work_by_walls", sys.ledger().work_by_walls},
                       {"dissipated", sys.ledger().dissipated},
                       {"kinetic_translational", sys.kinetic_translational()},
                       {"kinetic_rotational", sys.kinetic_rotational()}};
  for (Observer* o : observers) {
    o->write_summary(summary);
    o->write_files(out_dir);
  }
  write_particle_csv(out_dir / "final_state.csv", sys.particles());
  write_file_atomic(out_dir / "summary.json", summary.dump(2) + "\n");  // last: marks the run finished
  return summary;
}

}  // namespace granseg
