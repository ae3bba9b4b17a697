// The recorded contacts, and their forces added to the particles of a block in the order
// of a single block, whatever the thread count.
#include "engine/system.hpp"

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;

void System::record_contact(BlockBuffers& out, std::uint32_t i, std::uint32_t j, const Vec3& force,
                            const Vec3& torque, double delta, double dissipation, double k, double wall_power) {
  out.forces.push_back({i, j, force.x, force.y, force.z, torque.x, torque.y, torque.z});
  out.books.push_back({0.5 * k * delta * delta, delta, dissipation, wall_power});
}

// Adds the recorded forces to the particles of block b, walking all records, and lists each
// particle touched once (branch-free: the slot is written every time, the count advances only
// for a particle not yet flagged).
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
  const auto add = [&](const ContactForceRecord& c) {
    const std::uint32_t i = c.i, j = c.j;
    if (i >= lo && i < hi) {
      fx[i] += c.fx; fy[i] += c.fy; fz[i] += c.fz;
      tx[i] += c.tx; ty[i] += c.ty; tz[i] += c.tz;
      touched[count] = i;
      count += flag[i] ^ 1u;
      flag[i] = 1;
    }
    if (j != kWall && j >= lo && j < hi) {
      fx[j] -= c.fx; fy[j] -= c.fy; fz[j] -= c.fz;
      tx[j] += c.tx; ty[j] += c.ty; tz[j] += c.tz;  // T = -a n x F_t for both
      touched[count] = j;
      count += flag[j] ^ 1u;
      flag[j] = 1;
    }
  };
  // The order of the full walk, whatever the blocks: every block's pair records, then every
  // block's wall records (a particle's sum of three or more contacts depends on the order).
  for (const bool walls : {false, true}) {
    for (const BlockBuffers& buf : scan_) {
      const std::size_t from = walls ? buf.pair_records : 0, to = walls ? buf.forces.size() : buf.pair_records;
      for (std::size_t r = from; r < to; ++r) add(buf.forces[r]);
    }
  }
  own.touched_count = count;
}

}  // namespace granseg
