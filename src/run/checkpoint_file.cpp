#include "run/checkpoint_file.hpp"

#include <cstdint>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "core/build_info.hpp"
#include "io/atomic_file.hpp"
#include "io/state_archive.hpp"

namespace granseg {
namespace {

constexpr std::string_view kMagic = "GRANSEG-CHECKPOINT 2\n";  // 2: with the run's cost

std::uint64_t fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void visit(StateArchive& a, const std::string& config_text, System& system, std::span<Observer* const> observers,
           RunCost& cost) {
  std::string version = build_version();
  a.field("build", version);
  if (a.reading() && version != build_version()) {
    throw CheckpointError(fmt::format(
        "checkpoint was written by granseg {}, this is {}: resume with that build (results could differ "
        "otherwise), or start the run again",
        version, build_version()));
  }
  std::string config = config_text;
  a.field("config", config);
  if (a.reading() && config != config_text) {
    throw CheckpointError("checkpoint belongs to another config than the run directory's config.toml");
  }
  a.field("wall_time_s", cost.wall_time_s);
  a.field("segments", cost.segments);
  system.checkpoint(a);
  for (std::size_t k = 0; k < observers.size(); ++k) {
    a.expect("observer", static_cast<std::uint64_t>(k));
    observers[k]->checkpoint(a);
  }
  a.expect("observers", static_cast<std::uint64_t>(observers.size()));
}

}  // namespace

std::filesystem::path checkpoint_path(const std::filesystem::path& dir) { return dir / "checkpoint.bin"; }

void write_checkpoint(const std::filesystem::path& dir, const std::string& config_text, System& system,
                      std::span<Observer* const> observers, RunCost cost) {
  StateArchive a = StateArchive::for_writing();
  visit(a, config_text, system, observers, cost);
  const std::string& payload = a.bytes();
  std::string file(kMagic);
  const std::uint64_t size = payload.size(), sum = fnv1a(payload);
  file.append(reinterpret_cast<const char*>(&size), sizeof size);
  file += payload;
  file.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  write_file_atomic(checkpoint_path(dir), file);
}

RunCost read_checkpoint(const std::filesystem::path& dir, const std::string& config_text, System& system,
                        std::span<Observer* const> observers) {
  const auto path = checkpoint_path(dir);
  const auto contents = read_whole_file(path);
  if (!contents) throw CheckpointError("cannot read " + path.string());
  const std::string& file = *contents;
  const auto damaged = [&](const char* why) { return CheckpointError(path.string() + " is damaged: " + why); };
  if (file.compare(0, kMagic.size(), kMagic) != 0) {
    constexpr std::string_view kFamily = "GRANSEG-CHECKPOINT ";
    if (file.compare(0, kFamily.size(), kFamily) == 0) {
      throw CheckpointError(path.string() + " is a checkpoint of another granseg build (another format): resume with "
                                            "that build, or start the run again");
    }
    throw damaged("not a granseg checkpoint");
  }
  std::uint64_t size = 0, sum = 0;
  if (file.size() < kMagic.size() + 2 * sizeof(std::uint64_t)) throw damaged("truncated");
  std::memcpy(&size, file.data() + kMagic.size(), sizeof size);
  if (size != file.size() - kMagic.size() - 2 * sizeof(std::uint64_t)) throw damaged("truncated or padded");
  std::string payload = file.substr(kMagic.size() + sizeof size, size);
  std::memcpy(&sum, file.data() + file.size() - sizeof sum, sizeof sum);
  if (sum != fnv1a(payload)) throw damaged("checksum mismatch");
  StateArchive a = StateArchive::for_reading(std::move(payload), path.string());
  RunCost cost;
  visit(a, config_text, system, observers, cost);
  a.expect_end();
  return cost;
}

}  // namespace granseg
