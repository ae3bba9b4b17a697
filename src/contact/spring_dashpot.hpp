#pragma once
// The linear spring-dashpot contact law of the paper (Eq. 4-9) with the history-free,
// Coulomb-capped viscous tangential force (Eq. 6). Pair and wall contacts both call
// evaluate(); they differ only in the reduced mass the law is built with and in the
// lever arm they pass in.
#include <algorithm>
#include <cmath>
#include <optional>

#include "core/constants.hpp"
#include "core/vec3.hpp"

namespace granseg {

// What a user specifies for one kind of contact (particle-particle or particle-wall).
struct ContactMaterial {
  double stiffness = 1.0e4;   // k_n [N/m]
  double restitution = 0.8;   // e, in (0, 1]
  double friction = 0.3;      // mu
  std::optional<double> tangential_damping;  // gamma_t [kg/s]; default gamma_n / 2
};

// Eq. 9: the normal damping that gives restitution e for reduced mass m_ij.
inline double normal_damping_for_restitution(double k, double e, double reduced_mass) {
  const double le = std::log(e);
  return -2.0 * std::sqrt(k * reduced_mass) * le / std::sqrt(le * le + kPi * kPi);
}

// Eq. 7: contact duration, half a period of the damped oscillator.
inline double contact_duration(double k, double gamma_n, double reduced_mass) {
  return kPi / std::sqrt(k / reduced_mass - gamma_n * gamma_n / (4.0 * reduced_mass * reduced_mass));
}

// Eq. 8: restitution of an isolated collision under the unclipped law.
inline double restitution_from_damping(double k, double gamma_n, double reduced_mass) {
  return std::exp(-gamma_n * contact_duration(k, gamma_n, reduced_mass) / (2.0 * reduced_mass));
}

// The contact law resolved for one reduced mass: what the force loops use.
struct SpringDashpot {
  double k = 0.0;        // k_n [N/m]
  double gamma_n = 0.0;  // [kg/s]
  double gamma_t = 0.0;  // [kg/s]
  double mu = 0.0;
  double reduced_mass = 0.0;

  static SpringDashpot from(const ContactMaterial& mat, double reduced_mass) {
    SpringDashpot law;
    law.k = mat.stiffness;
    law.gamma_n = normal_damping_for_restitution(mat.stiffness, mat.restitution, reduced_mass);
    law.gamma_t = mat.tangential_damping.value_or(0.5 * law.gamma_n);
    law.mu = mat.friction;
    law.reduced_mass = reduced_mass;
    return law;
  }

  double duration() const { return contact_duration(k, gamma_n, reduced_mass); }
};

// Where the contact point lies on the line of centres, which sets the lever arm of the
// friction torque and the rotational part of v_t (the same arm enters both, so the friction
// power is exactly F_t . v_t either way).
//   radius: a = R (paper Eq. 2, the brief, LAMMPS gran/hooke, LIGGGHTS); the torques of a
//     pair contact then miss the orbital torque of its forces by delta n x F_t, so angular
//     momentum changes by O(delta/R) of the tangential angular impulse per collision.
//   contact_point: the middle of the overlap, a = r/2 for equal spheres, and the wall surface,
//     a = R - delta, for a wall; conserves angular momentum to round-off.
enum class LeverArm { kRadius, kContactPoint };

// The arm as fixed + per_distance * d, d being the centre distance (pairs) or the centre-wall
// distance (walls): a branch-free form for the vector kernels, exact in both cases (R + 0 d
// and 0 + d/2 round to R and d/2).
struct LeverArmRule {
  double fixed = 0.0, per_distance = 0.0;
  static LeverArmRule pair(LeverArm a, double radius) {
    return a == LeverArm::kRadius ? LeverArmRule{radius, 0.0} : LeverArmRule{0.0, 0.5};
  }
  static LeverArmRule wall(LeverArm a, double radius) {
    return a == LeverArm::kRadius ? LeverArmRule{radius, 0.0} : LeverArmRule{0.0, 1.0};
  }
  double at(double distance) const { return fixed + per_distance * distance; }
};

// Force of one contact on particle i. n points from j (or the wall) to i.
struct ContactForce {
  double fx, fy, fz;     // total force on i
  double ftx, fty, ftz;  // its tangential part (for the torques)
  double dissipation;    // power lost in this contact, see evaluate() [W]
};

// Relative motion at one contact: (vx,vy,vz) = v_i - v_j at the centres; (sx,sy,sz) =
// a_i w_i + a_j w_j, the angular velocities weighted by the lever arms from each centre to the
// contact point, so that the contact point of i moves relative to j's at v - s x n.
struct RelativeMotion {
  double vx, vy, vz, sx, sy, sz;
};

// `now` is the motion the force is computed from (the integrator's half-step velocities).
// `power_at` is the motion at the instant the force acts (full step); the dissipated power
// -F_dissipative . v_contact is evaluated with it, which keeps the energy ledger second-order
// accurate although the force itself lags by half a step.
inline ContactForce evaluate(const SpringDashpot& law, double nx, double ny, double nz, double delta,
                             const RelativeMotion& now, const RelativeMotion& power_at) {
  const double vn = now.vx * nx + now.vy * ny + now.vz * nz;
  const double fd = -law.gamma_n * vn;        // dashpot part of Eq. 5
  const double fn = law.k * delta + fd;       // Eq. 5, deliberately not clipped at zero
  // v_t = v - vn n - s x n ; (s x n) is already tangential.
  const double vtx = now.vx - vn * nx - (now.sy * nz - now.sz * ny);
  const double vty = now.vy - vn * ny - (now.sz * nx - now.sx * nz);
  const double vtz = now.vz - vn * nz - (now.sx * ny - now.sy * nx);
  const double vt2 = vtx * vtx + vty * vty + vtz * vtz;
  // Branch-free, so that the pair kernel vectorizes: without sliding (vt = 0) the division is
  // by 1 instead, and its result is replaced by 0.
  const bool sliding = vt2 > 0.0;
  const double vt = std::sqrt(vt2);
  const double ft_mag = std::min(law.gamma_t * vt, law.mu * std::abs(fn));  // Eq. 6
  const double ratio = -ft_mag / (sliding ? vt : 1.0);
  const double s = sliding ? ratio : 0.0;
  ContactForce out{};
  out.ftx = s * vtx;
  out.fty = s * vty;
  out.ftz = s * vtz;
  out.fx = fn * nx + out.ftx;
  out.fy = fn * ny + out.fty;
  out.fz = fn * nz + out.ftz;
  // Power of the dissipative forces (dashpot along n, friction in the tangent plane) against
  // the contact-point velocity; F_t is tangential, so only v - s x n matters for it.
  const double pvn = power_at.vx * nx + power_at.vy * ny + power_at.vz * nz;
  const double pcx = power_at.vx - (power_at.sy * nz - power_at.sz * ny);
  const double pcy = power_at.vy - (power_at.sz * nx - power_at.sx * nz);
  const double pcz = power_at.vz - (power_at.sx * ny - power_at.sy * nx);
  out.dissipation = -(fd * pvn + out.ftx * pcx + out.fty * pcy + out.ftz * pcz);
  return out;
}

// Torque of a contact's tangential force on a sphere whose contact point lies `arm` from its
// centre, against n: T = -a n x F_t (Eq. 2).
inline Vec3 contact_torque(double arm, double nx, double ny, double nz, const ContactForce& c) {
  return {-arm * (ny * c.ftz - nz * c.fty), -arm * (nz * c.ftx - nx * c.ftz), -arm * (nx * c.fty - ny * c.ftx)};
}

}  // namespace granseg
