#pragma once
// Config -> a ready-to-run system with its measurements. Scenarios are built from the
// config only; nothing about a cell is hard-coded elsewhere.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "config/config.hpp"
#include "engine/observer.hpp"
#include "engine/system.hpp"
#include "measure/steady_interval.hpp"
#include "measure/steady_stop.hpp"
#include "measure/time_series.hpp"

namespace granseg {

struct Scenario {
  Config config;  // resolved: every derived value filled in
  std::unique_ptr<System> system;
  std::vector<std::unique_ptr<Observer>> observers;  // called in this order after each step
  TimeSeriesWriter* timeseries = nullptr;            // one of the observers
  std::uint64_t total_steps = 0;  // with run.until_steady: the most the run may take
  // With run.until_steady the steady interval is known only at the end (the second half of the
  // run made, measure/steady_interval.hpp): steady_chunk_steps > 0 then, and steady holds only
  // the block count until the run loop sets it.
  SteadyInterval steady;
  std::uint64_t steady_chunk_steps = 0;
  SteadyStop* steady_stop = nullptr;  // run.until_steady: the observer that decides the end

  std::vector<Observer*> observer_list() const;
};

// Fill in every derived value (dt, tangential damping, steady interval start) and check
// what needs physics to check (dt against t_c, fit, windows on their wall). Throws ConfigError.
Config resolve_config(const Config& config);

// out_dir: where timeseries.csv is streamed; empty keeps the time series in memory only.
Scenario build_scenario(const Config& config, const std::filesystem::path& out_dir = {});

// Cell kinds, one file each.
Scenario build_single_cell(const Config& resolved, const std::filesystem::path& out_dir);
void check_single_cell(const Config& config);
Scenario build_double_cell(const Config& resolved, const std::filesystem::path& out_dir);
void resolve_double_cell(Config& config);  // fills the pistons and the window height, checks

// Steps of length dt in an interval (at least 1).
std::uint64_t steps_in(double interval, double dt);

}  // namespace granseg
