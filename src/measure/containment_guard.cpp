#include "measure/containment_guard.hpp"

#include <cmath>

#include <fmt/format.h>

#include "core/kernel_clones.hpp"
#include "engine/system.hpp"
#include "io/state_archive.hpp"

namespace granseg {

void ContainmentGuard::start(const System& s) {
  radius_ = s.radius();
  check_now(s);
  ++checks_;
}

void ContainmentGuard::after_step(const System& s) {
  check_overlap(s);
  check_plate_crossings(s);
  if (s.step_count() % every_ != 0) return;
  check_now(s);
  ++checks_;
}

void ContainmentGuard::finish(const System& s) {
  check_now(s);
  ++checks_;
}

void ContainmentGuard::check_overlap(const System& s) const {
  const double overlap = s.ledger().max_overlap / radius_;
  if (overlap > max_overlap_fraction_) {
    throw ContainmentError(fmt::format(
        "a contact overlap reached {:.3g} R at t = {:.6g} s (step {}), beyond run.max_overlap_fraction = {:g}: "
        "the contacts are too soft for these impact speeds (raise contact.*.stiffness) or dt is too large",
        overlap, s.time(), s.step_count(), max_overlap_fraction_));
  }
}

// A centre that passed a divider's plane outside its opening went through the solid plate.
// The engine lists every crossing of the step (few), so this costs nothing per particle.
void ContainmentGuard::check_plate_crossings(const System& s) const {
  for (const PlateCrossing& c : s.plate_crossings()) {
    const DividerPlate& d = s.plates()[c.plate];
    if (d.passes_opening(c.x, c.z, kCrossingTolerance * radius_)) continue;
    throw ContainmentError(fmt::format(
        "particle {} passed through the solid part of plate '{}' at t = {:.6g} s (step {}): centre ({:.6g}, {:.6g}, "
        "{:.6g}) m, opening x in [{:g}, {:g}], z in [{:g}, {:g}] m; the plate contact was too soft for the impact "
        "(raise contact.wall.stiffness) or dt is too large",
        c.id, d.name, s.time(), s.step_count(), c.x, c.y, c.z, d.opening.x_lo, d.opening.x_hi, d.opening.z_lo,
        d.opening.z_hi));
  }
}

namespace {

// Nonzero unless every value is finite: v - v is 0 for a finite v, NaN otherwise, and NaN
// survives the sum in any order.
GRANSEG_KERNEL double nonfinite_sum(const double* __restrict v, std::size_t n) {
  double sum = 0.0;
#pragma omp simd reduction(+ : sum)
  for (std::size_t i = 0; i < n; ++i) sum += v[i] - v[i];
  return sum;
}

// How many centres the wall covers on its far side (or on its plane), as a double: GCC
// vectorizes that reduction, not a bool one.
GRANSEG_KERNEL double outside_count(const PlaneWallAt& wall, const double* __restrict a, const double* __restrict u,
                                    const double* __restrict v, std::size_t n) {
  const PlaneWallAt w = wall;
  double outside = 0.0;
#pragma omp simd reduction(+ : outside)
  for (std::size_t i = 0; i < n; ++i) outside += w.covers(u[i], v[i]) & !(w.distance(a[i]) > 0.0) ? 1.0 : 0.0;
  return outside;
}

}  // namespace

// Whether every value is finite and every particle is on the inner side of each wall that
// covers it: one branch-free pass per condition, in the kernels' vector clones (the guard
// runs every measure.containment_check_steps; in baseline SSE2 it was 3 % of a gas's step);
// check_now's loops, run only when it fails, name the culprit.
bool ContainmentGuard::all_contained(const System& s) {
  const System::RawState p = s.raw_state();  // a velocity is finite whether or not its last half kick is in
  const std::size_t n = p.x.size();
  double nonfinite = 0.0;
  for (const std::span<const double> a : {p.x, p.y, p.z, p.vx, p.vy, p.vz, p.wx, p.wy, p.wz})
    nonfinite += nonfinite_sum(a.data(), n);
  if (nonfinite != 0.0) return false;
  const double* pos[3] = {p.x.data(), p.y.data(), p.z.data()};
  const double t = s.time();
  for (const PlaneWall& wall : s.walls()) {
    if (outside_count(wall.at(t), pos[wall.axis], pos[wall.tangent_axis(0)], pos[wall.tangent_axis(1)], n) != 0.0)
      return false;
  }
  for (const DividerPlate& d : s.plates()) {
    if (d.half_thickness == 0.0) continue;
    for (std::size_t i = 0; i < n; ++i)
      if (d.inside_solid(p.x[i], p.y[i], p.z[i])) return false;
  }
  return true;
}

void ContainmentGuard::check_now(const System& s) {
  if (all_contained(s)) return;
  const ParticleStore p = s.snapshot();
  const double* pos[3] = {p.x.data(), p.y.data(), p.z.data()};
  const double t = s.time();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double values[9] = {p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i]};
    for (double v : values) {
      if (std::isfinite(v)) continue;
      throw ContainmentError(fmt::format(
          "particle {} has a non-finite state at t = {:.6g} s (step {}): position ({}, {}, {}) m, velocity "
          "({}, {}, {}) m/s; the integration blew up (reduce run.dt_fraction)",
          p.id[i], t, s.step_count(), p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i]));
    }
  }
  for (const PlaneWall& wall : s.walls()) {
    const PlaneWallAt w = wall.at(t);
    const int t0 = wall.tangent_axis(0), t1 = wall.tangent_axis(1);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!w.covers(pos[t0][i], pos[t1][i])) continue;
      const double d = w.distance(pos[wall.axis][i]);
      if (!(d > 0.0))
        throw ContainmentError(fmt::format(
            "particle {} left the cell through wall '{}' at t = {:.6g} s (step {}): centre ({:.6g}, {:.6g}, "
            "{:.6g}) m is {:.3g} m beyond the wall; reduce run.dt_fraction or check the initial state",
            p.id[i], wall.name, t, s.step_count(), p.x[i], p.y[i], p.z[i], -d));
    }
  }
  for (const DividerPlate& d : s.plates())
    for (std::size_t i = 0; i < p.size(); ++i)
      if (d.inside_solid(p.x[i], p.y[i], p.z[i]))
        throw ContainmentError(fmt::format(
            "particle {} is inside the solid of plate '{}' at t = {:.6g} s (step {}): centre ({:.6g}, {:.6g}, "
            "{:.6g}) m, the plate filling y in [{:g}, {:g}] m off its opening; the plate contact was too soft for "
            "the impact (raise contact.wall.stiffness) or dt is too large",
            p.id[i], d.name, t, s.step_count(), p.x[i], p.y[i], p.z[i], d.y0 - d.half_thickness,
            d.y0 + d.half_thickness));
}

void ContainmentGuard::checkpoint(StateArchive& a) {
  a.field("containment.checks", checks_);
}

void ContainmentGuard::resume(const System& s) { radius_ = s.radius(); }

}  // namespace granseg
