// The contact forces added to the particles of a block, in the order of a single block,
// whatever the thread count.
#include "engine/system.hpp"

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;

namespace {

// The sums a block adds into, with the list of the particles it touches. Loops take these as
// restrict-qualified parameters: a store through a uint8_t flag may alias anything, and
// without restrict GCC reloads every array's address after each one.
struct SumTarget {
  double *fx, *fy, *fz, *tx, *ty, *tz;
  std::uint8_t* flag;
  std::uint32_t* touched;
};

// Which side of a row a loop adds: the force on i (first), or -F on j (second, with the same
// torque: T = -a n x F_t for both); j only where the block owns it (below hi for its own rows,
// in [lo, hi) for an earlier block's spill rows).
enum class Rows { kFirst, kFirstAndSecondBelow, kSecondWithin };

// Adds rows (all, or those listed in `pick`) to the sums; each particle touched is listed
// once (branch-free: the slot is written every time, the count advances only for a particle
// not yet flagged). Returns the new count.
template <Rows kRows>
std::size_t add_rows(std::size_t nrows, const std::uint32_t* __restrict pick, const std::uint32_t* __restrict ri,
                     const std::uint32_t* __restrict rj, const double* __restrict rfx, const double* __restrict rfy,
                     const double* __restrict rfz, const double* __restrict rtx, const double* __restrict rty,
                     const double* __restrict rtz, std::uint32_t lo, std::uint32_t hi, double* __restrict fx,
                     double* __restrict fy, double* __restrict fz, double* __restrict tx, double* __restrict ty,
                     double* __restrict tz, std::uint8_t* __restrict flag, std::uint32_t* __restrict touched,
                     std::size_t count) {
  for (std::size_t n = 0; n < nrows; ++n) {
    const std::size_t r = pick ? pick[n] : n;
    if constexpr (kRows != Rows::kSecondWithin) {
      const std::uint32_t i = ri[r];
      fx[i] += rfx[r]; fy[i] += rfy[r]; fz[i] += rfz[r];
      tx[i] += rtx[r]; ty[i] += rty[r]; tz[i] += rtz[r];
      touched[count] = i;
      count += flag[i] ^ 1u;
      flag[i] = 1;
    }
    if constexpr (kRows != Rows::kFirst) {
      const std::uint32_t j = rj[r];
      const bool mine = kRows == Rows::kSecondWithin ? (j >= lo && j < hi) : j < hi;
      if (mine) {
        fx[j] -= rfx[r]; fy[j] -= rfy[r]; fz[j] -= rfz[r];
        tx[j] += rtx[r]; ty[j] += rty[r]; tz[j] += rtz[r];
        touched[count] = j;
        count += flag[j] ^ 1u;
        flag[j] = 1;
      }
    }
  }
  return count;
}

template <Rows kRows>
std::size_t add_rows(std::size_t nrows, const std::uint32_t* pick, const ContactRowPointers& c, std::uint32_t lo,
                     std::uint32_t hi, const SumTarget& t, std::size_t count) {
  return add_rows<kRows>(nrows, pick, c.i, c.j, c.fx, c.fy, c.fz, c.tx, c.ty, c.tz, lo, hi, t.fx, t.fy, t.fz, t.tx,
                         t.ty, t.tz, t.flag, t.touched, count);
}

}  // namespace

// Each particle of block b receives its contacts in one order, whatever the blocks: its pair
// contacts in list order, then its wall contacts wall by wall. The list is sorted by first
// with first < second, so a particle's pairs with an earlier first particle come first:
// those of earlier blocks (their spill rows), then the block's own rows in order, walls last.
void System::apply_contacts(int b) {
  std::size_t lo_, hi_;
  block_of(p_.size(), b, blocks_, lo_, hi_);
  const auto lo = static_cast<std::uint32_t>(lo_), hi = static_cast<std::uint32_t>(hi_);
  BlockBuffers& own = scan_[static_cast<std::size_t>(b)];
  const SumTarget t{p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(),         p_.ty.data(),
                    p_.tz.data(), in_contact_.data(), own.touched.data()};
  std::size_t count = own.touched_count;
  for (int e = 0; e < b; ++e) {
    const BlockBuffers& earlier = scan_[static_cast<std::size_t>(e)];
    count = add_rows<Rows::kSecondWithin>(earlier.spill_count, earlier.spill.data(), earlier.pairs.view(), lo, hi, t,
                                          count);
  }
  count = add_rows<Rows::kFirstAndSecondBelow>(own.pairs.size, nullptr, own.pairs.view(), lo, hi, t, count);
  count = add_rows<Rows::kFirst>(own.walls.size, nullptr, own.walls.view(), lo, hi, t, count);
  own.touched_count = count;
}

}  // namespace granseg
