// The pair contacts of one block's share of the neighbour list: filter, plate test, kernel.
#include "engine/system.hpp"

#include <algorithm>
#include <cmath>

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;
using engine_detail::compact_passing;
using engine_detail::compact_passing_dense;

namespace {

// The pair contacts listed in hits (indices into the pair list, all touching): force and
// torque on i, overlap and dissipated power, into the arrays out_* (and i, j into out_i,
// out_j, the rows apply reads). No branch depends on the
// data, so the loop vectorizes (gathers for the particle values); the arithmetic is that of
// evaluate(), term by term, so every clone computes the same bits.
GRANSEG_KERNEL void pair_contact_kernel(
    std::size_t nhits, const std::uint32_t* __restrict hits, const std::uint32_t* __restrict first,
    const std::uint32_t* __restrict second, double d0, double hm, double hi, const SpringDashpot law,
    const LeverArmRule lever,
    const double* __restrict x, const double* __restrict y, const double* __restrict z, const double* __restrict vx,
    const double* __restrict vy, const double* __restrict vz, const double* __restrict wx,
    const double* __restrict wy, const double* __restrict wz, const double* __restrict fx,
    const double* __restrict fy, const double* __restrict fz, const double* __restrict tx,
    const double* __restrict ty, const double* __restrict tz, std::uint32_t* __restrict out_i,
    std::uint32_t* __restrict out_j, double* __restrict out_fx, double* __restrict out_fy,
    double* __restrict out_fz, double* __restrict out_tx, double* __restrict out_ty, double* __restrict out_tz,
    double* __restrict out_delta, double* __restrict out_dissipation) {
#pragma omp simd
  for (std::size_t h = 0; h < nhits; ++h) {
    const std::uint32_t i = first[hits[h]], j = second[hits[h]];
    out_i[h] = i;
    out_j[h] = j;
    const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r, ny = dy * inv_r, nz = dz * inv_r;
    const double delta = d0 - r;
    const double arm = lever.at(r);  // the same for both equal spheres
    const RelativeMotion now{vx[i] - vx[j], vy[i] - vy[j], vz[i] - vz[j],
                             arm * (wx[i] + wx[j]), arm * (wy[i] + wy[j]), arm * (wz[i] + wz[j])};
    // Full-step estimate v(t+dt) ~ v(t+dt/2) + F(t) dt / 2m, for the dissipated power only
    // (gravity, the same for both, drops out of the difference).
    const RelativeMotion full{now.vx + hm * (fx[i] - fx[j]), now.vy + hm * (fy[i] - fy[j]),
                              now.vz + hm * (fz[i] - fz[j]), now.sx + arm * hi * (tx[i] + tx[j]),
                              now.sy + arm * hi * (ty[i] + ty[j]), now.sz + arm * hi * (tz[i] + tz[j])};
    const ContactForce c = evaluate(law, nx, ny, nz, delta, now, full);
    out_fx[h] = c.fx;
    out_fy[h] = c.fy;
    out_fz[h] = c.fz;
    const Vec3 torque = contact_torque(arm, nx, ny, nz, c);
    out_tx[h] = torque.x;
    out_ty[h] = torque.y;
    out_tz[h] = torque.z;
    out_delta[h] = delta;
    out_dissipation[h] = c.dissipation;
  }
}

// The listed pairs [begin, end) that may touch: those whose due travel has been reached,
// compacted into due_list. A stream over one double per pair: in the gas most pairs are far
// from touching for many steps, and this is all the filter spends on them.
GRANSEG_KERNEL std::size_t due_pairs(std::size_t begin, std::size_t end, const double* __restrict due, double travel,
                                     std::uint32_t* __restrict due_list) {
  return compact_passing(begin, end, [&](std::size_t k) { return due[k] <= travel; }, due_list);
}

// A pair at distance r now cannot touch before each of its particles has moved (r - d0)/2:
// before travel + (r - d0)/2. The margin (a millionth of a micrometre per millimetre of d0)
// covers the rounding of r and of the positions, far below it for positions under 1 m. A
// pair that touches gets a due travel below the present one: it is tested again next time.
inline double due_travel(double r2, double d0, double travel) {
  return travel + 0.5 * (std::sqrt(r2) - d0) - 1e-9 * d0;
}

// Of the due pairs due_list[0, ndue), those closer than d0 (d02 = d0^2), compacted into hits
// (as positions in due_list, in order); each one's due travel renewed.
GRANSEG_KERNEL std::size_t touching_pairs(std::size_t ndue, const std::uint32_t* __restrict due_list,
                                          const std::uint32_t* __restrict first, const std::uint32_t* __restrict second,
                                          const double* __restrict x, const double* __restrict y,
                                          const double* __restrict z, double d0, double travel, double* __restrict due,
                                          std::uint32_t* __restrict hits) {
  const double d02 = d0 * d0;
  return compact_passing(0, ndue, [&](std::size_t h) {
    const std::uint32_t k = due_list[h];
    const std::uint32_t i = first[k], j = second[k];
    const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    due[k] = due_travel(r2, d0, travel);
    return r2 < d02;
  }, hits);
}

// x, y, z, 0 per particle: one 32-byte load per particle of a pair. GCC's vector extension
// (lowered to two SSE2 halves in the baseline clone); rows on 32 bytes.
typedef double Row4 __attribute__((vector_size(32)));

GRANSEG_KERNEL void pack_rows(std::size_t lo, std::size_t hi, const double* __restrict x,
                              const double* __restrict y, const double* __restrict z, double* __restrict rows) {
  for (std::size_t i = lo; i < hi; ++i) {
    rows[4 * i] = x[i];
    rows[4 * i + 1] = y[i];
    rows[4 * i + 2] = z[i];
    rows[4 * i + 3] = 0.0;
  }
}

// The listed pairs [begin, end) closer than d0 (d02 = d0^2), from the packed rows, compacted
// into hits: the dense states' filter, every pair tested (most are due in a bed, and the due
// travels would cost more than they save). The same differences, products and sums in the
// same order ((dx dx + dy dy) + dz dz) as touching_pairs, so the same pairs.
GRANSEG_KERNEL std::size_t touching_pairs_packed(std::size_t begin, std::size_t end,
                                                 const std::uint32_t* __restrict first,
                                                 const std::uint32_t* __restrict second,
                                                 const double* __restrict rows, double d02,
                                                 std::uint32_t* __restrict hits) {
  return compact_passing_dense(begin, end, [&](std::size_t k) {
    const Row4 d = *reinterpret_cast<const Row4*>(rows + 4 * std::size_t{first[k]}) -
                   *reinterpret_cast<const Row4*>(rows + 4 * std::size_t{second[k]});
    const Row4 q = d * d;
    return q[0] + q[1] + q[2] < d02;
  }, hits);
}

}  // namespace

void System::pack_positions(int b) {
  std::size_t lo, hi;
  block_of(p_.size(), b, blocks_, lo, hi);
  pack_rows(lo, hi, p_.x.data(), p_.y.data(), p_.z.data(), rows4());
}

// As the wall scan: filters compact the pairs that touch, then the contacts are evaluated in
// a loop without a data-dependent branch (in a dense bed about two thirds of the listed pairs
// touch, and a branch taken at random would flush the long sqrt/div chains of the contacts in
// flight). The gas's filter tests only the pairs that are due (due_pairs, touching_pairs):
// about one in five per step in the zero-g double cell, where the list, rebuilt every 40-60
// steps for its fastest particle, holds mostly slow pairs far from touching. The dense
// states' filter tests every pair (touching_pairs_packed). Both find exactly the pairs closer
// than 2R, in list order.
void System::scan_pairs(std::size_t begin, std::size_t end, std::uint32_t particle_end, bool packed, double travel,
                        BlockBuffers& out) {
  const double d0 = 2.0 * p_.radius;
  const std::uint32_t* __restrict first = list_.first().data();
  const std::uint32_t* __restrict second = list_.second().data();
  const double* __restrict x = p_.x.data();
  const double* __restrict y = p_.y.data();
  const double* __restrict z = p_.z.data();
  std::uint32_t* __restrict due_list = out.pair_due_list.data();
  std::uint32_t* __restrict hits = out.pair_hits.data();
  std::size_t nhits = 0;
  if (packed) {
    nhits = touching_pairs_packed(begin, end, first, second, rows4(), d0 * d0, hits);
  } else {
    // The mode holds for a list's lifetime (it depends on the number of pairs only), so the
    // due travels are never stale: they were all 0 when the list was built.
    const std::size_t ndue = due_pairs(begin, end, pair_due_.data(), travel, due_list);
    nhits = touching_pairs(ndue, due_list, first, second, x, y, z, d0, travel, pair_due_.data(), hits);
    for (std::size_t h = 0; h < nhits; ++h) hits[h] = due_list[hits[h]];  // positions -> pairs
  }
  // Spheres on opposite faces of a divider plate overlap each other when both press on it;
  // the plate is between them, so they do not touch. Tested on the touching pairs only.
  if (!plates_.empty()) {
    std::size_t kept = 0;
    for (std::size_t h = 0; h < nhits; ++h) {
      const std::uint32_t i = first[hits[h]], j = second[hits[h]];
      bool separated = false;
      for (const DividerPlate& d : plates_) separated = separated || d.separates(x[i], y[i], z[i], x[j], y[j], z[j]);
      hits[kept] = hits[h];
      kept += !separated;
    }
    nhits = kept;
  }
  ContactColumns& c = out.pairs;
  c.reserve_rows(nhits);
  c.size = nhits;
  pair_contact_kernel(nhits, hits, first, second, d0, 0.5 * dt_ / p_.mass, 0.5 * dt_ / p_.inertia, pair_law_, pair_arm_,
                      x, y, z,
                      p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(),
                      p_.fx_prev.data(), p_.fy_prev.data(), p_.fz_prev.data(), p_.tx_prev.data(), p_.ty_prev.data(),
                      p_.tz_prev.data(), c.i.data(), c.j.data(), c.fx.data(), c.fy.data(), c.fz.data(), c.tx.data(),
                      c.ty.data(), c.tz.data(), c.delta.data(), c.dissipation.data());
  // The contacts whose second particle a later block owns (only near the block's end: the
  // store is in cell order), branch-free.
  if (out.spill.size() < nhits) out.spill.resize(nhits);
  const std::uint32_t* __restrict cj = c.j.data();
  std::uint32_t* __restrict spill = out.spill.data();
  std::size_t nspill = 0;
  for (std::size_t h = 0; h < nhits; ++h) {
    spill[nspill] = static_cast<std::uint32_t>(h);
    nspill += cj[h] >= particle_end;
  }
  out.spill_count = nspill;
}


}  // namespace granseg
