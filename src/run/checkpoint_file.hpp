#pragma once
// DIR/checkpoint.bin: the complete state of a run between two steps (system and every
// observer), with the resolved config and the build that wrote it. Written atomically
// (temporary file, fsync, rename), so a kill at any moment leaves the previous one intact.
#include <filesystem>
#include <span>
#include <string>

#include "engine/observer.hpp"
#include "engine/system.hpp"

namespace granseg {

std::filesystem::path checkpoint_path(const std::filesystem::path& dir);

void write_checkpoint(const std::filesystem::path& dir, const std::string& config_text, System& system,
                      std::span<Observer* const> observers);

// Restores system and observers (built from the same config) from DIR/checkpoint.bin. Throws
// CheckpointError when the file is damaged or belongs to another config or build.
void read_checkpoint(const std::filesystem::path& dir, const std::string& config_text, System& system,
                     std::span<Observer* const> observers);

}  // namespace granseg
