#pragma once
// Wall-clock durations as people read them: m:ss, or h:mm:ss from an hour on.
#include <string>

#include <fmt/format.h>

namespace granseg {

inline std::string clock_text(double seconds) {
  const auto s = static_cast<long long>(seconds + 0.5);
  if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60);
  return fmt::format("{}:{:02}", s / 60, s % 60);
}

}  // namespace granseg
