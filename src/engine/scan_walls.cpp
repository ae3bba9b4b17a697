// The wall and divider-plate contacts of one block's share of the wall candidates.
#include "engine/system.hpp"

#include <algorithm>
#include <cmath>

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::compact_passing;
using engine_detail::compact_passing_dense;

namespace {

// The plane-wall contacts of the filtered entries hits (indices into entry): whether each
// touches (within R, and inside the wall's extent), and for those that do the force and
// torque, overlap, dissipated power and the wall's power on the particle. The wall's normal
// is +-e_axis and it moves along it at wall_v. Arithmetic term by term as evaluate() and the
// scalar path had it; the values of non-touching entries are discarded by the caller. Written
// for vectorization like pair_contact_kernel: GCC vectorizes it in the AVX2 and AVX-512 clones
// (with -fno-trapping-math), not in the baseline one.
GRANSEG_KERNEL void plane_contact_kernel(
    std::size_t nhits, const std::uint32_t* __restrict hits, const std::uint32_t* __restrict entry,
    const PlaneWallAt wall, double R, double hm, double hi, const Vec3 mg, const SpringDashpot law,
    const LeverArmRule lever, const double* __restrict pa, const double* __restrict pu,
    const double* __restrict pv, const double* __restrict vx, const double* __restrict vy,
    const double* __restrict vz, const double* __restrict wx, const double* __restrict wy,
    const double* __restrict wz, const double* __restrict fx, const double* __restrict fy,
    const double* __restrict fz, const double* __restrict tx, const double* __restrict ty,
    const double* __restrict tz, std::uint8_t* __restrict out_touching, double* __restrict out_fx,
    double* __restrict out_fy, double* __restrict out_fz, double* __restrict out_tx, double* __restrict out_ty,
    double* __restrict out_tz, double* __restrict out_delta, double* __restrict out_dissipation,
    double* __restrict out_wall_power) {
  const int axis = wall.axis;
  const double wall_v = wall.velocity;
  const double nx = axis == 0 ? wall.side : 0.0, ny = axis == 1 ? wall.side : 0.0, nz = axis == 2 ? wall.side : 0.0;
  const double vwx = axis == 0 ? wall_v : 0.0, vwy = axis == 1 ? wall_v : 0.0, vwz = axis == 2 ? wall_v : 0.0;
#pragma omp simd
  for (std::size_t h = 0; h < nhits; ++h) {
    const std::uint32_t i = entry[hits[h]];
    const double dist = wall.distance(pa[i]);
    out_touching[h] = wall.touches(pa[i], pu[i], pv[i], R);
    const double delta = R - dist;
    const double arm = lever.at(dist);
    const RelativeMotion now{vx[i] - vwx, vy[i] - vwy, vz[i] - vwz, arm * wx[i], arm * wy[i], arm * wz[i]};
    const RelativeMotion full{now.vx + hm * (mg.x + fx[i]), now.vy + hm * (mg.y + fy[i]),
                              now.vz + hm * (mg.z + fz[i]), now.sx + arm * hi * tx[i],
                              now.sy + arm * hi * ty[i], now.sz + arm * hi * tz[i]};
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
    // Work done by a moving wall: the force on the particle against the wall's velocity.
    out_wall_power[h] = (axis == 0 ? c.fx : (axis == 1 ? c.fy : c.fz)) * wall_v;
  }
}

}  // namespace

// Wall entries are scanned wall by wall in two passes: a tight filter keeps the entries whose
// particle is within R of the wall's plane or was touching it the step before (a release to
// record), and only those are evaluated in full (plane walls by a branch-free kernel). Almost every
// candidate is a miss. A wall's entries are in particle order, so the block's entries of
// each wall are one stretch of them.
void System::scan_walls(std::size_t particle_begin, std::size_t particle_end, BlockBuffers& out) const {
  const double R = p_.radius;
  const double t = time();
  const double* pos[3] = {p_.x.data(), p_.y.data(), p_.z.data()};
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  const Vec3 mg = p_.mass * gravity_;
  const std::uint32_t nplanes = static_cast<std::uint32_t>(walls_.size());
  const std::uint32_t nwalls = nplanes + static_cast<std::uint32_t>(plates_.size());
  const std::uint32_t* __restrict entry = wall_entry_particle_.data();
  const std::uint32_t* __restrict bits = wall_contact_bits_.data();
  std::uint32_t* __restrict hits = out.wall_hits.data();
  ContactColumns& w = out.walls;
  w.size = 0;
  out.wall_start.resize(nwalls + 1);
  const auto append = [&w](std::uint32_t i, double fx, double fy, double fz, double tx, double ty, double tz,
                           double delta, double dissipation, double wall_power) {
    const std::size_t r = w.size++;
    w.i[r] = i;
    w.fx[r] = fx; w.fy[r] = fy; w.fz[r] = fz;
    w.tx[r] = tx; w.ty[r] = ty; w.tz[r] = tz;
    w.delta[r] = delta;
    w.dissipation[r] = dissipation;
    w.wall_power[r] = wall_power;
  };
  for (std::uint32_t k = 0; k < nwalls; ++k) {
    out.wall_start[k] = w.size;
    const std::uint32_t* const first = entry + wall_entry_start_[k];
    const std::uint32_t* const last = entry + wall_entry_start_[k + 1];
    const std::size_t lo = static_cast<std::size_t>(std::lower_bound(first, last, particle_begin) - entry);
    const std::size_t hi_e = static_cast<std::size_t>(std::lower_bound(first, last, particle_end) - entry);
    if (lo >= hi_e) continue;
    const std::uint32_t bit = 1u << k;
    std::size_t nhits = 0;
    if (k < nplanes) {
      const PlaneWall& wall = walls_[k];
      const PlaneWallAt now = wall.at(t);
      const int a = wall.axis;
      const double* __restrict pa = pos[a];
      // Dense in a bed (the piston's candidates rest on it), no faster sparse in the gas.
      nhits = compact_passing_dense(lo, hi_e, [&](std::size_t e) {
        const std::uint32_t i = entry[e];
        return (now.distance(pa[i]) < R) | ((bits[i] & bit) != 0);
      }, hits);
      ContactColumns& c = out.wall_scratch;
      c.reserve_rows(nhits);
      if (out.touching.size() < nhits) out.touching.resize(nhits);
      w.reserve_rows(w.size + nhits);
      plane_contact_kernel(nhits, hits, entry, now, R, hm, hi, mg, wall_law_, wall_arm_, pos[a],
                           pos[wall.tangent_axis(0)], pos[wall.tangent_axis(1)], p_.vx.data(), p_.vy.data(),
                           p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx_prev.data(),
                           p_.fy_prev.data(), p_.fz_prev.data(), p_.tx_prev.data(), p_.ty_prev.data(),
                           p_.tz_prev.data(), out.touching.data(), c.fx.data(), c.fy.data(), c.fz.data(),
                           c.tx.data(), c.ty.data(), c.tz.data(), c.delta.data(), c.dissipation.data(),
                           c.wall_power.data());
      for (std::size_t h = 0; h < nhits; ++h) {
        const std::uint32_t i = entry[hits[h]];
        const bool was_touching = (bits[i] & bit) != 0;
        if (!out.touching[h]) {
          if (was_touching) out.releases.push_back({i, k});
          continue;
        }
        append(i, c.fx[h], c.fy[h], c.fz[h], c.tx[h], c.ty[h], c.tz[h], c.delta[h], c.dissipation[h],
               c.wall_power[h]);
        if (!was_touching) {
          double cp[3] = {pos[0][i], pos[1][i], pos[2][i]};
          cp[a] = now.plane;  // the contact point: the centre's projection on the wall
          out.onsets.push_back({i, k, cp[0], cp[1], cp[2]});
        }
      }
      continue;
    }
    // Divider plate: face, edge, corner or tunnel wall by one rule, the normal from the closest
    // solid point to the centre. Few particles touch a plate; these stay scalar.
    const DividerPlate& d = plates_[k - nplanes];
    const double reach = R + d.half_thickness;
    nhits = compact_passing(lo, hi_e, [&](std::size_t e) {
      const std::uint32_t i = entry[e];
      return (std::abs(pos[1][i] - d.y0) < reach) | ((bits[i] & bit) != 0);
    }, hits);
    w.reserve_rows(w.size + nhits);
    const std::uint32_t plate_bit = 1u << (k - nplanes);
    for (std::size_t h = 0; h < nhits; ++h) {
      const std::uint32_t i = entry[hits[h]];
      // Only a centre within R of the slab can have crossed its mid-plane in the last step.
      const bool upper = d.upper_side(pos[1][i]);
      if (upper != ((plate_side_bits_[i] & plate_bit) != 0))
        out.crossings.push_back({i, k - nplanes, upper, pos[0][i], pos[1][i], pos[2][i]});
      const bool was_touching = (bits[i] & bit) != 0;
      double cx, cz;
      const bool solid = d.closest_point(pos[0][i], pos[2][i], cx, cz);
      const double cy = d.closest_y(pos[1][i]);
      const double dx = pos[0][i] - cx, dy = pos[1][i] - cy, dz = pos[2][i] - cz;
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (!(solid && r2 < R * R && r2 > 0.0)) {
        if (was_touching) out.releases.push_back({i, k});
        continue;
      }
      const double dist = std::sqrt(r2);
      const double nx = dx / dist, ny = dy / dist, nz = dz / dist;
      const double delta = R - dist;
      const double arm = wall_arm_.at(dist);
      const RelativeMotion now{p_.vx[i], p_.vy[i], p_.vz[i], arm * p_.wx[i], arm * p_.wy[i], arm * p_.wz[i]};
      const RelativeMotion full{now.vx + hm * (mg.x + p_.fx_prev[i]), now.vy + hm * (mg.y + p_.fy_prev[i]),
                                now.vz + hm * (mg.z + p_.fz_prev[i]), now.sx + arm * hi * p_.tx_prev[i],
                                now.sy + arm * hi * p_.ty_prev[i], now.sz + arm * hi * p_.tz_prev[i]};
      const ContactForce c = evaluate(wall_law_, nx, ny, nz, delta, now, full);
      const Vec3 torque = contact_torque(arm, nx, ny, nz, c);
      append(i, c.fx, c.fy, c.fz, torque.x, torque.y, torque.z, delta, c.dissipation, 0.0);  // a plate does no work
      if (!was_touching) out.onsets.push_back({i, k, cx, cy, cz});
    }
  }
  out.wall_start[nwalls] = w.size;
}


}  // namespace granseg
