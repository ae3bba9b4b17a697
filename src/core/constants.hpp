#pragma once
#include <numbers>

namespace granseg {

// Standard gravity, used in the definition Gamma = A (2 pi f)^2 / g (paper section 4.3).
inline constexpr double kStandardGravity = 9.81;
inline constexpr double kPi = std::numbers::pi;

// The dimensionless drive, peak acceleration over g: Gamma = A (2 pi f)^2 / g.
inline constexpr double vibration_gamma(double amplitude, double frequency) {
  return amplitude * (2.0 * kPi * frequency) * (2.0 * kPi * frequency) / kStandardGravity;
}

}  // namespace granseg
