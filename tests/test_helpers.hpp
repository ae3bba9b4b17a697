#pragma once
// Small systems for physics tests: a few particles, chosen walls, no scenario machinery.
#include <cmath>
#include <vector>

#include "contact/spring_dashpot.hpp"
#include "engine/system.hpp"
#include "scenario/scenario.hpp"

namespace granseg::testing {

inline constexpr double kR = 0.5e-3;
inline constexpr double kRho = 4500.0;

inline double particle_mass() { return ParticleStore::spheres(kR, kRho).mass; }

inline ContactMaterial material(double e, double mu = 0.0, double k = 1.0e4) {
  ContactMaterial m;
  m.stiffness = k;
  m.restitution = e;
  m.friction = mu;
  return m;
}

// Pair contact duration for the default particles (Eq. 7 with m_ij = m/2).
inline double pair_tc(const ContactMaterial& m) {
  return SpringDashpot::from(m, 0.5 * particle_mass()).duration();
}
inline double wall_tc(const ContactMaterial& m) { return SpringDashpot::from(m, particle_mass()).duration(); }

struct Body {
  Vec3 r, v, w;
};

inline PlaneWall plane(int axis, int side, double at, SinusoidalMotion motion = {}) {
  if (motion.amplitude == 0.0) motion.mean = at;
  return PlaneWall::make("wall", axis, side, motion);
}

// Step until a contact has begun and ended; returns the number of steps in contact (0 if
// none began within max_steps).
inline std::uint64_t run_through_one_contact(System& s, std::uint64_t max_steps = 1000000) {
  std::uint64_t contact_steps = 0;
  for (std::uint64_t k = 0; k < max_steps; ++k) {
    s.step();
    if (s.ledger().contacts > 0) {
      ++contact_steps;
    } else if (contact_steps > 0) {
      break;
    }
  }
  return contact_steps;
}

// A scenario run to its end with all its observers, as run_to_directory does.
inline void run_scenario(Scenario& sc) {
  auto obs = sc.observer_list();
  for (auto* o : obs) o->start(*sc.system);
  sc.system->advance(sc.total_steps, obs);
  for (auto* o : obs) o->finish(*sc.system);
}

template <class T>
T* find_observer(Scenario& sc) {
  for (auto& o : sc.observers)
    if (auto* t = dynamic_cast<T*>(o.get())) return t;
  return nullptr;
}

inline System make_system(const std::vector<Body>& bodies, std::vector<PlaneWall> walls, const ContactMaterial& pair,
                          const ContactMaterial& wall, double dt, Box domain = {{-0.02, -0.02, -0.02}, {0.02, 0.02, 0.02}},
                          Vec3 gravity = {}, LeverArm lever_arm = LeverArm::kRadius) {
  SystemSetup s;
  s.particles = ParticleStore::spheres(kR, kRho);
  for (const auto& b : bodies) s.particles.add(b.r, b.v, b.w);
  s.walls = std::move(walls);
  s.pair_material = pair;
  s.wall_material = wall;
  s.gravity = gravity;
  s.lever_arm = lever_arm;
  s.dt = dt;
  s.skin = 0.2 * kR;
  s.domain = domain;
  return System(std::move(s));
}

}  // namespace granseg::testing
