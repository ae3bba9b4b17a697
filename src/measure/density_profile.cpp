#include "measure/density_profile.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/system.hpp"
#include "io/state_archive.hpp"

namespace granseg {

DensityProfile::DensityProfile(double length, std::size_t slabs, std::uint64_t every, SteadyInterval steady)
    : length_(length), slabs_(slabs), every_(every ? every : 1), steady_(steady),
      block_counts_(steady.blocks * slabs, 0.0), block_samples_(steady.blocks, 0) {}

void DensityProfile::after_step(const System& s) {
  if (s.step_count() % every_ != 0 || !steady_.contains(s.time())) return;
  const std::size_t b = steady_.block_of(s.time());
  double* counts = &block_counts_[b * slabs_];
  const auto x = s.positions().x;
  const double scale = static_cast<double>(slabs_) / length_;
  const auto last = static_cast<std::ptrdiff_t>(slabs_) - 1;
  for (double xi : x) {
    const auto k = std::clamp<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(std::floor(xi * scale)), 0, last);
    counts[k] += 1.0;
  }
  ++block_samples_[b];
  ++samples_;
}

std::vector<MeanWithError> DensityProfile::fractions() const {
  std::vector<MeanWithError> out(slabs_);
  // Blocks without samples (a steady interval shorter than blocks x sample interval) are skipped.
  for (std::size_t k = 0; k < slabs_; ++k) {
    std::vector<double> per_block;
    for (std::size_t b = 0; b < steady_.blocks; ++b) {
      if (block_samples_[b] == 0) continue;
      double n = 0.0;
      for (std::size_t j = 0; j < slabs_; ++j) n += block_counts_[b * slabs_ + j];
      per_block.push_back(block_counts_[b * slabs_ + k] / n);
    }
    out[k] = block_mean(per_block);
  }
  return out;
}

void DensityProfile::write_summary(nlohmann::json& summary) const {
  nlohmann::json p;
  p["slabs"] = slabs_;
  p["samples"] = samples_;
  p["slab_width"] = length_ / static_cast<double>(slabs_);
  std::vector<double> f, e;
  for (const auto& m : fractions()) {
    f.push_back(m.mean);
    e.push_back(m.standard_error);
  }
  p["fraction"] = f;
  p["fraction_stderr"] = e;
  summary["profile"] = p;
}

void DensityProfile::write_files(const std::filesystem::path& dir) const {
  std::ofstream out(dir / "profile.csv");
  if (!out) throw std::runtime_error("cannot write " + (dir / "profile.csv").string());
  out << "slab,x_lo,x_hi,x_center,fraction,fraction_stderr\n";
  const double w = length_ / static_cast<double>(slabs_);
  const auto f = fractions();
  for (std::size_t k = 0; k < slabs_; ++k)
    out << fmt::format("{},{:.8g},{:.8g},{:.8g},{:.8g},{:.8g}\n", k, k * w, (k + 1) * w, (k + 0.5) * w, f[k].mean,
                       f[k].standard_error);
}

void DensityProfile::checkpoint(StateArchive& a) {
  a.expect("profile.slabs", static_cast<std::uint64_t>(slabs_));
  a.field("profile.block_counts", block_counts_);
  a.field("profile.block_samples", block_samples_);
  a.field("profile.samples", samples_);
  if (a.reading() && (block_counts_.size() != steady_.blocks * slabs_ || block_samples_.size() != steady_.blocks))
    throw CheckpointError("checkpoint: profile accumulators of the wrong size");
}

}  // namespace granseg
