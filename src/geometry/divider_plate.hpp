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

  // Whether a centre is within `margin` of the plate's plane and of its extent (a candidate
  // for contact, by the list upkeep's reach).
  bool within(double x, double y, double z, double margin) const {
    return std::abs(y - y0) < margin && x >= plate.x_lo - margin && x <= plate.x_hi + margin &&
           z >= plate.z_lo - margin && z <= plate.z_hi + margin;
  }

  // Which side of the plate's plane a centre is on: the upper side (y >= y0) or not. The one
  // definition of a compartment side (compartment 2 of the double cell is the upper side).
  bool upper_side(double y) const { return y >= y0; }

  // Whether a centre at (x, z) in the plane may pass through it: inside the opening, widened by
  // `tolerance` (a crossing is seen a step late, up to one step's motion away).
  bool passes_opening(double x, double z, double tolerance) const {
    return x >= opening.x_lo - tolerance && x <= opening.x_hi + tolerance && z >= opening.z_lo - tolerance &&
           z <= opening.z_hi + tolerance;
  }

  // Whether the solid plate lies between two centres a and b: they are strictly on opposite
  // sides of the plane and the segment between them crosses it on the solid part (rim
  // included), so no contact between them can exist.
  bool separates(double ax, double ay, double az, double bx, double by, double bz) const {
    const double da = ay - y0, db = by - y0;
    if (!(da * db < 0.0)) return false;
    const double s = da / (da - db);  // where the segment meets the plane, from a
    const double x = ax + s * (bx - ax), z = az + s * (bz - az);
    return plate.contains(x, z) && !opening.contains_strictly(x, z);
  }

};

}  // namespace granseg
