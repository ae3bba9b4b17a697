#pragma once
// Stops the run when the state can no longer be trusted: a position or velocity that is not
// finite, a particle centre on the far side of a wall plane (it left the cell), a centre that
// passed a divider plate outside its opening (through the solid plate), or a contact
// overlap beyond a set fraction of R (the linear contact law is meaningless there; dt is too
// large or the contacts too soft for the impact speeds).
#include <cstdint>
#include <stdexcept>

#include "engine/observer.hpp"

namespace granseg {

class ContainmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ContainmentGuard : public Observer {
 public:
  // every_steps: steps between full checks (positions, velocities); the overlap and the plate
  // crossings are checked every step (the engine measures them anyway).
  ContainmentGuard(std::uint64_t every_steps, double max_overlap_fraction)
      : every_(every_steps ? every_steps : 1), max_overlap_fraction_(max_overlap_fraction) {}
  void start(const System& s) override;
  void after_step(const System& s) override;
  void finish(const System& s) override;
  std::uint64_t checks() const { return checks_; }

  // Throws ContainmentError naming the particle and what is wrong with it.
  static void check_now(const System& s);
  // The same check without the messages: true when nothing is wrong.
  static bool all_contained(const System& s);
  void check_overlap(const System& s) const;
  void check_plate_crossings(const System& s) const;
  // How far outside the opening, in units of R, a crossing centre may lie: the engine sees a
  // crossing after the step, up to one step's motion (far below R/10) past the plane.
  static constexpr double kCrossingTolerance = 0.1;

  void checkpoint(StateArchive& archive) override;
  void resume(const System& s) override;

 private:
  std::uint64_t every_;
  double max_overlap_fraction_;
  double radius_ = 0.0;  // set at start: after_step must not touch the particles (pending kick)
  std::uint64_t checks_ = 0;
};

}  // namespace granseg
