#pragma once
// One run end to end: resolve the config, build the scenario, step it with its observers,
// write every output into the run directory.
#include <filesystem>

#include <nlohmann/json.hpp>

#include "config/config.hpp"

namespace granseg {

// Outputs in out_dir: config.toml (resolved), timeseries.csv, profile.csv, summary.json,
// final_state.csv. Returns the summary. Throws ConfigError for bad input.
nlohmann::json run_to_directory(const Config& config, const std::filesystem::path& out_dir);

}  // namespace granseg
