#pragma once
// Density profile along the vibration axis (paper Fig. 4): [0, L] in equal slabs, the
// fraction of particles per slab averaged over samples in the steady interval. Centres
// beyond x = L (the piston out) count in the last slab, centres below 0 in the first.
#include <cstdint>
#include <utility>
#include <vector>

#include "analysis/block_average.hpp"
#include "engine/observer.hpp"
#include "measure/steady_interval.hpp"

namespace granseg {

class DensityProfile : public Observer {
 public:
  // A steady interval known in advance: the samples in it, accumulated per block.
  DensityProfile(double length, std::size_t slabs, std::uint64_t sample_every_steps, SteadyInterval steady);
  // A run whose end is decided while it runs (run.until_steady), at most max_steps long: every
  // sample accumulated per chunk of chunk_steps; at finish the steady interval is the second
  // half of the run made (adaptive_steady_start_step), cut into `blocks` runs of whole chunks.
  static DensityProfile until_steady(double length, std::size_t slabs, std::uint64_t sample_every_steps,
                                     std::uint64_t chunk_steps, std::uint64_t max_steps, std::size_t blocks);

  void after_step(const System& s) override;
  void finish(const System& s) override;
  void write_summary(nlohmann::json& summary) const override;
  void write_files(const std::filesystem::path& dir) const override;

  std::size_t slabs() const { return slabs_; }
  // Samples in the steady interval (for an adaptive run: once finished).
  std::uint64_t samples() const;
  // Time-averaged fraction of particles in each slab, with block standard errors.
  std::vector<MeanWithError> fractions() const;
  std::size_t blocks_with_samples() const;  // the blocks the fractions' errors come from

  void checkpoint(StateArchive& archive) override;

 private:
  DensityProfile(double length, std::size_t slabs, std::uint64_t every, SteadyInterval steady,
                 std::uint64_t chunk_steps, std::size_t cells);
  // The accumulator cells [first, last) of each block of the steady interval.
  std::vector<std::pair<std::size_t, std::size_t>> blocks() const;

  double length_;
  std::size_t slabs_;
  std::uint64_t every_;
  SteadyInterval steady_;         // fixed interval (chunk_steps_ == 0); else only its block count is used
  std::uint64_t chunk_steps_;     // 0: a fixed steady interval, one cell per block
  std::size_t cells_;             // blocks, or chunks of the longest run
  std::uint64_t end_step_ = 0;    // adaptive: the step the run ended at (set by finish)
  std::vector<double> cell_counts_;  // cells x slabs, particles counted
  std::vector<std::uint64_t> cell_samples_;
};

}  // namespace granseg
