#pragma once
// DIR/checkpoint.bin: the complete state of a run between two steps (system and every
// observer), with the resolved config and the build that wrote it. Written atomically
// (temporary file, fsync, rename), so a kill at any moment leaves the previous one intact.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "engine/observer.hpp"
#include "engine/system.hpp"

namespace granseg {

std::filesystem::path checkpoint_path(const std::filesystem::path& dir);

// The cost of a run so far, over all the processes (segments) that computed it: a resumed
// run's summary reports the wall time and speed of the whole run, not of its last segment.
struct RunCost {
  double wall_time_s = 0.0;    // wall-clock seconds spent stepping, all segments together
  std::uint64_t segments = 0;  // processes that stepped it (1 + the number of resumes)
};

void write_checkpoint(const std::filesystem::path& dir, const std::string& config_text, System& system,
                      std::span<Observer* const> observers, RunCost cost);

// Restores system and observers (built from the same config) from DIR/checkpoint.bin and
// returns the cost up to it. Throws CheckpointError when the file is damaged or belongs to
// another config or build.
RunCost read_checkpoint(const std::filesystem::path& dir, const std::string& config_text, System& system,
                        std::span<Observer* const> observers);

}  // namespace granseg
