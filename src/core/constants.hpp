#pragma once
#include <numbers>

namespace granseg {

// Standard gravity, used in the definition Gamma = A (2 pi f)^2 / g (paper section 4.3).
inline constexpr double kStandardGravity = 9.81;
inline constexpr double kPi = std::numbers::pi;

}  // namespace granseg
