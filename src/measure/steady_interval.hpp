#pragma once
// The steady-state interval [start, end] of a run, cut into equal blocks for error bars.
#include <algorithm>
#include <cmath>
#include <cstddef>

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

}  // namespace granseg
