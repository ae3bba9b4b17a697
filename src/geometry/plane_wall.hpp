#pragma once
// Axis-aligned plane walls, static or driven sinusoidally along their normal (pistons).
// Pure geometry and kinematics: no config, no contact law.
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "core/constants.hpp"

namespace granseg {

// x(t) = mean + amplitude sin(2 pi f t + phase); amplitude 0 is a static wall.
struct SinusoidalMotion {
  double mean = 0.0;
  double amplitude = 0.0;
  double frequency = 0.0;
  double phase = 0.0;

  double position(double t) const {
    return mean + amplitude * std::sin(2.0 * kPi * frequency * t + phase);
  }
  double velocity(double t) const {
    const double w = 2.0 * kPi * frequency;
    return amplitude * w * std::cos(w * t + phase);
  }
  double lowest() const { return mean - std::abs(amplitude); }
  double highest() const { return mean + std::abs(amplitude); }
};

// A plane normal to `axis`; particles live on the side the normal points to: coordinate
// above the plane for side = +1, below for side = -1. Optionally the wall acts only on
// particles whose centre projects into a rectangle of the other two axes (a piston that
// closes one compartment only); by default it is unbounded.
struct PlaneWall {
  std::string name;
  int axis = 0;
  int side = +1;
  SinusoidalMotion motion;
  double extent_lo[2] = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  double extent_hi[2] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};

  static PlaneWall make(std::string name, int axis, int side, SinusoidalMotion motion) {
    PlaneWall w;
    w.name = std::move(name);
    w.axis = axis;
    w.side = side;
    w.motion = motion;
    return w;
  }

  // The two axes spanning the plane, in increasing order.
  int tangent_axis(int k) const {
    constexpr int kTangents[3][2] = {{1, 2}, {0, 2}, {0, 1}};
    return kTangents[axis][k];
  }

  // Whether the wall acts on a centre whose in-plane coordinates (along tangent_axis(0) and
  // tangent_axis(1)) are u, v: inside the extent, widened by margin on every side.
  bool covers(double u, double v, double margin = 0.0) const {
    return u >= extent_lo[0] - margin && u <= extent_hi[0] + margin && v >= extent_lo[1] - margin &&
           v <= extent_hi[1] + margin;
  }

  // Signed distance of a point from the plane at time t, positive on the particle side.
  double signed_distance(double coord, double t) const { return side * (coord - motion.position(t)); }

  // The plane position over the whole motion that is closest to the particle side.
  double reach() const { return side > 0 ? motion.highest() : motion.lowest(); }
};

}  // namespace granseg
