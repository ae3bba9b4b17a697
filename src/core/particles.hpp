#pragma once
// Particle data in structure-of-arrays form: the one place the hot loops read and write.
// granseg simulates monodisperse spheres (paper section 3.2), so radius, mass and moment of
// inertia are scalars of the store, not per-particle arrays.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace granseg {

struct ParticleStore {
  double radius = 0.0;
  double mass = 0.0;
  double inertia = 0.0;  // 2/5 m R^2, solid sphere

  std::vector<double> x, y, z;     // position [m]
  std::vector<double> vx, vy, vz;  // velocity [m/s]
  std::vector<double> wx, wy, wz;  // angular velocity [rad/s]
  // Sum of the contact forces and torques of the last evaluation [N, N m]; gravity (the same
  // m g for all) is not included. Zero for a particle without contacts.
  std::vector<double> fx, fy, fz;
  std::vector<double> tx, ty, tz;
  // The same for the evaluation before (the energy ledger's velocity estimate reads it).
  std::vector<double> fx_prev, fy_prev, fz_prev, tx_prev, ty_prev, tz_prev;
  std::vector<std::uint32_t> id;   // input order, kept when the store is reordered

  static ParticleStore spheres(double radius, double density) {
    ParticleStore p;
    p.radius = radius;
    p.mass = density * 4.0 / 3.0 * kPi * radius * radius * radius;
    p.inertia = 0.4 * p.mass * radius * radius;
    return p;
  }

  std::size_t size() const { return x.size(); }

  // Every per-particle double array with its name (checkpoints): the state, then the sums.
  template <class F>
  void for_each_array(F&& f) {
    for_each_state_array(f);
    f("fx", fx); f("fy", fy); f("fz", fz);
    f("tx", tx); f("ty", ty); f("tz", tz);
    f("fx_prev", fx_prev); f("fy_prev", fy_prev); f("fz_prev", fz_prev);
    f("tx_prev", tx_prev); f("ty_prev", ty_prev); f("tz_prev", tz_prev);
  }

  // The positions and velocities, translational and angular.
  template <class F>
  void for_each_state_array(F&& f) {
    f("x", x); f("y", y); f("z", z);
    f("vx", vx); f("vy", vy); f("vz", vz);
    f("wx", wx); f("wy", wy); f("wz", wz);
  }

  // The force and torque arrays, both evaluations.
  template <class F>
  void for_each_force_array(F&& f) {
    for (auto* a : {&fx, &fy, &fz, &tx, &ty, &tz, &fx_prev, &fy_prev, &fz_prev, &tx_prev, &ty_prev, &tz_prev}) f(*a);
  }

  void add(const Vec3& pos, const Vec3& vel, const Vec3& omega) {
    id.push_back(static_cast<std::uint32_t>(x.size()));
    x.push_back(pos.x); y.push_back(pos.y); z.push_back(pos.z);
    vx.push_back(vel.x); vy.push_back(vel.y); vz.push_back(vel.z);
    wx.push_back(omega.x); wy.push_back(omega.y); wz.push_back(omega.z);
    for_each_force_array([](std::vector<double>& a) { a.push_back(0.0); });
  }

  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Vec3 velocity(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
  Vec3 angular_velocity(std::size_t i) const { return {wx[i], wy[i], wz[i]}; }
};

}  // namespace granseg
