#pragma once
// A plate about the plane y = y0 with a rectangular opening: the divider of the two-compartment
// cell and its window. Of zero thickness by default (the brief); with a half-thickness h the
// plate fills |y - y0| <= h and the window is a tunnel through it. Particles touch the plate's
// faces, the rim of the opening (edges and corners) and, in a thick plate, the tunnel's walls
// through one routine: the closest point of the solid plate to the sphere centre. The solid is
// a product, (plate minus the open opening) in (x, z) times [y0 - h, y0 + h] in y, so its
// closest point is the closest point in (x, z) with y clamped to the slab. Pure geometry,
// static, no config.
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
  double y0 = 0.0;   // mid-plane of the plate: the compartments' boundary
  double half_thickness = 0.0;
  Rect2 plate{};     // extent of the plate in (x, z)
  Rect2 opening{};   // the window, cut out of the plate

  // Closest point of the solid plate (plate minus the open interior of the opening) to p,
  // in the plate's (x, z) coordinates; the point itself is (cx, closest_y(py), cz). False
  // when the opening leaves no solid plate at all.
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

  // Whether (x, z) is on the solid part of the plate (rim included), whatever the y.
  bool solid_at(double x, double z) const { return plate.contains(x, z) && !opening.contains_strictly(x, z); }

  // The y of the plate's closest solid point to a centre at y: on a face, or the centre's own
  // y inside the slab (in the tunnel). y0 itself for a zero-thickness plate.
  double closest_y(double py) const { return std::clamp(py, y0 - half_thickness, y0 + half_thickness); }

  // Whether a centre lies inside a thick plate's solid (in the slab, off the open window),
  // where no contact force reaches it; never for a zero-thickness plate, whose solid a centre
  // can only cross (ContainmentGuard sees the crossing).
  bool inside_solid(double x, double y, double z) const {
    return half_thickness > 0.0 && std::abs(y - y0) < half_thickness && solid_at(x, z);
  }

  // Whether a centre is within `margin` of the plate's slab and of its extent (a candidate
  // for contact, by the list upkeep's reach).
  bool within(double x, double y, double z, double margin) const {
    return std::abs(y - y0) < margin + half_thickness && x >= plate.x_lo - margin && x <= plate.x_hi + margin &&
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

  // Whether the solid plate lies between two centres a and b, so that no contact between
  // them can exist. Zero thickness: they are strictly on opposite sides of the plane and the
  // segment between them crosses it on the solid part (rim included). A thick plate: the part
  // of the segment inside the slab meets the solid; the opening is convex, so that part stays
  // in the open opening exactly when both its ends do.
  bool separates(double ax, double ay, double az, double bx, double by, double bz) const {
    const double da = ay - y0, db = by - y0;
    if (half_thickness == 0.0) {
      if (!(da * db < 0.0)) return false;
      const double s = da / (da - db);  // where the segment meets the plane, from a
      return solid_at(ax + s * (bx - ax), az + s * (bz - az));
    }
    const double h = half_thickness;
    // The segment's parameter range inside the slab, [s_in, s_out] within [0, 1].
    double s_in = 0.0, s_out = 1.0;
    if (da == db) {
      if (std::abs(da) > h) return false;
    } else {
      const double s_lo = (-h - da) / (db - da), s_hi = (h - da) / (db - da);
      s_in = std::max(0.0, std::min(s_lo, s_hi));
      s_out = std::min(1.0, std::max(s_lo, s_hi));
      if (s_in > s_out) return false;
    }
    return solid_at(ax + s_in * (bx - ax), az + s_in * (bz - az)) ||
           solid_at(ax + s_out * (bx - ax), az + s_out * (bz - az));
  }

};

}  // namespace granseg
