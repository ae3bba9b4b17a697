// The lists a step relies on, rebuilt when a particle may have moved skin/2: the store
// sorted into cell order, the neighbour list, the wall candidates and the touched lists.
#include "engine/system.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/kernel_clones.hpp"
#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;
using engine_detail::compact_passing;

// The touched lists say where the sparse contact sums are nonzero; they are exactly the
// particles flagged, listed block by block (their order within a block does not matter: each
// entry is handled on its own).
void System::touched_lists_from_flags() {
  for (int b = 0; b < blocks_; ++b) {
    std::size_t lo, hi;
    block_of(p_.size(), b, blocks_, lo, hi);
    BlockBuffers& buf = scan_[static_cast<std::size_t>(b)];
    buf.touched_count = buf.touched_prev_count = 0;
    for (std::size_t i = lo; i < hi; ++i) {
      if (in_contact_[i]) buf.touched[buf.touched_count++] = static_cast<std::uint32_t>(i);
      if (in_contact_prev_[i]) buf.touched_prev[buf.touched_prev_count++] = static_cast<std::uint32_t>(i);
    }
  }
}

// The store permuted into cell order. The contact sums are nonzero only where flagged (the
// rest hold +0.0: they start so and are cleared so, check_invariants), and within a step the
// current ones are all clear: so they are moved entry by flagged entry into an array kept
// clear, rather than gathered whole (12 of the 21 arrays, and in a gas a few entries of each).
// The array each one leaves is cleared where it was flagged and serves the next.
void System::sort_by_cell() {
  list_.cell_order(p_, order_);
  const std::size_t n = p_.size();
  auto gather = [&](auto& v, auto& scratch) {  // v[k] = v[order_[k]], through a reused buffer
    scratch.resize(n);
    for (std::size_t k = 0; k < n; ++k) scratch[k] = v[order_[k]];
    std::swap(v, scratch);
  };
  p_.for_each_state_array([&](const char*, std::vector<double>& v) { gather(v, sort_scratch_); });
  gather(p_.id, sort_scratch_u32_);
  gather(wall_contact_bits_, sort_scratch_u32_);
  gather(plate_side_bits_, sort_scratch_u32_);
  new_index_.resize(n);
  for (std::size_t k = 0; k < n; ++k) new_index_[order_[k]] = static_cast<std::uint32_t>(k);
  clear_sum_.resize(n, 0.0);
  const auto move_sums = [&](const std::vector<std::uint8_t>& flag, std::initializer_list<std::vector<double>*> sums) {
    flagged_.clear();
    for (std::uint32_t i = 0; i < n; ++i)
      if (flag[i]) flagged_.push_back(i);
    for (std::vector<double>* v : sums) {
      for (const std::uint32_t i : flagged_) clear_sum_[new_index_[i]] = (*v)[i];
      std::swap(*v, clear_sum_);
      for (const std::uint32_t i : flagged_) clear_sum_[i] = 0.0;
    }
  };
  move_sums(in_contact_, {&p_.fx, &p_.fy, &p_.fz, &p_.tx, &p_.ty, &p_.tz});
  move_sums(in_contact_prev_, {&p_.fx_prev, &p_.fy_prev, &p_.fz_prev, &p_.tx_prev, &p_.ty_prev, &p_.tz_prev});
  gather(in_contact_, sort_scratch_u8_);
  gather(in_contact_prev_, sort_scratch_u8_);
  touched_lists_from_flags();
}

// The filters of the scans write a slot for every entry they look at. Every listed pair is
// due at the next evaluation (a new list, or a restored one whose travel was not saved).
void System::size_scan_scratch() {
  for (BlockBuffers& b : scan_) {
    b.wall_hits.resize(wall_entry_particle_.size());
    b.pair_hits.resize(list_.pairs());
    b.pair_due_list.resize(list_.pairs());
  }
  travel_ = 0.0;
  pair_due_.assign(list_.pairs(), 0.0);
}

namespace {

// Writes to out, in store order, the particles within reach of the wall swept over its stroke,
// and returns their count: the test a vector pass in the kernels' clones, the few that pass
// compacted by bit masks (a branch per particle mispredicted at every candidate, a branch-free
// append was slower still; the plates, one or none, keep a scalar branch-free append).
GRANSEG_KERNEL std::size_t find_wall_candidates(const PlaneWallAt& swept, double reach, const double* __restrict a,
                                                const double* __restrict u, const double* __restrict v, std::size_t n,
                                                std::uint32_t* __restrict out) {
  const PlaneWallAt w = swept;
  return compact_passing(0, n, [&](std::size_t i) { return (w.distance(a[i]) < reach) & w.covers(u[i], v[i]); }, out);
}

}  // namespace

void System::rebuild_lists() {
  // Particles are stored in cell order, renumbered at every rebuild, so that the pairs and the
  // blocks of the threads touch compact stretches of memory. Observers that keep per-particle
  // state key it by id, which follows the particle.
  sort_by_cell();
  list_.build_in_cell_order(p_);
  displacement_bound_ = 0.0;
  const std::size_t n = p_.size();
  const double reach = p_.radius + list_.skin();
  // A particle is a wall candidate if, anywhere in the wall's stroke, it could come within
  // R of it before the next rebuild (it moves less than skin/2 in between).
  // Candidates go straight into the flat (wall, particle) list the force scan walks, wall by
  // wall, in store order; a contact flag survives only for a particle that is still a
  // candidate of its wall.
  wall_contact_bits_scratch_.assign(n, 0u);
  if (const std::size_t room = (walls_.size() + plates_.size()) * n; wall_entry_scratch_.size() < room)
    wall_entry_scratch_.resize(room);
  std::uint32_t* entries = wall_entry_scratch_.data();
  std::size_t m = 0;
  wall_entry_start_.assign(1, 0u);
  auto close_wall = [&](std::size_t wall) {
    for (std::size_t e = wall_entry_start_.back(); e < m; ++e)
      wall_contact_bits_scratch_[entries[e]] |= wall_contact_bits_[entries[e]] & (1u << wall);
    wall_entry_start_.push_back(static_cast<std::uint32_t>(m));
  };
  const double* pos[3] = {p_.x.data(), p_.y.data(), p_.z.data()};
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    const PlaneWall& w = walls_[k];
    m += find_wall_candidates(w.swept(reach), reach, pos[w.axis], pos[w.tangent_axis(0)], pos[w.tangent_axis(1)], n,
                              entries + m);
    close_wall(k);
  }
  for (std::size_t k = 0; k < plates_.size(); ++k) {
    const DividerPlate& d = plates_[k];
    for (std::uint32_t i = 0; i < n; ++i) {
      entries[m] = i;
      m += d.within(p_.x[i], p_.y[i], p_.z[i], reach) ? 1 : 0;
    }
    close_wall(walls_.size() + k);
  }
  wall_entry_particle_.assign(entries, entries + m);
  std::swap(wall_contact_bits_, wall_contact_bits_scratch_);
  size_scan_scratch();
}

}  // namespace granseg
