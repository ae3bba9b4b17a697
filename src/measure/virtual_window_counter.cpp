#include "measure/virtual_window_counter.hpp"

#include <nlohmann/json.hpp>

#include "engine/system.hpp"
#include "io/state_archive.hpp"

namespace granseg {

VirtualWindowCounter::VirtualWindowCounter(std::string wall_name, std::vector<WindowRect> windows,
                                           SteadyInterval steady)
    : wall_name_(std::move(wall_name)), windows_(std::move(windows)), steady_(steady), total_(windows_.size(), 0),
      block_counts_(windows_.size() * steady.blocks, 0) {}

void VirtualWindowCounter::start(const System& s) {
  wall_ = s.wall_index(wall_name_);
  t0_ = s.walls()[wall_].tangent_axis(0);
  t1_ = s.walls()[wall_].tangent_axis(1);
}

void VirtualWindowCounter::resume(const System& s) { start(s); }

void VirtualWindowCounter::after_step(const System& s) {
  const auto onsets = s.wall_onsets();
  if (onsets.empty()) return;
  const double t = s.time();
  const bool steady = steady_.contains(t);
  const std::size_t block = steady ? steady_.block_of(t) : 0;
  for (const WallContactOnset& o : onsets) {
    if (o.wall != wall_) continue;
    const double p[3] = {o.px, o.py, o.pz};
    for (std::size_t w = 0; w < windows_.size(); ++w) {
      const WindowRect& r = windows_[w];
      if (p[t0_] < r.lo[0] || p[t0_] > r.hi[0] || p[t1_] < r.lo[1] || p[t1_] > r.hi[1]) continue;
      ++total_[w];
      if (steady) ++block_counts_[w * steady_.blocks + block];
    }
  }
}

std::uint64_t VirtualWindowCounter::steady_count(std::size_t w) const {
  std::uint64_t n = 0;
  for (std::size_t b = 0; b < steady_.blocks; ++b) n += block_counts_[w * steady_.blocks + b];
  return n;
}

MeanWithError VirtualWindowCounter::rate(std::size_t w) const {
  std::vector<double> rates(steady_.blocks);
  for (std::size_t b = 0; b < steady_.blocks; ++b)
    rates[b] = static_cast<double>(block_counts_[w * steady_.blocks + b]) / steady_.block_length();
  return block_mean(rates);
}

void VirtualWindowCounter::write_summary(nlohmann::json& summary) const {
  nlohmann::json arr = nlohmann::json::array();
  for (std::size_t w = 0; w < windows_.size(); ++w) {
    const auto r = rate(w);
    arr.push_back({{"name", windows_[w].name},
                   {"lo", {windows_[w].lo[0], windows_[w].lo[1]}},
                   {"hi", {windows_[w].hi[0], windows_[w].hi[1]}},
                   {"collisions_total", total_[w]},
                   {"collisions_steady", steady_count(w)},
                   {"rate", r.mean},
                   {"rate_stderr", r.standard_error}});
  }
  summary["virtual_windows"] = arr;
}

void VirtualWindowCounter::column_names(std::vector<std::string>& names) const {
  for (const auto& w : windows_) names.push_back("window_" + w.name + "_collisions");
}

void VirtualWindowCounter::sample(const System&, std::vector<double>& values) {
  for (auto n : total_) values.push_back(static_cast<double>(n));
}

void VirtualWindowCounter::checkpoint(StateArchive& a) {
  a.expect("windows.count", static_cast<std::uint64_t>(windows_.size()));
  a.field("windows.total", total_);
  a.field("windows.block_counts", block_counts_);
  if (a.reading() && (total_.size() != windows_.size() || block_counts_.size() != windows_.size() * steady_.blocks))
    throw CheckpointError("checkpoint: window counts of the wrong size");
}

}  // namespace granseg
