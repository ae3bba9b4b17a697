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
  const auto& p = s.particles();
  const double p0 = m * (p.vx[0] + p.vx[1]);
  const std::uint64_t contact_steps = run_through_one_contact(s);
  EXPECT_GT(contact_steps, 0u);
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
  return {s.particles().vx[0] / v0, static_cast<double>(contact_steps) * dt, 0.0};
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
  const auto& p = s.particles();
  Vec3 L;
  for (std::size_t i = 0; i < p.size(); ++i) {
    L += p.mass * cross(p.position(i), p.velocity(i));
    L += p.inertia * p.angular_velocity(i);
  }
  return L;
}
}  // namespace

// Oblique impact with spin, offset by b in y: friction acts. Check the Coulomb bound at every
// step, that it is reached when sliding (so the test would see a missing cap), and that total
// angular momentum (orbital + spin) is conserved.
TEST(ObliqueCollision, FrictionBoundAndAngularMomentum) {
  for (double spin : {0.0, 300.0, -2000.0}) {
    const auto mat = material(0.8, 0.3);
    const double dt = 0.01 * pair_tc(mat);
    const double b = 0.8 * kR;
    System s = make_system({{{-1.05 * kR, -0.5 * b, 0}, {0.25, 0.0, 0.05}, {0, 0, spin}},
                            {{1.05 * kR, 0.5 * b, 0}, {-0.25, 0.0, 0}, {spin, 0, 0}}},
                           {}, mat, mat, dt);
    const Vec3 L0 = angular_momentum(s);
    const double Lscale = particle_mass() * 0.25 * kR;
    const auto& p = s.particles();
    double jn = 0.0, jt = 0.0, max_ratio = 0.0;
    bool touched = false;
    for (int k = 0; k < 200000; ++k) {
      s.step();
      if (s.ledger().contacts == 0) {
        if (touched) break;
        continue;
      }
      touched = true;
      const Vec3 d = p.position(0) - p.position(1);
      const Vec3 n = d / norm(d);
      const Vec3 f{p.fx[0], p.fy[0], p.fz[0]};  // contact force on particle 0 (no other force)
      const double fn = dot(f, n);
      const double ft = norm(f - fn * n);
      EXPECT_LE(ft, 0.3 * std::abs(fn) * (1 + 1e-12) + 1e-18);
      max_ratio = std::max(max_ratio, ft / std::abs(fn));
      jn += fn * dt;
      jt += ft * dt;
      const Vec3 L = angular_momentum(s);
      EXPECT_LT(norm(L - L0), 1e-12 * Lscale) << "spin " << spin << " step " << k;
    }
    ASSERT_TRUE(touched);
    EXPECT_GT(jn, 0.0);
    EXPECT_LE(jt, 0.3 * jn * (1 + 1e-12));
    if (spin != 0.0) {
      EXPECT_NEAR(max_ratio, 0.3, 1e-9) << "sliding contact should reach the Coulomb cap";
    }
    // Spin changed: the tangential force did act.
    EXPECT_GT(std::abs(p.wz[0] - spin) + std::abs(p.wx[0]), 1.0);
  }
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
  EXPECT_NEAR(s.particles().vx[0], -2.0 * V, 1e-3 * 2.0 * V);
}
