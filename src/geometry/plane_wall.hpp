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

// A plane wall frozen at one instant (or swept over its whole stroke): where the plane is,
// how fast it moves along its normal, and the rectangle of the other two axes it acts on.
// The one evaluator of a plane wall's geometry: the engine's contact kernels, the list
// upkeep, the containment guard and the tests all ask it. Arithmetic only (no branch), so
// the vector kernels can call it.
struct PlaneWallAt {
  int axis = 0;
  double side = 1.0;
  double plane = 0.0;     // position of the plane along axis [m]
  double velocity = 0.0;  // of the plane along axis [m/s]; the same at every point of it
  double u_lo = 0.0, u_hi = 0.0, v_lo = 0.0, v_hi = 0.0;  // extent along the two tangent axes

  // Signed distance of a centre from the plane, positive on the particle side, from the
  // centre's coordinate along the axis.
  double distance(double a) const { return side * (a - plane); }
  // Whether the wall acts on a centre whose tangent coordinates are u, v.
  bool covers(double u, double v) const { return (u >= u_lo) & (u <= u_hi) & (v >= v_lo) & (v <= v_hi); }
  // Whether a sphere of radius R centred at (a, u, v) touches it.
  bool touches(double a, double u, double v, double R) const { return (distance(a) < R) & covers(u, v); }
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

  // The wall at time t.
  PlaneWallAt at(double t) const {
    return {axis, static_cast<double>(side), motion.position(t), motion.velocity(t),
            extent_lo[0], extent_hi[0], extent_lo[1], extent_hi[1]};
  }
  // The wall at the deepest point of its stroke into the cell, its extent widened by margin:
  // a centre at least `margin` from this plane on the particle side, or outside the widened
  // extent, is more than `margin` from the wall over the whole stroke (how the list upkeep
  // picks a wall's candidates).
  PlaneWallAt swept(double margin) const {
    return {axis, static_cast<double>(side), side > 0 ? motion.highest() : motion.lowest(), 0.0,
            extent_lo[0] - margin, extent_hi[0] + margin, extent_lo[1] - margin, extent_hi[1] + margin};
  }
};

}  // namespace granseg
