#pragma once
// Virtual windows (paper section 3.2.2): rectangles on one wall. Every particle-wall collision
// on that wall (one per contact onset) whose contact point lies in a window counts; the count
// per unit time in the steady state is the flux F(N) through that window.
#include <cstdint>
#include <string>
#include <vector>

#include "analysis/block_average.hpp"
#include "engine/observer.hpp"
#include "measure/steady_interval.hpp"
#include "measure/time_series.hpp"

namespace granseg {

struct WindowRect {
  std::string name;
  // Bounds of the window in the two in-plane axes of the wall (ascending axis order).
  double lo[2], hi[2];
};

class VirtualWindowCounter : public Observer, public TimeSeriesColumns {
 public:
  // wall_name: the PlaneWall (by name) the windows lie on.
  VirtualWindowCounter(std::string wall_name, std::vector<WindowRect> windows, SteadyInterval steady);

  void start(const System& s) override;
  void resume(const System& s) override;
  void after_step(const System& s) override;
  void write_summary(nlohmann::json& summary) const override;

  void column_names(std::vector<std::string>& names) const override;
  void sample(const System& s, std::vector<double>& values) override;

  const std::vector<WindowRect>& windows() const { return windows_; }
  std::uint64_t total_count(std::size_t w) const { return total_[w]; }
  std::uint64_t steady_count(std::size_t w) const;
  // Collisions per second in the steady interval, with a block standard error.
  MeanWithError rate(std::size_t w) const;

  void checkpoint(StateArchive& archive) override;

 private:
  std::string wall_name_;
  std::uint32_t wall_ = 0;  // its index in System::walls(), looked up at start and resume
  int t0_ = 0, t1_ = 0;     // its in-plane axes
  std::vector<WindowRect> windows_;
  SteadyInterval steady_;
  std::vector<std::uint64_t> total_;
  std::vector<std::uint64_t> block_counts_;  // windows x blocks
};

}  // namespace granseg
