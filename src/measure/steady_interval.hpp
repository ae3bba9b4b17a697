#pragma once
// The steady-state interval [start, end] of a run, cut into equal blocks for error bars.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace granseg {

struct SteadyInterval {
  double start = 0.0;
  double end = 0.0;
  std::size_t blocks = 10;

  bool contains(double t) const { return t >= start && t <= end; }
  double length() const { return end - start; }
  double block_length() const { return length() / static_cast<double>(blocks); }
  std::size_t block_of(double t) const {
    const auto b = static_cast<std::ptrdiff_t>(std::floor((t - start) / block_length()));
    return static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(b, 0, static_cast<std::ptrdiff_t>(blocks) - 1));
  }
};

// A run whose end is decided while it runs (run.until_steady) cannot cut its steady interval
// into blocks in advance. Its measurements accumulate in chunks of chunk_steps steps instead,
// and the steady interval is the second half of the run made, its start moved up to the next
// chunk boundary: [adaptive_steady_start_step(stop, chunk), stop]. The chunk is at most
// 1/kAdaptiveChunks of the longest run, so the half is exact to that.
inline constexpr std::uint64_t kAdaptiveChunks = 4000;
inline std::uint64_t adaptive_chunk_steps(std::uint64_t max_steps) {
  return std::max<std::uint64_t>(1, (max_steps + kAdaptiveChunks - 1) / kAdaptiveChunks);
}
inline std::uint64_t adaptive_steady_start_step(std::uint64_t stop_step, std::uint64_t chunk_steps) {
  return (stop_step / 2 + chunk_steps - 1) / chunk_steps * chunk_steps;
}

}  // namespace granseg
