#include "measure/containment_guard.hpp"

#include <fmt/format.h>

#include "engine/system.hpp"

namespace granseg {

void ContainmentGuard::start(const System& s) {
  check_now(s);
  ++checks_;
}

void ContainmentGuard::after_step(const System& s) {
  if (s.step_count() % every_ != 0) return;
  check_now(s);
  ++checks_;
}

void ContainmentGuard::finish(const System& s) {
  check_now(s);
  ++checks_;
}

void ContainmentGuard::check_now(const System& s) {
  const ParticleStore& p = s.particles();
  const double* pos[3] = {p.x.data(), p.y.data(), p.z.data()};
  const double t = s.time();
  for (const PlaneWall& w : s.walls()) {
    const double plane = w.motion.position(t);
    const int t0 = w.tangent_axis(0), t1 = w.tangent_axis(1);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!w.covers(pos[t0][i], pos[t1][i])) continue;
      const double d = w.side * (pos[w.axis][i] - plane);
      if (!(d > 0.0))
        throw ContainmentError(fmt::format(
            "particle {} left the cell through wall '{}' at t = {:.6g} s (step {}): centre ({:.6g}, {:.6g}, "
            "{:.6g}) m is {:.3g} m beyond the wall; reduce run.dt_fraction or check the initial state",
            p.id[i], w.name, t, s.step_count(), p.x[i], p.y[i], p.z[i], -d));
    }
  }
}

}  // namespace granseg
