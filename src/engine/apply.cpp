// The contact forces added to the particles of a block, in the order of a single block,
// whatever the thread count.
#include "engine/system.hpp"

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;

// Each particle of block b receives its contacts in one order, whatever the blocks: its pair
// contacts in list order, then its wall contacts wall by wall. The list is sorted by first
// with first < second, so a particle's pairs with an earlier first particle come first:
// those of earlier blocks (their spill rows), then the block's own rows in order, walls last.
// Each particle touched is listed once (branch-free: the slot is written every time, the
// count advances only for a particle not yet flagged).
void System::apply_contacts(int b) {
  std::size_t lo_, hi_;
  block_of(p_.size(), b, blocks_, lo_, hi_);
  const auto lo = static_cast<std::uint32_t>(lo_), hi = static_cast<std::uint32_t>(hi_);
  double* __restrict fx = p_.fx.data();
  double* __restrict fy = p_.fy.data();
  double* __restrict fz = p_.fz.data();
  double* __restrict tx = p_.tx.data();
  double* __restrict ty = p_.ty.data();
  double* __restrict tz = p_.tz.data();
  std::uint8_t* __restrict flag = in_contact_.data();
  BlockBuffers& own = scan_[static_cast<std::size_t>(b)];
  std::uint32_t* __restrict touched = own.touched.data();
  std::size_t count = own.touched_count;
  const auto mark = [&](std::uint32_t i) {
    touched[count] = i;
    count += flag[i] ^ 1u;
    flag[i] = 1;
  };
  // -F on the second particle, the same torque (T = -a n x F_t for both).
  const auto add_second = [&](const ContactColumns& c, std::size_t r) {
    const std::uint32_t j = c.j[r];
    fx[j] -= c.fx[r]; fy[j] -= c.fy[r]; fz[j] -= c.fz[r];
    tx[j] += c.tx[r]; ty[j] += c.ty[r]; tz[j] += c.tz[r];
    mark(j);
  };
  const auto add_first = [&](const ContactColumns& c, std::size_t r) {
    const std::uint32_t i = c.i[r];
    fx[i] += c.fx[r]; fy[i] += c.fy[r]; fz[i] += c.fz[r];
    tx[i] += c.tx[r]; ty[i] += c.ty[r]; tz[i] += c.tz[r];
    mark(i);
  };
  for (int e = 0; e < b; ++e) {
    const BlockBuffers& earlier = scan_[static_cast<std::size_t>(e)];
    for (std::size_t s = 0; s < earlier.spill_count; ++s) {
      const std::uint32_t r = earlier.spill[s];
      const std::uint32_t j = earlier.pairs.j[r];
      if (j >= lo && j < hi) add_second(earlier.pairs, r);
    }
  }
  const ContactColumns& pairs = own.pairs;
  for (std::size_t r = 0; r < pairs.size; ++r) {
    add_first(pairs, r);
    if (pairs.j[r] < hi) add_second(pairs, r);
  }
  const ContactColumns& walls = own.walls;
  for (std::size_t r = 0; r < walls.size; ++r) add_first(walls, r);
  own.touched_count = count;
}

}  // namespace granseg
