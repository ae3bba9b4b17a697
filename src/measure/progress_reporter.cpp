#include "measure/progress_reporter.hpp"

#include <cstdio>

#include <fmt/format.h>

#include "core/clock_text.hpp"
#include "engine/system.hpp"

namespace granseg {
ProgressReporter::ProgressReporter(double interval_seconds, std::uint64_t total_steps)
    : interval_(interval_seconds), total_(total_steps) {}

void ProgressReporter::start(const System& s) {
  begin_ = last_ = Clock::now();
  first_step_ = s.step_count();
}

void ProgressReporter::resume(const System& s) { start(s); }

void ProgressReporter::after_step(const System& s) {
  // Reading the clock costs ~20 ns: look only every 1024 steps.
  if (interval_ <= 0.0 || (s.step_count() & 1023u) != 0) return;
  const auto now = Clock::now();
  if (std::chrono::duration<double>(now - last_).count() < interval_) return;
  last_ = now;
  print(s, false);
}

void ProgressReporter::finish(const System& s) {
  if (printed_) print(s, true);
}

void ProgressReporter::print(const System& s, bool final_line) {
  const double wall = std::chrono::duration<double>(Clock::now() - begin_).count();
  const double done = total_ ? static_cast<double>(s.step_count()) / static_cast<double>(total_) : 1.0;
  const double steps_here = static_cast<double>(s.step_count() - first_step_);
  const double left = total_ > s.step_count() ? static_cast<double>(total_ - s.step_count()) : 0.0;
  const double eta = steps_here > 0.0 ? wall * left / steps_here : 0.0;
  const double rate = wall > 0.0 ? steps_here * static_cast<double>(s.size()) / wall : 0.0;
  const std::string line = fmt::format("granseg: t = {:.3f} / {:.3f} s ({:5.1f}%)  wall {}  {} {}  {:.3g} particle-steps/s",
                                       s.time(), static_cast<double>(total_) * s.dt(), 100.0 * done, clock_text(wall),
                                       final_line ? "done" : "ETA", final_line ? "" : clock_text(eta), rate);
  std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  printed_ = true;
}

}  // namespace granseg
