#pragma once
// Stops the run if a particle centre is ever found on the far side of a wall plane: a
// particle has left the cell, and no later result could be trusted.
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
  explicit ContainmentGuard(std::uint64_t every_steps) : every_(every_steps ? every_steps : 1) {}
  void start(const System& s) override;
  void after_step(const System& s) override;
  void finish(const System& s) override;
  std::uint64_t checks() const { return checks_; }

  // Throws ContainmentError naming the particle and the wall.
  static void check_now(const System& s);

 private:
  std::uint64_t every_;
  std::uint64_t checks_ = 0;
};

}  // namespace granseg
