// The integrator's kick and drift (velocity Verlet, kick-drift-kick), with the sparse
// contact sums: particles with a contact are kicked from their lists, the rest densely.
#include "engine/system.hpp"

#include <cmath>

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;

namespace {

// The translation kick is split by where the contact sums are: the particles with a contact
// are kicked from their list (contact_kick) with a = hm (m g + F), all others here with
// a = hm m g, which is what a = hm (m g + 0) would be. Each particle so receives the same
// increments as one dense kick would give it, whichever path it takes.
//
// [v += a: the previous step's closing half kick, when still pending] v += a, for the
// particles not flagged in_contact (the others' kicks are already done); then x += dt v for
// all. Returns the largest |v|^2, for the displacement bound of System::step. Without gravity
// a is zero and v is only read. The two half kicks are two separate additions, so the result
// is bitwise the same as a separate kick first. GCC vectorizes a max reduction of doubles only
// when told it may (the omp simd reduction clause).
//
// With gravity the flags are first widened, a chunk at a time, into 64-bit lanes: a loop that
// mixes the byte flags with doubles is vectorized 16 bytes wide, in 128-bit registers spilled
// to the stack (the AVX-512F clone has no byte masks), and ran at about a third of the speed.
// The arithmetic per particle is the same, so the results are bitwise those of the mixed loop.
constexpr std::size_t kFlagChunk = 256;

template <bool kPendingKick, bool kGravity>
GRANSEG_KERNEL double kick_drift_kernel(std::size_t lo, std::size_t hi_end, double dt, double ax, double ay, double az,
                                        const std::uint8_t* __restrict in_contact, double* __restrict x,
                                        double* __restrict y, double* __restrict z, double* __restrict vx,
                                        double* __restrict vy, double* __restrict vz) {
  double max2 = 0.0;
  if constexpr (!kGravity) {
#pragma omp simd reduction(max : max2)
    for (std::size_t i = lo; i < hi_end; ++i) {
      const double ux = vx[i], uy = vy[i], uz = vz[i];
      x[i] += dt * ux;
      y[i] += dt * uy;
      z[i] += dt * uz;
      const double v2 = ux * ux + uy * uy + uz * uz;
      max2 = v2 > max2 ? v2 : max2;
    }
  } else {
    alignas(64) std::int64_t flag[kFlagChunk];
    for (std::size_t c = lo; c < hi_end; c += kFlagChunk) {
      const std::size_t n = hi_end - c < kFlagChunk ? hi_end - c : kFlagChunk;
      for (std::size_t k = 0; k < n; ++k) flag[k] = in_contact[c + k];
      double* __restrict xc = x + c;
      double* __restrict yc = y + c;
      double* __restrict zc = z + c;
      double* __restrict uxc = vx + c;
      double* __restrict uyc = vy + c;
      double* __restrict uzc = vz + c;
#pragma omp simd reduction(max : max2)
      for (std::size_t k = 0; k < n; ++k) {
        double ux = uxc[k], uy = uyc[k], uz = uzc[k];
        // Selects, not a branch around the stores: the loop vectorizes for AVX2 too.
        const bool kicked = flag[k] == 0;
        if constexpr (kPendingKick) {
          ux = kicked ? ux + ax : ux;
          uy = kicked ? uy + ay : uy;
          uz = kicked ? uz + az : uz;
        }
        ux = kicked ? ux + ax : ux;
        uy = kicked ? uy + ay : uy;
        uz = kicked ? uz + az : uz;
        uxc[k] = ux;
        uyc[k] = uy;
        uzc[k] = uz;
        xc[k] += dt * ux;
        yc[k] += dt * uy;
        zc[k] += dt * uz;
        const double v2 = ux * ux + uy * uy + uz * uz;
        max2 = v2 > max2 ? v2 : max2;
      }
    }
  }
  return max2;
}

// The largest squared displacement from the reference positions (x0, y0, z0).
GRANSEG_KERNEL double displacement_kernel(std::size_t lo, std::size_t hi_end, const double* __restrict x,
                                          const double* __restrict y, const double* __restrict z,
                                          const double* __restrict x0, const double* __restrict y0,
                                          const double* __restrict z0) {
  double max2 = 0.0;
#pragma omp simd reduction(max : max2)
  for (std::size_t i = lo; i < hi_end; ++i) {
    const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    max2 = d2 > max2 ? d2 : max2;
  }
  return max2;
}

// v += a for the particles not flagged in_contact (the gravity kick of kick_drift_kernel).
GRANSEG_KERNEL void gravity_kick_kernel(std::size_t lo, std::size_t hi_end, double ax, double ay, double az,
                                        const std::uint8_t* __restrict in_contact, double* __restrict vx,
                                        double* __restrict vy, double* __restrict vz) {
  for (std::size_t i = lo; i < hi_end; ++i) {
    const bool kicked = in_contact[i] == 0;
    vx[i] = kicked ? vx[i] + ax : vx[i];
    vy[i] = kicked ? vy[i] + ay : vy[i];
    vz[i] = kicked ? vz[i] + az : vz[i];
  }
}

// For the listed particles (those with a contact): `times` half kicks v += hm (m g + F) and
// w += hi T. Pointer parameters (restrict) rather than the store: through a reference GCC
// reloads every array's address after each store, as a store might have changed it.
void contact_kick(const std::uint32_t* __restrict list, std::size_t count, int times, double hm, double hi,
                  const Vec3& mg, double* __restrict vx, double* __restrict vy, double* __restrict vz,
                  double* __restrict wx, double* __restrict wy, double* __restrict wz, const double* __restrict fx,
                  const double* __restrict fy, const double* __restrict fz, const double* __restrict tx,
                  const double* __restrict ty, const double* __restrict tz) {
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t i = list[k];
    const double ax = hm * (mg.x + fx[i]), ay = hm * (mg.y + fy[i]), az = hm * (mg.z + fz[i]);
    const double bx = hi * tx[i], by = hi * ty[i], bz = hi * tz[i];
    for (int n = 0; n < times; ++n) {
      vx[i] += ax; vy[i] += ay; vz[i] += az;
      wx[i] += bx; wy[i] += by; wz[i] += bz;
    }
  }
}

void contact_kick(const std::uint32_t* list, std::size_t count, int times, double hm, double hi, const Vec3& mg,
                  ParticleStore& p, const std::vector<double>& fx, const std::vector<double>& fy,
                  const std::vector<double>& fz, const std::vector<double>& tx, const std::vector<double>& ty,
                  const std::vector<double>& tz) {
  contact_kick(list, count, times, hm, hi, mg, p.vx.data(), p.vy.data(), p.vz.data(), p.wx.data(), p.wy.data(),
               p.wz.data(), fx.data(), fy.data(), fz.data(), tx.data(), ty.data(), tz.data());
}

// Clears the listed particles' contact sums and flags.
void clear_sums(const std::uint32_t* __restrict list, std::size_t count, double* __restrict fx,
                double* __restrict fy, double* __restrict fz, double* __restrict tx, double* __restrict ty,
                double* __restrict tz, std::uint8_t* __restrict flag) {
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t i = list[k];
    fx[i] = 0.0; fy[i] = 0.0; fz[i] = 0.0;
    tx[i] = 0.0; ty[i] = 0.0; tz[i] = 0.0;
    flag[i] = 0;
  }
}

}  // namespace

double System::kick_drift(int b, bool pending) {
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  const Vec3 mg = p_.mass * gravity_;
  std::size_t lo, hi_end;
  block_of(p_.size(), b, blocks_, lo, hi_end);
  // Kicks first (the drift moves with the kicked velocities): the particles with a contact
  // from their list, with their torques (rotation moves nothing, and torques are sparse).
  BlockBuffers& buf = scan_[static_cast<std::size_t>(b)];
  contact_kick(buf.touched_prev.data(), buf.touched_prev_count, pending ? 2 : 1, hm, hi, mg, p_, p_.fx_prev,
               p_.fy_prev, p_.fz_prev, p_.tx_prev, p_.ty_prev, p_.tz_prev);
  const bool gravity = mg.x != 0.0 || mg.y != 0.0 || mg.z != 0.0;
  auto* kernel = pending ? (gravity ? &kick_drift_kernel<true, true> : &kick_drift_kernel<true, false>)
                         : (gravity ? &kick_drift_kernel<false, true> : &kick_drift_kernel<false, false>);
  const double max_v2 = kernel(lo, hi_end, dt_, hm * mg.x, hm * mg.y, hm * mg.z, in_contact_prev_.data(),
                               p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data());
  // The sums of the evaluation before are cleared where they are nonzero, for the next one.
  clear_sums(buf.touched.data(), buf.touched_count, p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(),
             p_.ty.data(), p_.tz.data(), in_contact_.data());
  buf.touched_count = 0;
  return max_v2;
}

double System::largest_displacement2(int b) const {
  std::size_t lo, hi_end;
  block_of(p_.size(), b, blocks_, lo, hi_end);
  const auto& ref = list_.reference_positions();
  return displacement_kernel(lo, hi_end, p_.x.data(), p_.y.data(), p_.z.data(), ref[0].data(), ref[1].data(),
                             ref[2].data());
}

void System::kick(ParticleStore& p) const {
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  const Vec3 mg = p_.mass * gravity_;
  for (const BlockBuffers& buf : scan_)
    contact_kick(buf.touched.data(), buf.touched_count, 1, hm, hi, mg, p, p_.fx, p_.fy, p_.fz, p_.tx, p_.ty, p_.tz);
  if (mg.x != 0.0 || mg.y != 0.0 || mg.z != 0.0)
    gravity_kick_kernel(0, p.size(), hm * mg.x, hm * mg.y, hm * mg.z, in_contact_.data(), p.vx.data(), p.vy.data(),
                        p.vz.data());
}


}  // namespace granseg
