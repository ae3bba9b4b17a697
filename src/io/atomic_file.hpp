#pragma once
// Files that are either absent, the old version or the complete new one, never half-written:
// a kill at any moment (even SIGKILL) leaves a directory that can be read and resumed.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace granseg {

// Writes `text` to path.tmp.<pid>.<thread> (one writer's own), flushes it to disk (fsync),
// then renames it over `path`.
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

// The whole file (bytes as they are), or nothing when it cannot be opened: callers raise the
// error that fits them.
std::optional<std::string> read_whole_file(const std::filesystem::path& path);

}  // namespace granseg
