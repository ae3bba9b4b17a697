#pragma once
// One run end to end: resolve the config, build the scenario, step it with its observers,
// write every output into the run directory; checkpoints on the way, resume from them.
#include <filesystem>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "config/config.hpp"

namespace granseg {

struct RunOptions {
  // Continue from DIR/checkpoint.bin when there is one for this same config (otherwise start
  // at t = 0). A resumed run ends bitwise as the uninterrupted one would.
  bool resume = false;
  bool announce_resume = false;  // say so on stderr
};

// SIGINT/SIGTERM stopped the run after writing a checkpoint.
class RunInterrupted : public std::runtime_error {
 public:
  RunInterrupted(int signal, std::filesystem::path dir, double time);
  RunInterrupted(int signal, const std::string& message) : std::runtime_error(message), signal_(signal) {}
  int signal() const { return signal_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  int signal_;
  std::filesystem::path dir_;
};

// Outputs in out_dir: config.toml (resolved), timeseries.csv, profile.csv, summary.json,
// final_state.csv, checkpoint.bin. Returns the summary. Throws ConfigError for bad input,
// ContainmentError when a guard stops the run, RunInterrupted on a stop signal.
nlohmann::json run_to_directory(const Config& config, const std::filesystem::path& out_dir,
                                const RunOptions& options = {});

// `granseg run --resume DIR`: the run of DIR/config.toml, from its last checkpoint.
nlohmann::json resume_directory(const std::filesystem::path& dir);

// Whether a config.toml's text holds this resolved config (whatever build wrote it).
bool same_config(const std::string& file_text, const Config& resolved);

}  // namespace granseg
