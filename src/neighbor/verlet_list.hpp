#pragma once
// Cell list + Verlet (half) neighbour list with a skin. The list holds every pair closer than
// cutoff + skin at build time; it stays valid until some particle has moved more than skin/2,
// so no contact can be missed in between.
#include <array>
#include <cstdint>
#include <vector>

#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "io/state_archive.hpp"

namespace granseg {

struct Box {
  Vec3 lo, hi;
};

class VerletList {
 public:
  // cutoff: contact distance (2R); domain: the region particles can occupy (positions
  // outside are clamped into the edge cells, so a stray particle degrades speed, not safety).
  VerletList(double cutoff, double skin, const Box& domain);

  double skin() const { return skin_; }
  std::uint64_t builds() const { return builds_; }

  // The rebuild criterion: true when the largest squared displacement of any particle since
  // the last build (the engine measures it in its drift loop, against reference_positions())
  // exceeds (skin/2)^2.
  bool needs_rebuild(double max_displacement2) const { return max_displacement2 > 0.25 * skin_ * skin_; }
  // The particles in cell order (a stable counting sort by cell index): order[k] is the store
  // index of the k-th particle. Storing them in this order keeps neighbours close in memory.
  void cell_order(const ParticleStore& p, std::vector<std::uint32_t>& order);
  // Builds the list for a store just reordered by cell_order() (same positions, permuted): the
  // cell sort of cell_order() is reused, renumbered, instead of counted again.
  void build_in_cell_order(const ParticleStore& p);
  // Positions at the last build (x, y, z arrays).
  const std::array<std::vector<double>, 3>& reference_positions() const { return ref_; }

  // The close pairs, each once: (first[k], second[k]). A flat list rather than per-particle
  // rows, so the force loop costs nothing for the many particles with no neighbour.
  const std::vector<std::uint32_t>& first() const { return first_; }
  const std::vector<std::uint32_t>& second() const { return second_; }
  std::size_t pairs() const { return first_.size(); }

  // The list as built (pairs in build order, reference positions, build count); the cell grid
  // is scratch of the build and not saved.
  void checkpoint(StateArchive& archive);

 private:
  void count_into_cells(const ParticleStore& p);  // fills particle_cell_, cell_start_, cell_items_
  void build_pairs(const ParticleStore& p);       // from the cell sort and the current positions

  double cutoff_, skin_;
  Box domain_;
  int nc_[3];
  double inv_cell_[3];
  std::vector<std::uint32_t> cell_start_, cell_items_, particle_cell_, scratch_cell_;
  std::vector<std::uint32_t> first_, second_;
  std::array<std::vector<double>, 3> ref_;
  std::uint64_t builds_ = 0;
};

}  // namespace granseg
