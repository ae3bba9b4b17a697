// Conservation laws of the whole engine: energy in a closed elastic box, and the energy
// ledger (KE + elastic - (work by walls - dissipated)) with dissipation, friction and a piston.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "measure/energy_budget.hpp"
#include "scenario/initial_state.hpp"
#include "test_helpers.hpp"

using namespace granseg;
using namespace granseg::testing;

namespace {

// N particles in a closed box [0, a]^3 with static walls.
System closed_box(std::size_t n, double a, const ContactMaterial& mat, double dt, double speed,
                  std::vector<PlaneWall> extra_walls = {}, SinusoidalMotion piston = {}) {
  Rng rng(42);
  const Box centres{{kR, kR, kR}, {a - kR - std::abs(piston.amplitude), a - kR, a - kR}};
  std::vector<Body> bodies;
  for (const auto& st : random_gas(n, kR, centres, speed, rng)) bodies.push_back({st.position, st.velocity, {}});
  std::vector<PlaneWall> walls = {plane(1, +1, 0.0), plane(1, -1, a), plane(2, +1, 0.0), plane(2, -1, a),
                                  plane(0, +1, 0.0)};
  if (piston.amplitude != 0.0) walls.push_back(plane(0, -1, a, piston));
  else walls.push_back(plane(0, -1, a));
  for (auto& w : extra_walls) walls.push_back(w);
  return make_system(bodies, walls, mat, mat, dt, {{0, 0, 0}, {a + std::abs(piston.amplitude), a, a}});
}

struct EnergyError {
  double drift;          // |E(end) - E(0)| / E(0)
  double max_deviation;  // max |E(t) - E(0)| / E(0), in-contact excursions included
};

EnergyError elastic_box_energy_error(double dt_fraction, std::uint64_t steps) {
  const auto mat = material(1.0, 0.0);
  System s = closed_box(200, 0.008, mat, dt_fraction * pair_tc(mat), 0.5);
  const double e0 = s.kinetic_translational() + s.kinetic_rotational() + s.ledger().elastic;
  double worst = 0.0;
  std::uint64_t contacts = 0;
  for (std::uint64_t k = 0; k < steps; ++k) {
    s.step();
    contacts += s.ledger().contacts;
    const double e = s.kinetic_translational() + s.kinetic_rotational() + s.ledger().elastic;
    worst = std::max(worst, std::abs(e - e0) / e0);
  }
  EXPECT_GT(contacts, 10000u) << "the box must see many collisions for this test to mean anything";
  EXPECT_EQ(s.ledger().dissipated, 0.0);
  const double e1 = s.kinetic_translational() + s.kinetic_rotational() + s.ledger().elastic;
  return {std::abs(e1 - e0) / e0, worst};
}

}  // namespace

// e = 1, mu = 0: total energy (kinetic + elastic) is conserved by the dynamics; velocity
// Verlet keeps it to O(dt^2), with excursions during contacts and no secular drift.
TEST(EnergyConservation, ElasticFrictionlessBoxDriftShrinksWithStep) {
  const EnergyError e50 = elastic_box_energy_error(1.0 / 50.0, 100000);
  EXPECT_LT(e50.drift, 1e-4);
  EXPECT_LT(e50.max_deviation, 1e-3);
  const EnergyError e100 = elastic_box_energy_error(1.0 / 100.0, 200000);  // same simulated time
  EXPECT_LT(e100.drift, e50.drift);
  EXPECT_LT(e100.max_deviation, 0.5 * e50.max_deviation);  // second order: about a quarter
}

// Dissipative contacts, friction and a driven piston at dt = t_c/50: the ledger must close to
// 1e-3 of the work done by the walls over the whole run.
TEST(EnergyConservation, LedgerClosesWithDissipationFrictionAndPiston) {
  const auto mat = material(0.8, 0.3);
  const double a = 0.012;
  const SinusoidalMotion piston{a, 1.0e-3, 40.0, 0.0};
  System s = closed_box(300, a, mat, pair_tc(mat) / 50.0, 0.02, {}, piston);
  EnergyBudget budget;
  budget.start(s);
  const double b0 = EnergyBudget::balance(s);
  double worst = 0.0;
  for (int k = 0; k < 100000; ++k) {
    s.step();
    worst = std::max(worst, std::abs(EnergyBudget::balance(s) - b0));
  }
  const double work = s.ledger().work_by_walls;
  EXPECT_GT(work, 0.0);
  EXPECT_GT(s.ledger().dissipated, 0.1 * work) << "dissipation must matter for the test to mean anything";
  EXPECT_GT(s.kinetic_rotational(), 0.0) << "friction must have spun particles up";
  EXPECT_LT(worst, 1e-3 * work);
}
