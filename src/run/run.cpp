#include "run/run.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "core/constants.hpp"
#include "core/build_info.hpp"
#include "io/atomic_file.hpp"
#include "io/particle_csv.hpp"
#include "measure/containment_guard.hpp"
#include "run/checkpoint_file.hpp"
#include "run/stop_signal.hpp"
#include "scenario/scenario.hpp"

namespace granseg {

namespace {
// The text after the leading comment lines (which name the build that wrote it).
std::string_view without_header(std::string_view text) {
  while (text.starts_with('#')) {
    const auto eol = text.find('\n');
    text = eol == std::string_view::npos ? std::string_view{} : text.substr(eol + 1);
  }
  return text;
}
}  // namespace

// The text as written, or else the file read back and resolved by this build: a key added
// since the file was written then takes its default, which by the rule for new keys (a default
// that keeps the earlier behaviour bitwise, docs/config.md) is what the older build ran. Every
// key the older build knew is written out in the file, so a changed default or value differs.
// Reading a file derives its [derived] values again, with this build's formulas; so the
// values the file records must also be the ones this build derives (a changed formula for dt
// or gamma_t is another run).
bool same_config(const std::string& file_text, const Config& resolved) {
  const std::string want = config_to_string(resolved);
  if (without_header(file_text) == without_header(want)) return true;
  try {
    if (without_header(config_to_string(resolve_config(load_config_string(file_text)))) != without_header(want))
      return false;
    const toml::table had = toml::parse(file_text), has = toml::parse(want);
    const toml::table* a = had["derived"].as_table();
    const toml::table* b = has["derived"].as_table();
    return (a == nullptr && b == nullptr) || (a && b && *a == *b);
  } catch (const std::exception&) {
    return false;  // a file this build cannot read (a key since removed or renamed): another run
  }
}

namespace {
// Every value of a table by its dotted key, [derived] left out, printed as TOML (numbers in
// their shortest form).
void flatten(const toml::table& t, const std::string& prefix, std::map<std::string, std::string>& out) {
  for (const auto& [k, v] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (key == "derived") continue;
    if (const toml::table* sub = v.as_table()) {
      flatten(*sub, key, out);
    } else if (const auto* d = v.as_floating_point()) {
      out[key] = fmt::format("{}", d->get());  // the shortest text that reads back the same
    } else {
      std::ostringstream text;
      v.visit([&](const auto& node) { text << node; });
      out[key] = text.str();
    }
  }
}
}  // namespace

std::string first_config_difference(const std::string& file_text, const Config& resolved) {
  // The file as this build reads it (a key added since takes its default, as same_config has
  // it), or as written if this build cannot read it.
  std::map<std::string, std::string> had, has;
  try {
    flatten(toml::parse(config_to_string(resolve_config(load_config_string(file_text)))), "", had);
  } catch (const std::exception&) {
    try {
      flatten(toml::parse(file_text), "", had);
    } catch (const std::exception&) {
      return "";
    }
  }
  flatten(toml::parse(config_to_string(resolved)), "", has);
  for (const auto& [key, value] : has) {
    const auto it = had.find(key);
    if (it == had.end()) return fmt::format("{}: (absent) -> {}", key, value);
    if (it->second != value) return fmt::format("{}: {} -> {}", key, it->second, value);
  }
  for (const auto& [key, value] : had)
    if (!has.count(key)) return fmt::format("{}: {} -> (absent)", key, value);
  return "";
}

namespace {
bool resumable(const std::filesystem::path& dir, const Config& resolved) {
  if (!std::filesystem::exists(checkpoint_path(dir))) return false;
  const auto config_text = read_whole_file(dir / "config.toml");
  return config_text && same_config(*config_text, resolved);
}

// The wall time of a run over its segments: those before this process (from the checkpoint)
// and this one's, from the moment it began stepping.
class RunClock {
 public:
  explicit RunClock(RunCost earlier) : earlier_(earlier) {}
  RunCost cost() const {
    return {earlier_.wall_time_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(),
            earlier_.segments + 1};
  }

 private:
  RunCost earlier_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Steps the run to its end, in slices, with a checkpoint every checkpoint_steps (0: none) and
// a look at the stop flag between slices. The end is total_steps, or with run.until_steady the
// step at which sc.steady_stop decides the plateau is reached: slices end at its checks, so
// that the run stops at that very step (the decision is part of the checkpointed state).
void step_to_end(Scenario& sc, const std::filesystem::path& out_dir, const std::string& config_text,
                 std::span<Observer* const> observers, const RunClock& clock) {
  System& sys = *sc.system;
  const std::uint64_t every = sc.config.run.checkpoint_interval > 0.0
                                  ? steps_in(sc.config.run.checkpoint_interval, sys.dt())
                                  : 0;
  const auto done = [&] {
    return sys.step_count() >= sc.total_steps || (sc.steady_stop && sc.steady_stop->stopped());
  };
  constexpr std::uint64_t kSlice = 2048;  // steps between looks at the stop flag (~ms)
  while (!done()) {
    std::uint64_t until = sc.total_steps;
    if (every) until = std::min(until, (sys.step_count() / every + 1) * every);
    while (sys.step_count() < until && !done()) {
      std::uint64_t n = std::min(kSlice, until - sys.step_count());
      if (sc.steady_stop) n = std::min(n, sc.steady_stop->next_check() - sys.step_count());
      try {
        sys.advance(n, observers);
      } catch (const ContainmentError& e) {
        write_particle_csv(out_dir / kFailedStateFile, sys.snapshot());
        const auto ckpt = checkpoint_path(out_dir);
        throw ContainmentError(fmt::format("{}\nThe state at that step is in {}{}.", e.what(),
                                           (out_dir / kFailedStateFile).string(),
                                           std::filesystem::exists(ckpt)
                                               ? "; the last checkpoint before it is " + ckpt.string()
                                               : std::string("; no checkpoint was written before it")));
      }
      if (const int sig = stop_signal()) {
        write_checkpoint(out_dir, config_text, sys, observers, clock.cost());
        throw RunInterrupted(sig, out_dir, sys.time());
      }
    }
    if (!done()) write_checkpoint(out_dir, config_text, sys, observers, clock.cost());
  }
  // At the end too: should summary.json be lost, a resume writes the outputs again from here.
  write_checkpoint(out_dir, config_text, sys, observers, clock.cost());
}

// Every file and directory a run writes (the observers' files included), and the figures
// `granseg plot` draws of it (python/granseg_plot.py), which would show the run replaced.
constexpr std::array kRunOutputs = {"summary.json",    "config.toml",      "timeseries.csv", "profile.csv",
                                    "final_state.csv", kFailedStateFile,   "checkpoint.bin", "snapshots",
                                    "profile.png",     "energy.png",       "eps1.png",       "fluxes.png",
                                    "topview.png"};
}  // namespace

RunDirectoryContents inspect_run_directory(const std::filesystem::path& dir) {
  RunDirectoryContents c;
  c.finished = std::filesystem::exists(dir / "summary.json");
  c.started = !c.finished && std::filesystem::exists(dir / "config.toml");
  c.has_checkpoint = std::filesystem::exists(checkpoint_path(dir));
  c.guard_stopped = !c.finished && std::filesystem::exists(dir / kFailedStateFile);
  return c;
}

void remove_run_outputs(const std::filesystem::path& dir) {
  for (const char* name : kRunOutputs) std::filesystem::remove_all(dir / name);
  // Temporaries left by a kill during an atomic write: NAME.tmp.<pid>.<thread> (atomic_file).
  if (!std::filesystem::is_directory(dir)) return;
  std::vector<std::filesystem::path> stale;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string file = entry.path().filename().string();
    for (const char* name : kRunOutputs)
      if (file.rfind(std::string(name) + ".tmp", 0) == 0) stale.push_back(entry.path());
  }
  for (const auto& p : stale) std::filesystem::remove(p);
}

RunInterrupted::RunInterrupted(int signal, std::filesystem::path dir, double time)
    : std::runtime_error(fmt::format("interrupted by {} at t = {:.6g} s; checkpoint written. Resume with: granseg run "
                                     "--resume {}",
                                     signal == SIGTERM ? "SIGTERM" : signal == SIGINT ? "SIGINT" : "a signal", time,
                                     dir.string())),
      signal_(signal), dir_(std::move(dir)) {}

nlohmann::json run_to_directory(const Config& config, const std::filesystem::path& out_dir, const RunOptions& options) {
  const Config resolved = resolve_config(config);
  // Built before anything is written: reading the initial state (its file, columns, row count,
  // positions) is the last check a config can fail, and a refused run must leave nothing.
  Scenario sc = build_scenario(resolved, out_dir);
  System& sys = *sc.system;
  const auto observers = sc.observer_list();

  if (options.replace_earlier_run) remove_run_outputs(out_dir);
  std::filesystem::create_directories(out_dir);
  const bool resuming = options.resume && resumable(out_dir, resolved);
  const std::string config_text = config_to_string(resolved);
  if (!resuming) {
    // A summary.json means "finished" (ensembles reuse such runs), a checkpoint.bin "can go
    // on": neither may outlive the config it belonged to. config.toml is written before the
    // run starts, so even an interrupted run says what it was. A failed_state.csv (a guard
    // stopped the run before) would mark this new one as stopped too.
    std::filesystem::remove(out_dir / "summary.json");
    std::filesystem::remove(checkpoint_path(out_dir));
    std::filesystem::remove(out_dir / kFailedStateFile);
    write_file_atomic(out_dir / "config.toml", config_text);
  }

  RunCost earlier;
  if (!resuming) {
    for (Observer* o : observers) o->start(sys);
  } else {
    earlier = read_checkpoint(out_dir, config_text, sys, observers);
    for (Observer* o : observers) o->resume(sys);
    if (options.announce_resume) {
      fmt::print(stderr, "granseg: resuming {} at t = {:.6g} s (step {} of {})\n", out_dir.string(), sys.time(),
                 sys.step_count(), sc.total_steps);
    }
  }
  const RunClock clock(earlier);
  step_to_end(sc, out_dir, config_text, observers, clock);
  if (sc.steady_chunk_steps) {
    sc.steady.start = static_cast<double>(adaptive_steady_start_step(sys.step_count(), sc.steady_chunk_steps)) * sys.dt();
    sc.steady.end = sys.time();
  }
  for (Observer* o : observers) o->finish(sys);
  const RunCost cost = clock.cost();
  const double wall = cost.wall_time_s;

  const double n = static_cast<double>(sys.size());
  // Every step of the run, over all its segments, as is the wall time.
  const double particle_steps = n * static_cast<double>(sys.step_count());
  nlohmann::json summary;
  summary["granseg_version"] = build_version();
  summary["cell"] = resolved.cell.kind;
  summary["N"] = sys.size();
  summary["dt"] = sys.dt();
  summary["t_c"] = sys.pair_law().duration();
  summary["t_c_wall"] = sys.wall_law().duration();
  summary["gamma_n"] = sys.pair_law().gamma_n;
  summary["gamma_n_wall"] = sys.wall_law().gamma_n;
  summary["steps"] = sys.step_count();
  summary["simulated_time"] = sys.time();
  summary["wall_time_s"] = wall;
  summary["run_segments"] = cost.segments;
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
    geometry["divider_thickness"] = resolved.cell.divider_thickness;
  }
  summary["geometry"] = geometry;
  summary["drive"] = {{"amplitude", resolved.drive.amplitude},
                      {"frequency", resolved.drive.frequency},
                      {"Gamma", vibration_gamma(resolved.drive.amplitude, resolved.drive.frequency)}};
  summary["steady_interval"] = {{"start", sc.steady.start}, {"end", sc.steady.end}, {"blocks", sc.steady.blocks}};
  // Why the run ended where it did; with run.until_steady the SteadyStop observer writes it.
  if (!sc.steady_stop) summary["stop"] = {{"reason", "fixed_duration"}, {"time", sys.time()}};
  summary["energy"] = {{"work_by_walls", sys.ledger().work_by_walls},
                       {"dissipated", sys.ledger().dissipated},
                       {"kinetic_translational", sys.kinetic_translational()},
                       {"kinetic_rotational", sys.kinetic_rotational()}};
  for (Observer* o : observers) {
    o->write_summary(summary);
    o->write_files(out_dir);
  }
  write_particle_csv(out_dir / "final_state.csv", sys.snapshot());
  write_file_atomic(out_dir / "summary.json", summary.dump(2) + "\n");  // last: marks the run finished
  return summary;
}

ResumeOutcome resume_directory(const std::filesystem::path& dir) {
  const auto config_file = dir / "config.toml";
  if (!std::filesystem::exists(config_file)) {
    throw ConfigError("--resume", dir.string() + " has no config.toml: not a granseg run directory");
  }
  if (const auto summary_text = read_whole_file(dir / "summary.json")) {
    // Finished: rerunning it from the final checkpoint would only rewrite the same outputs
    // (and the summary's wall time with that of a run of zero steps).
    try {
      return {nlohmann::json::parse(*summary_text), true};
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError("--resume", fmt::format("{} holds a summary.json that is not JSON ({}): the run finished, but "
                                                "its summary is damaged",
                                                dir.string(), e.what()));
    }
  }
  // The same build from the same checkpoint (or from t = 0) with the same config meets the same
  // step: a run a guard stopped would stop there again.
  if (inspect_run_directory(dir).guard_stopped) {
    throw ConfigError("--resume", fmt::format("{} holds a run a guard stopped (failed_state.csv): resumed, it would "
                                              "stop at the same step. Change what its message said and start again "
                                              "(granseg run CONFIG --out {} --overwrite)",
                                              dir.string(), dir.string()));
  }
  const Config config = load_config(config_file);
  if (!std::filesystem::exists(checkpoint_path(dir))) {
    fmt::print(stderr, "granseg: {} has no checkpoint yet; starting the run from t = 0\n", dir.string());
  }
  RunOptions o;
  o.resume = true;
  o.announce_resume = true;
  return {run_to_directory(config, dir, o), false};
}

}  // namespace granseg
