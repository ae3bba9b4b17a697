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
  // Remove the outputs of an earlier run in DIR first (remove_run_outputs), once the new
  // config has passed every check: `granseg run --overwrite`.
  bool replace_earlier_run = false;
};

// What a directory holds, as far as granseg's runs go.
struct RunDirectoryContents {
  bool finished = false;        // summary.json: a run completed there
  bool started = false;         // config.toml without summary.json: a run was interrupted (or is running)
  bool has_checkpoint = false;  // checkpoint.bin: `granseg run --resume` can go on from it
  // failed_state.csv without summary.json: a guard stopped the run, and resumed (same build,
  // config and checkpoint) it would stop at the same step again.
  bool guard_stopped = false;
};
// The state a guard stopped a run at, written into its directory.
inline constexpr const char* kFailedStateFile = "failed_state.csv";
RunDirectoryContents inspect_run_directory(const std::filesystem::path& dir);

// Removes every file and directory a run writes into DIR (config.toml, the outputs, the
// checkpoint, snapshots/), so that nothing of an earlier run is mistaken for the new one's.
void remove_run_outputs(const std::filesystem::path& dir);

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
// final_state.csv, checkpoint.bin. Returns the summary. Throws ConfigError for bad input
// (checked in full, initial state file included, before out_dir is created or written to),
// ContainmentError when a guard stops the run, RunInterrupted on a stop signal.
nlohmann::json run_to_directory(const Config& config, const std::filesystem::path& out_dir,
                                const RunOptions& options = {});

struct ResumeOutcome {
  nlohmann::json summary;
  bool already_complete = false;  // DIR held a finished run: nothing was run or written
};

// `granseg run --resume DIR`: the run of DIR/config.toml, from its last checkpoint. A
// finished run is left as it is.
ResumeOutcome resume_directory(const std::filesystem::path& dir);

// Whether a config.toml's text holds this resolved config (whatever build wrote it).
bool same_config(const std::string& file_text, const Config& resolved);
// For a config.toml that is not the same config: the first key whose value differs (or that
// one of the two lacks), as "key: old -> new"; empty when no key differs (a [derived] value,
// or a file this build cannot read).
std::string first_config_difference(const std::string& file_text, const Config& resolved);

}  // namespace granseg
