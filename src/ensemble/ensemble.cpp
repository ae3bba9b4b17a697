#include "ensemble/ensemble.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "core/clock_text.hpp"
#include "io/atomic_file.hpp"
#include "io/state_archive.hpp"
#include "measure/compartment_counter.hpp"
#include "run/run.hpp"
#include "run/stop_signal.hpp"
#include "scenario/scenario.hpp"

namespace granseg {

Config as_ensemble_run(Config config) {
  config.run.progress_interval = 0.0;
  return config;
}

nlohmann::json finished_summary(const EnsembleRun& run, bool refresh_rules) {
  const auto summary_file = run.dir / "summary.json";
  const auto config_file = run.dir / "config.toml";
  if (!std::filesystem::exists(summary_file) || !std::filesystem::exists(config_file)) return nullptr;
  const auto config_text = read_whole_file(config_file), summary_text = read_whole_file(summary_file);
  if (!config_text || !summary_text || !same_config(*config_text, resolve_config(as_ensemble_run(run.config))))
    return nullptr;
  nlohmann::json summary;
  try {
    summary = nlohmann::json::parse(*summary_text);
  } catch (const nlohmann::json::exception&) {
    return nullptr;  // unreadable: run it again
  }
  // A run finished under earlier segregation rules is analysed again, so that every table of a
  // study follows the current rules whichever build made its runs.
  if (refresh_rules && refresh_segregation(run.dir, summary)) write_file_atomic(summary_file, summary.dump(2) + "\n");
  return summary;
}

namespace {

std::vector<double> run_costs(const std::vector<EnsembleRun>& runs) {
  std::vector<double> costs;
  costs.reserve(runs.size());
  for (const auto& r : runs) costs.push_back(particle_steps_of(r.config));
  return costs;
}

// Longest first by the given costs, ties in input order.
std::vector<std::size_t> longest_first(const std::vector<double>& costs) {
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
  return order;
}

}  // namespace

// N x duration / dt, since dt (from t_c, so from the stiffness) varies between runs of a study
// as much as N does; the resolved duration, which for run.until_steady is its maximum.
double particle_steps_of(const Config& c) {
  try {
    const Config r = resolve_config(c);
    if (r.run.dt && *r.run.dt > 0.0) return static_cast<double>(r.particles.count) * r.run.duration / *r.run.dt;
  } catch (const ConfigError&) {
    // The run itself will report the error; order it by what is known.
  }
  return static_cast<double>(c.particles.count) * c.run.duration;
}

std::vector<std::size_t> longest_first(const std::vector<EnsembleRun>& runs) { return longest_first(run_costs(runs)); }

int ensemble_workers(const EnsembleOptions& options, std::size_t runs) {
  int w = options.workers;
  if (w <= 0) w = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return static_cast<int>(std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(w), runs)));
}

std::vector<EnsembleOutcome> run_ensemble(const std::vector<EnsembleRun>& runs, const EnsembleOptions& options) {
  std::vector<EnsembleOutcome> outcomes(runs.size());
  const std::vector<double> costs = run_costs(runs);  // resolving a config is not free: once per run
  const std::vector<std::size_t> order = longest_first(costs);

  double total_cost = 0.0;
  for (double c : costs) total_cost += c;

  std::mutex mutex;
  std::condition_variable changed;
  std::size_t next = 0, finished = 0, failed = 0, interrupted = 0, reused = 0;
  double done_cost = 0.0, reused_cost = 0.0;
  std::vector<std::string> running;
  const auto begin = std::chrono::steady_clock::now();

  const auto report = [&](const std::string& event) {  // called with the mutex held
    if (options.quiet) return;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    const double computed = done_cost - reused_cost, left = total_cost - done_cost;
    std::string eta = "-";
    if (computed > 0.0) eta = clock_text(wall * left / computed);
    std::string in_flight;
    for (const auto& l : running) in_flight += (in_flight.empty() ? "" : ", ") + l;
    const std::string line =
        fmt::format("granseg: {}runs {}/{} done{}{}{}  wall {}  ETA {}{}{}", options.tag, finished, runs.size(),
                    reused ? fmt::format(" ({} reused)", reused) : "", failed ? fmt::format(", {} FAILED", failed) : "",
                    interrupted ? fmt::format(", {} interrupted (resumable)", interrupted) : "",
                    clock_text(wall), eta, event.empty() ? "" : "  " + event,
                    in_flight.empty() ? "" : "  running: " + in_flight);
    std::fprintf(stderr, "%s\n", line.c_str());
    std::fflush(stderr);
  };

  const auto worker = [&]() {
    for (;;) {
      std::size_t i;
      {
        std::lock_guard lock(mutex);
        if (next == order.size() || stop_signal() != 0) {  // on SIGINT/SIGTERM, start no more runs
          changed.notify_all();  // the main thread may be waiting for exactly this
          return;
        }
        i = order[next++];
        running.push_back(runs[i].label);
      }
      EnsembleRun run = runs[i];
      run.config = as_ensemble_run(run.config);
      EnsembleOutcome out;
      try {
        out.summary = finished_summary(run);
        if (!out.summary.is_null()) {
          out.reused = true;
        } else if (options.reuse_only) {
          out.error = "not finished (its rank failed or was stopped)";
        } else {
          // A finished run of another config is replaced: say so, and how it differs.
          if (const auto old = read_whole_file(run.dir / "config.toml");
              old && std::filesystem::exists(run.dir / "summary.json")) {
            const std::string diff = first_config_difference(*old, resolve_config(run.config));
            std::fprintf(stderr, "granseg: %s: replacing the finished run in %s, of another config (%s)\n",
                         run.label.c_str(), run.dir.string().c_str(),
                         diff.empty() ? "a derived value or a key this build no longer reads" : diff.c_str());
          }
          RunOptions ro;
          ro.resume = true;  // an interrupted run goes on from its checkpoint
          try {
            out.summary = run_to_directory(run.config, run.dir, ro);
          } catch (const CheckpointError& e) {
            // A checkpoint this build cannot continue (another build, damaged): start over.
            std::fprintf(stderr, "granseg: %s: %s; running it again from t = 0\n", run.label.c_str(), e.what());
            out.summary = run_to_directory(run.config, run.dir);
          }
        }
      } catch (const RunInterrupted&) {
        out.summary = nullptr;
        out.interrupted = true;
        out.error = "interrupted, resumable (checkpoint written)";
      } catch (const std::exception& e) {
        out.summary = nullptr;
        out.error = e.what();
      }
      std::lock_guard lock(mutex);
      running.erase(std::find(running.begin(), running.end(), run.label));
      ++finished;
      done_cost += costs[i];
      if (out.reused) {
        ++reused;
        reused_cost += costs[i];
      }
      if (out.interrupted) ++interrupted;
      else if (!out.error.empty()) ++failed;
      const std::string event = out.interrupted     ? fmt::format("{} {}", run.label, out.error)
                                : !out.error.empty() ? fmt::format("{} FAILED: {}", run.label, out.error)
                                : out.reused       ? fmt::format("{} reused", run.label)
                                                   : fmt::format("{} finished", run.label);
      outcomes[i] = std::move(out);
      report(event);
      changed.notify_all();
    }
  };

  const int nworkers = ensemble_workers(options, runs.size());
  if (!options.quiet) {
    std::fprintf(stderr, "granseg: %s%zu runs on %d worker%s\n", options.tag.c_str(), runs.size(), nworkers,
                 nworkers == 1 ? "" : "s");
  }
  std::vector<std::thread> pool;
  for (int w = 0; w < nworkers; ++w) pool.emplace_back(worker);
  {
    std::unique_lock lock(mutex);
    // All done, or stopped by a signal and the runs in flight have finished.
    while (finished < runs.size() && !(stop_signal() != 0 && finished == next)) {
      if (options.progress_interval > 0.0) {
        const auto status = changed.wait_for(lock, std::chrono::duration<double>(options.progress_interval));
        if (status == std::cv_status::timeout && finished < runs.size()) report("");
      } else {
        changed.wait(lock);
      }
    }
  }
  for (auto& t : pool) t.join();
  for (std::size_t k = next; k < order.size(); ++k) {
    outcomes[order[k]].error = "not started: stopped by a signal";
    outcomes[order[k]].interrupted = true;
  }
  return outcomes;
}

}  // namespace granseg
