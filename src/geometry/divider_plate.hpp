#pragma once
// A zero-thickness plate in the plane y = y0 with a rectangular opening: the divider of the
// two-compartment cell and its window. Particles touch the plate's faces and the rim of the
// opening (edges and corners) through one routine: the closest point of the solid plate to
// the sphere centre. Pure geometry, static, no config.
#include <algorithm>
#include <cmath>
#include <string>

#include "core/vec3.hpp"

namespace granseg {

struct Rect2 {  // in the plate's (x, z) coordinates
  double x_lo, x_hi, z_lo, z_hi;
  bool contains(double x, double z) const { return x >= x_lo && x <= x_hi && z >= z_lo && z <= z_hi; }
  bool contains_strictly(double x, double z) const { return x > x_lo && x < x_hi && z > z_lo && z < z_hi; }
};

struct DividerPlate {
  std::string name = "divider";
  double y0 = 0.0;   // plane of the plate
  Rect2 plate{};     // extent of the plate in (x, z)
  Rect2 opening{};   // the window, cut out of the plate

  // Closest point of the solid plate (plate minus the open interior of the opening) to p,
  // in the plate's (x, z) coordinates; the point itself is (cx, y0, cz). False when the
  // opening leaves no solid plate at all.
  bool closest_point(double px, double pz, double& cx, double& cz) const {
    cx = std::clamp(px, plate.x_lo, plate.x_hi);
    cz = std::clamp(pz, plate.z_lo, plate.z_hi);
    if (!opening.contains_strictly(cx, cz)) return true;
    // Inside the opening: the nearest solid point is on the opening's rim, on one of the
    // edges that border solid plate (an opening reaching the plate's edge has no rim there).
    double best = INFINITY, bx = cx, bz = cz;
    auto consider = [&](double x, double z) {
      const double d2 = (x - px) * (x - px) + (z - pz) * (z - pz);
      if (d2 < best) {
        best = d2;
        bx = x;
        bz = z;
      }
    };
    const double zl = std::max(opening.z_lo, plate.z_lo), zh = std::min(opening.z_hi, plate.z_hi);
    const double xl = std::max(opening.x_lo, plate.x_lo), xh = std::min(opening.x_hi, plate.x_hi);
    if (opening.x_lo > plate.x_lo) consider(opening.x_lo, std::clamp(pz, zl, zh));
    if (opening.x_hi < plate.x_hi) consider(opening.x_hi, std::clamp(pz, zl, zh));
    if (opening.z_lo > plate.z_lo) consider(std::clamp(px, xl, xh), opening.z_lo);
    if (opening.z_hi < plate.z_hi) consider(std::clamp(px, xl, xh), opening.z_hi);
    cx = bx;
    cz = bz;
    return best < INFINITY;
  }

};

}  // namespace granseg
