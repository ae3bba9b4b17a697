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

DensityProfile::DensityProfile(double length, std::size_t slabs, std::uint64_t every, SteadyInterval steady,
                               std::uint64_t chunk_steps, std::size_t cells)
    : length_(length), slabs_(slabs), every_(every ? every : 1), steady_(steady), chunk_steps_(chunk_steps),
      cells_(cells), cell_counts_(cells * slabs, 0.0), cell_samples_(cells, 0) {}

DensityProfile::DensityProfile(double length, std::size_t slabs, std::uint64_t every, SteadyInterval steady)
    : DensityProfile(length, slabs, every, steady, 0, steady.blocks) {}

DensityProfile DensityProfile::until_steady(double length, std::size_t slabs, std::uint64_t every,
                                            std::uint64_t chunk_steps, std::uint64_t max_steps, std::size_t blocks) {
  SteadyInterval blocks_only;
  blocks_only.blocks = blocks;
  // The sample at the last step max_steps lies in chunk max_steps / chunk_steps.
  return {length, slabs, every, blocks_only, chunk_steps, static_cast<std::size_t>(max_steps / chunk_steps) + 1};
}

void DensityProfile::after_step(const System& s) {
  if (s.step_count() % every_ != 0) return;
  std::size_t cell = 0;
  if (chunk_steps_ == 0) {
    if (!steady_.contains(s.time())) return;
    cell = steady_.block_of(s.time());
  } else {
    cell = std::min<std::size_t>(static_cast<std::size_t>(s.step_count() / chunk_steps_), cells_ - 1);
  }
  double* counts = &cell_counts_[cell * slabs_];
  const auto x = s.positions().x;
  const double scale = static_cast<double>(slabs_) / length_;
  const auto last = static_cast<std::ptrdiff_t>(slabs_) - 1;
  for (double xi : x) {
    const auto k = std::clamp<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(std::floor(xi * scale)), 0, last);
    counts[k] += 1.0;
  }
  ++cell_samples_[cell];
}

void DensityProfile::finish(const System& s) { end_step_ = s.step_count(); }

std::vector<std::pair<std::size_t, std::size_t>> DensityProfile::blocks() const {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  if (chunk_steps_ == 0) {
    for (std::size_t b = 0; b < cells_; ++b) out.emplace_back(b, b + 1);
    return out;
  }
  const std::size_t first = static_cast<std::size_t>(adaptive_steady_start_step(end_step_, chunk_steps_) / chunk_steps_);
  const std::size_t last = std::min<std::size_t>(static_cast<std::size_t>(end_step_ / chunk_steps_), cells_ - 1);
  if (first > last) return out;
  // Equal runs of chunks, to within one chunk.
  const std::size_t n = last - first + 1, blocks = steady_.blocks;
  for (std::size_t b = 0; b < blocks; ++b) out.emplace_back(first + b * n / blocks, first + (b + 1) * n / blocks);
  return out;
}

std::uint64_t DensityProfile::samples() const {
  std::uint64_t n = 0;
  for (const auto& [lo, hi] : blocks())
    for (std::size_t c = lo; c < hi; ++c) n += cell_samples_[c];
  return n;
}

std::vector<MeanWithError> DensityProfile::fractions() const {
  // Each block's slab counts and total, summed once over its chunks; blocks without samples (a
  // steady interval shorter than blocks x sample interval) are skipped.
  std::vector<std::vector<double>> per_slab(slabs_);
  std::vector<double> in_block(slabs_);
  for (const auto& [lo, hi] : blocks()) {
    std::fill(in_block.begin(), in_block.end(), 0.0);
    std::uint64_t samples = 0;
    for (std::size_t c = lo; c < hi; ++c) {
      samples += cell_samples_[c];
      for (std::size_t k = 0; k < slabs_; ++k) in_block[k] += cell_counts_[c * slabs_ + k];
    }
    if (samples == 0) continue;
    double n = 0.0;
    for (std::size_t k = 0; k < slabs_; ++k) n += in_block[k];
    for (std::size_t k = 0; k < slabs_; ++k) per_slab[k].push_back(in_block[k] / n);
  }
  std::vector<MeanWithError> out(slabs_);
  for (std::size_t k = 0; k < slabs_; ++k) out[k] = block_mean(per_slab[k]);
  return out;
}

std::size_t DensityProfile::blocks_with_samples() const {
  std::size_t n = 0;
  for (const auto& [lo, hi] : blocks()) {
    std::uint64_t samples = 0;
    for (std::size_t c = lo; c < hi; ++c) samples += cell_samples_[c];
    n += samples > 0;
  }
  return n;
}

void DensityProfile::write_summary(nlohmann::json& summary) const {
  nlohmann::json p;
  p["slabs"] = slabs_;
  p["samples"] = samples();
  // The errors are the spread between blocks: with fewer than two sampled blocks they are not
  // estimated (written as 0); the run says so.
  p["blocks_with_samples"] = blocks_with_samples();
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
  a.expect("profile.chunk_steps", chunk_steps_);
  a.field("profile.cell_counts", cell_counts_);
  a.field("profile.cell_samples", cell_samples_);
  if (a.reading() && (cell_counts_.size() != cells_ * slabs_ || cell_samples_.size() != cells_))
    throw CheckpointError("checkpoint: profile accumulators of the wrong size");
}

}  // namespace granseg
