#pragma once
// One progress line on stderr every few wall-clock seconds: simulated time, wall time, ETA.
#include <chrono>
#include <cstdint>

#include "engine/observer.hpp"

namespace granseg {

class ProgressReporter : public Observer {
 public:
  // interval_seconds <= 0 disables the reporter.
  ProgressReporter(double interval_seconds, std::uint64_t total_steps);

  void start(const System& s) override;
  void after_step(const System& s) override;
  void finish(const System& s) override;
  void resume(const System& s) override;

 private:
  using Clock = std::chrono::steady_clock;
  void print(const System& s, bool final_line);

  double interval_;
  std::uint64_t total_;
  Clock::time_point begin_, last_;
  bool printed_ = false;
  std::uint64_t first_step_ = 0;  // of this process (a resumed run starts later)
};

}  // namespace granseg
