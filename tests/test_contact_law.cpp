// The closed-form relations of the linear spring-dashpot law (paper Eq. 7-9) and the values
// physics-brief section 2 quotes for the default parameters.
#include <gtest/gtest.h>

#include "contact/spring_dashpot.hpp"
#include "test_helpers.hpp"

using namespace granseg;
using namespace granseg::testing;

TEST(ContactLaw, DampingFromRestitutionInvertsEq8) {
  for (double e : {0.05, 0.3, 0.5, 0.8, 0.95, 0.999}) {
    const double m = 1.3e-6;
    const double g = normal_damping_for_restitution(1e4, e, m);
    EXPECT_NEAR(restitution_from_damping(1e4, g, m), e, 1e-12) << "e = " << e;
  }
  EXPECT_EQ(normal_damping_for_restitution(1e4, 1.0, 1e-6), 0.0);
}

TEST(ContactLaw, BriefDefaultValues) {
  // physics-brief section 2: k_n = 1e4 N/m, e = 0.8, R = 0.5 mm, rho = 4500 kg/m^3.
  const double m = particle_mass();
  EXPECT_NEAR(m, 2.35619e-6, 1e-11);
  const auto pair = SpringDashpot::from(material(0.8), 0.5 * m);
  const auto wall = SpringDashpot::from(material(0.8), m);
  EXPECT_NEAR(pair.duration(), 3.41848e-5, 1e-10);
  EXPECT_NEAR(wall.duration(), 4.83446e-5, 1e-10);
  EXPECT_NEAR(pair.gamma_n, 1.53802e-2, 1e-7);
  EXPECT_NEAR(wall.gamma_n, 2.17509e-2, 1e-7);
  EXPECT_DOUBLE_EQ(pair.gamma_t, 0.5 * pair.gamma_n);  // default gamma_t = gamma_n / 2
}

TEST(ContactLaw, TangentialForceIsCoulombCapped) {
  const auto law = SpringDashpot::from(material(0.8, 0.3), 1e-6);
  // Pure sliding at high speed: |F_t| must be mu |F_n| exactly.
  const RelativeMotion slide{0.0, 5.0, 0.0, 0.0, 0.0, 0.0};
  const ContactForce c = evaluate(law, 1, 0, 0, 1e-5, slide, slide);
  const double fn = c.fx;
  const double ft = std::hypot(c.fty, c.ftz);
  EXPECT_NEAR(ft, 0.3 * std::abs(fn), 1e-15);
  EXPECT_LT(c.fy, 0.0);  // opposes the sliding
  // Slow sliding: viscous, gamma_t |v_t| below the cap.
  const RelativeMotion creep{0.0, 1e-4, 0.0, 0.0, 0.0, 0.0};
  const ContactForce d = evaluate(law, 1, 0, 0, 1e-5, creep, creep);
  EXPECT_NEAR(std::abs(d.fty), law.gamma_t * 1e-4, 1e-18);
}
