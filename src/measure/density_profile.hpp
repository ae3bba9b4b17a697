#pragma once
// Density profile along the vibration axis (paper Fig. 4): [0, L] in equal slabs, the
// fraction of particles per slab averaged over samples in the steady interval. Centres
// beyond x = L (the piston out) count in the last slab, centres below 0 in the first.
#include <cstdint>
#include <vector>

#include "analysis/block_average.hpp"
#include "engine/observer.hpp"
#include "measure/steady_interval.hpp"

namespace granseg {

class DensityProfile : public Observer {
 public:
  DensityProfile(double length, std::size_t slabs, std::uint64_t sample_every_steps, SteadyInterval steady);

  void after_step(const System& s) override;
  void write_summary(nlohmann::json& summary) const override;
  void write_files(const std::filesystem::path& dir) const override;

  std::size_t slabs() const { return slabs_; }
  std::uint64_t samples() const { return samples_; }
  // Time-averaged fraction of particles in each slab, with block standard errors.
  std::vector<MeanWithError> fractions() const;

  void checkpoint(StateArchive& archive) override;

 private:
  double length_;
  std::size_t slabs_;
  std::uint64_t every_;
  SteadyInterval steady_;
  std::vector<double> block_counts_;  // blocks x slabs, particles counted
  std::vector<std::uint64_t> block_samples_;
  std::uint64_t samples_ = 0;
};

}  // namespace granseg
