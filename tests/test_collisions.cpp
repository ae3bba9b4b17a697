// Isolated collisions against the analytic solution of the linear spring-dashpot law:
// restitution e (Eq. 8), contact duration t_c (Eq. 7), momentum and angular momentum.
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.hpp"

using namespace granseg;
using namespace granseg::testing;

namespace {

struct CollisionResult {
  double restitution;
  double contact_time;
  double momentum_error;  // |p_after - p_before| / (m v0)
};

// Two particles approach head-on along x at +-v0/2; `phase` in [0, 1) places the contact
// onset at that fraction of a step.
CollisionResult pair_collision(double e, double dt_fraction, double phase) {
  const auto mat = material(e);
  const double dt = dt_fraction * pair_tc(mat);
  const double v0 = 0.2;  // relative speed [m/s]
  const double gap = (5.0 + phase) * v0 * dt;  // contact after 5 + phase steps
  System s = make_system({{{-kR - 0.5 * gap, 0, 0}, {0.5 * v0, 0, 0}, {}}, {{kR + 0.5 * gap, 0, 0}, {-0.5 * v0, 0, 0}, {}}},
                         {}, mat, mat, dt);
  const double m = particle_mass();
  const ParticleStore before = s.snapshot();
  const double p0 = m * (before.vx[0] + before.vx[1]);
  const std::uint64_t contact_steps = run_through_one_contact(s);
  EXPECT_GT(contact_steps, 0u);
  const ParticleStore p = s.snapshot();
  const double p1 = m * (p.vx[0] + p.vx[1]);
  return {-(p.vx[0] - p.vx[1]) / v0, static_cast<double>(contact_steps) * dt, std::abs(p1 - p0) / (m * v0)};
}

CollisionResult wall_collision(double e, double dt_fraction, double phase) {
  const auto mat = material(e);
  const double dt = dt_fraction * pair_tc(mat);  // the step is set by the pair contact, as in a run
  const double v0 = 0.2;
  const double gap = (5.0 + phase) * v0 * dt;
  System s = make_system({{{kR + gap, 0, 0}, {-v0, 0, 0}, {}}}, {plane(0, +1, 0.0)}, mat, mat, dt);
  const std::uint64_t contact_steps = run_through_one_contact(s);
  EXPECT_GT(contact_steps, 0u);
  return {s.snapshot().vx[0] / v0, static_cast<double>(contact_steps) * dt, 0.0};
}

}  // namespace

class HeadOn : public ::testing::TestWithParam<double> {};

TEST_P(HeadOn, PairRestitutionDurationMomentumAtSmallStep) {
  const double e = GetParam();
  const auto r = pair_collision(e, 1e-3, 0.37);
  EXPECT_NEAR(r.restitution, e, 1e-3);
  const double tc = pair_tc(material(e)), dt = 1e-3 * tc;
  EXPECT_NEAR(r.contact_time, tc, 2.0 * dt);
  EXPECT_LT(r.momentum_error, 1e-12);
}

TEST_P(HeadOn, PairRestitutionAveragedOverOnsetPhasesAtTenthOfTc) {
  const double e = GetParam();
  double sum = 0.0;
  for (int k = 0; k < 50; ++k) {
    const auto r = pair_collision(e, 0.1, (k + 0.5) / 50.0);
    sum += r.restitution;
    EXPECT_LT(r.momentum_error, 1e-12);
    const double tc = pair_tc(material(e));
    EXPECT_NEAR(r.contact_time, tc, 2.0 * 0.1 * tc);
  }
  EXPECT_NEAR(sum / 50.0, e, 0.02 * e);
}

TEST_P(HeadOn, WallRestitutionAndDurationAtSmallStep) {
  const double e = GetParam();
  const auto r = wall_collision(e, 1e-3, 0.61);
  EXPECT_NEAR(r.restitution, e, 1e-3);
  const double dt = 1e-3 * pair_tc(material(e));
  EXPECT_NEAR(r.contact_time, wall_tc(material(e)), 2.0 * dt);  // reduced mass m: longer than a pair contact
}

TEST_P(HeadOn, WallRestitutionAveragedOverOnsetPhasesAtTenthOfTc) {
  const double e = GetParam();
  double sum = 0.0;
  for (int k = 0; k < 50; ++k) sum += wall_collision(e, 0.1, (k + 0.5) / 50.0).restitution;
  EXPECT_NEAR(sum / 50.0, e, 0.02 * e);
}

INSTANTIATE_TEST_SUITE_P(Restitutions, HeadOn, ::testing::Values(0.5, 0.8, 0.95));

namespace {
Vec3 angular_momentum(const System& s) {
  const ParticleStore p = s.snapshot();
  Vec3 L;
  for (std::size_t i = 0; i < p.size(); ++i) {
    L += p.mass * cross(p.position(i), p.velocity(i));
    L += p.inertia * p.angular_velocity(i);
  }
  return L;
}

// Oblique pair impact with spin, offset by b in y: friction acts. Check the Coulomb bound at
// every step, that it is reached when sliding (so the test would see a missing cap), and the
// total angular momentum (orbital + spin): with the contact-point arm (r/2) the spin torques
// balance the orbital torque of the contact force, so it is conserved to round-off; with the
// paper's arm R they miss it by delta n x F_t, so |dL/dt| <= delta |F_t| at every step, and
// over the collision |L - L0| <= max(delta) J_t, yet not zero.
void oblique_pair_impact(LeverArm arm) {
  for (double spin : {0.0, 300.0, -2000.0}) {
    const auto mat = material(0.8, 0.3);
    const double dt = 0.01 * pair_tc(mat);
    const double b = 0.8 * kR;
    System s = make_system({{{-1.05 * kR, -0.5 * b, 0}, {0.25, 0.0, 0.05}, {0, 0, spin}},
                            {{1.05 * kR, 0.5 * b, 0}, {-0.25, 0.0, 0}, {spin, 0, 0}}},
                           {}, mat, mat, dt, {{-0.02, -0.02, -0.02}, {0.02, 0.02, 0.02}}, {}, arm);
    const Vec3 L0 = angular_momentum(s);
    const double Lscale = particle_mass() * 0.25 * kR;
    double jn = 0.0, jt = 0.0, max_ratio = 0.0, max_delta = 0.0;
    bool touched = false;
    for (int k = 0; k < 200000; ++k) {
      s.step();
      if (s.ledger().contacts == 0) {
        if (touched) break;
        continue;
      }
      touched = true;
      const ParticleStore p = s.snapshot();
      const Vec3 d = p.position(0) - p.position(1);
      const Vec3 n = d / norm(d);
      const Vec3 f{p.fx[0], p.fy[0], p.fz[0]};  // contact force on particle 0 (no other force)
      const double fn = dot(f, n);
      const double ft = norm(f - fn * n);
      EXPECT_LE(ft, 0.3 * std::abs(fn) * (1 + 1e-12) + 1e-18);
      max_ratio = std::max(max_ratio, ft / std::abs(fn));
      max_delta = std::max(max_delta, 2.0 * kR - norm(d));
      jn += fn * dt;
      jt += ft * dt;
      if (arm == LeverArm::kContactPoint) {
        EXPECT_LT(norm(angular_momentum(s) - L0), 1e-12 * Lscale) << "spin " << spin << " step " << k;
      }
    }
    ASSERT_TRUE(touched);
    EXPECT_GT(jn, 0.0);
    EXPECT_LE(jt, 0.3 * jn * (1 + 1e-12));
    const double dL = norm(angular_momentum(s) - L0);
    if (arm == LeverArm::kRadius) {
      EXPECT_LE(dL, max_delta * jt * 1.05 + 1e-12 * Lscale) << "spin " << spin;
      if (jt > 0.0) {
        EXPECT_GT(dL, 0.1 * max_delta * jt) << "spin " << spin << ": arm R must not conserve L exactly";
      }
    }
    if (spin != 0.0) {
      EXPECT_NEAR(max_ratio, 0.3, 1e-9) << "sliding contact should reach the Coulomb cap";
    }
    // Spin changed: the tangential force did act.
    const ParticleStore p = s.snapshot();
    EXPECT_GT(std::abs(p.wz[0] - spin) + std::abs(p.wx[0]), 1.0);
  }
}

}  // namespace

TEST(ObliqueCollision, ContactPointArmConservesAngularMomentumExactly) { oblique_pair_impact(LeverArm::kContactPoint); }

TEST(ObliqueCollision, RadiusArmChangesAngularMomentumByAtMostDeltaTimesTheTangentialImpulse) {
  oblique_pair_impact(LeverArm::kRadius);
}

namespace {

// Integral of |F_n| over an isolated contact of the unclipped law (Eq. 5) at impact speed v0:
// delta(t) = v0/omega e^{-beta t} sin(omega t) on [0, pi/omega], F_n = k delta + gamma_n delta',
// which changes sign once, near the end (the unclipped dashpot pulls); split there.
double normal_force_magnitude_integral(const SpringDashpot& law, double v0) {
  const double m = law.reduced_mass, beta = law.gamma_n / (2.0 * m);
  const double omega = std::sqrt(law.k / m - beta * beta);
  const auto fn = [&](double t) {
    const double e = std::exp(-beta * t) * v0 / omega;
    const double delta = e * std::sin(omega * t), ddelta = e * (omega * std::cos(omega * t) - beta * std::sin(omega * t));
    return law.k * delta + law.gamma_n * ddelta;
  };
  // F_n ~ (k - gamma beta) sin + gamma omega cos = 0
  const double t_zero = (kPi - std::atan2(law.gamma_n * omega, law.k - law.gamma_n * beta)) / omega;
  const double t_end = kPi / omega;
  // Composite Simpson on each side of the sign change: smooth there, so 2000 panels give 1e-12.
  const auto simpson = [&](double a, double b) {
    const int n = 2000;
    const double h = (b - a) / n;
    double sum = fn(a) + fn(b);
    for (int k = 1; k < n; ++k) sum += (k % 2 ? 4.0 : 2.0) * fn(a + k * h);
    return sum * h / 3.0;
  };
  return simpson(0.0, t_zero) - simpson(t_zero, t_end);
}

struct SpinImpact {
  double dvy, dwz;  // changes of the tangential velocity and the spin
};

// A sphere spinning about z at w0 hits the wall x = 0 head-on at v0: the contact point slides
// along -y at R w0, so friction pushes +y at mu |F_n| throughout (R w0 is chosen well above
// the 3.5 mu J/m the impulse can take off, and gamma_t R w0 above mu max|F_n|).
SpinImpact spinning_wall_impact(LeverArm arm, double v0, double w0) {
  const auto mat = material(0.8, 0.3);
  const double dt = 1e-3 * pair_tc(mat);
  System s = make_system({{{kR + 3.0 * v0 * dt, 0, 0}, {-v0, 0, 0}, {0, 0, w0}}}, {plane(0, +1, 0.0)}, mat, mat, dt,
                         {{-0.02, -0.02, -0.02}, {0.02, 0.02, 0.02}}, {}, arm);
  EXPECT_GT(run_through_one_contact(s), 0u);
  const ParticleStore p = s.snapshot();
  return {p.vy[0], p.wz[0] - w0};
}

}  // namespace

// The paper's arm R on a wall impact with spin, against the analytic solution: the sliding
// friction impulse is mu times the integral of |F_n| over the contact, and with arm R the
// spin changes by exactly -R m dv_y / I (the torque is -R n x F_t at every step).
TEST(ObliqueCollision, SpinningWallImpactWithRadiusArmMatchesTheAnalyticImpulses) {
  const double v0 = 1.0, w0 = 10.0 * v0 / kR;  // overlap ~3 % of R: the arms differ measurably
  const SpinImpact r = spinning_wall_impact(LeverArm::kRadius, v0, w0);
  const double m = particle_mass(), inertia = 0.4 * m * kR * kR;
  const SpringDashpot law = SpringDashpot::from(material(0.8, 0.3), m);
  const double jt = 0.3 * normal_force_magnitude_integral(law, v0);
  EXPECT_NEAR(m * r.dvy, jt, 2e-4 * jt) << "tangential impulse against mu * integral |F_n| dt";
  EXPECT_NEAR(inertia * r.dwz, -kR * m * r.dvy, 1e-12 * kR * m * r.dvy) << "lever arm R, exactly";
  // The contact-point arm R - delta gives a spin change smaller by the mean overlap, ~2 % here.
  const SpinImpact c = spinning_wall_impact(LeverArm::kContactPoint, v0, w0);
  EXPECT_LT(-inertia * c.dwz / (m * c.dvy), kR * (1.0 - 5e-3));
  EXPECT_GT(-inertia * c.dwz / (m * c.dvy), kR * (1.0 - 0.05));
}

// A piston moving at velocity -V toward a resting particle, e = 1: in the piston frame the
// particle arrives at V and leaves at V, so it leaves at 2V. The piston's velocity is at its
// maximum (zero acceleration) mid-contact, so its change over the contact is second order.
TEST(Piston, ElasticHitGivesTwiceThePistonSpeed) {
  const auto mat = material(1.0, 0.0);
  const double dt = 0.005 * pair_tc(mat);
  const double L = 0.01, A = 0.03, f = 1.0;
  const double V = A * 2.0 * kPi * f;
  const double tc = wall_tc(mat);
  // x_p = L + A sin(w t + pi): velocity -V cos(w t) - maximal speed toward the particle at t = 0.
  // Start the contact a half contact time before t = 0 by shifting the phase.
  const double w = 2.0 * kPi * f;
  const double t_mid = 40.0 * dt + 0.5 * tc;  // contact midpoint after some approach steps
  SinusoidalMotion motion{L, A, f, kPi - w * t_mid};
  const double x_contact_start = motion.position(t_mid - 0.5 * tc) - kR;
  System s = make_system({{{x_contact_start, 0, 0}, {0, 0, 0}, {}}}, {plane(0, -1, L, motion)}, mat, mat, dt,
                         {{-0.05, -0.01, -0.01}, {0.05, 0.01, 0.01}});
  ASSERT_GT(run_through_one_contact(s), 0u);
  EXPECT_NEAR(s.snapshot().vx[0], -2.0 * V, 1e-3 * 2.0 * V);
}
