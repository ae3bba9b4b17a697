#pragma once
// Random numbers with a fixed, documented algorithm, so that the same seed gives the same
// initial state with any standard library (std:: distributions are implementation-defined).
#include <cstdint>
#include <random>

#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace granseg {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) from the top 53 bits of one 64-bit draw.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Uniformly distributed direction on the unit sphere (Archimedes: z uniform in [-1, 1]).
  Vec3 unit_vector() {
    const double z = 2.0 * uniform() - 1.0;
    const double phi = 2.0 * kPi * uniform();
    const double s = std::sqrt(1.0 - z * z);
    return {s * std::cos(phi), s * std::sin(phi), z};
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace granseg
