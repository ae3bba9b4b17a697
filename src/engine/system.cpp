#include "engine/system.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace granseg {

namespace {

// The block [lo, hi) of `count` items that block b of nb takes: contiguous, in order.
void block_of(std::size_t count, int b, int nb, std::size_t& lo, std::size_t& hi) {
  lo = count * static_cast<std::size_t>(b) / static_cast<std::size_t>(nb);
  hi = count * static_cast<std::size_t>(b + 1) / static_cast<std::size_t>(nb);
}

}  // namespace

System::System(SystemSetup s)
    : p_(std::move(s.particles)),
      walls_(std::move(s.walls)),
      plates_(std::move(s.plates)),
      pair_law_(SpringDashpot::from(s.pair_material, 0.5 * p_.mass)),
      wall_law_(SpringDashpot::from(s.wall_material, p_.mass)),
      pair_arm_(LeverArmRule::pair(s.lever_arm, p_.radius)),
      wall_arm_(LeverArmRule::wall(s.lever_arm, p_.radius)),
      gravity_(s.gravity),
      dt_(s.dt),
      list_(2.0 * p_.radius, s.skin, s.domain) {
  if (walls_.size() + plates_.size() > kMaxWalls) throw std::invalid_argument("System: more than 32 walls");
  if (!(dt_ > 0.0)) throw std::invalid_argument("System: dt must be > 0");
  threads_ = std::max(1, s.threads);
  blocks_ = threads_;
  scan_.resize(static_cast<std::size_t>(blocks_));
  block_max_.resize(static_cast<std::size_t>(blocks_));
  block_disp_.resize(static_cast<std::size_t>(blocks_));
  // Room for every particle of a block: the apply loop appends without a capacity check.
  for (BlockBuffers& b : scan_) {
    b.touched.resize(p_.size() + 1);
    b.touched_prev.resize(p_.size() + 1);
  }
  refresh();
}

void System::refresh() {
  // Nothing stale survives a change of the particle state made from outside: both force
  // buffers and all contact flags start cleared.
  wall_contact_bits_.assign(p_.size(), 0u);
  p_.for_each_force_array([](std::vector<double>& v) { std::fill(v.begin(), v.end(), 0.0); });
  in_contact_.assign(p_.size(), 0);
  in_contact_prev_.assign(p_.size(), 0);
  plate_side_bits_.assign(p_.size(), 0u);
  for (std::size_t k = 0; k < plates_.size(); ++k)
    for (std::size_t i = 0; i < p_.size(); ++i)
      if (plates_[k].upper_side(p_.y[i])) plate_side_bits_[i] |= 1u << k;
  rebuild_lists();
  compute_forces();
  onsets_.clear();  // contacts present in the initial state are not collisions of the run
  crossings_.clear();
}

std::uint32_t System::wall_index(const std::string& name) const {
  for (std::size_t k = 0; k < walls_.size(); ++k)
    if (walls_[k].name == name) return static_cast<std::uint32_t>(k);
  throw std::out_of_range("System: no wall called '" + name + "'");
}

std::uint32_t System::plate_index(const std::string& name) const {
  for (std::size_t k = 0; k < plates_.size(); ++k)
    if (plates_[k].name == name) return static_cast<std::uint32_t>(k);
  throw std::out_of_range("System: no divider plate called '" + name + "'");
}

void System::checkpoint(StateArchive& a) {
  const auto n = static_cast<std::uint64_t>(p_.size());
  a.expect("system.particles", n);
  a.expect("system.dt", dt_);
  a.expect("system.radius", p_.radius);
  a.expect("system.mass", p_.mass);
  a.expect("system.walls", static_cast<std::uint64_t>(walls_.size() + plates_.size()));
  a.field("system.step", step_);
  std::uint8_t kick = kick_pending_ ? 1 : 0;
  a.field("system.kick_pending", kick);
  if (a.reading()) {
    if (kick > 1) throw CheckpointError("checkpoint: system.kick_pending is neither 0 nor 1");
    kick_pending_ = kick == 1;
  }
  p_.for_each_array([&](const char* name, std::vector<double>& v) { a.field(std::string("particles.") + name, v); });
  a.field("particles.id", p_.id);
  list_.checkpoint(a);
  a.field("walls.entry_start", wall_entry_start_);
  a.field("walls.entry_particle", wall_entry_particle_);
  a.field("walls.contact_bits", wall_contact_bits_);
  a.field("plates.side_bits", plate_side_bits_);
  a.field("contacts.in_contact", in_contact_);
  a.field("contacts.in_contact_prev", in_contact_prev_);
  a.field("ledger", ledger_);
  a.field("ledger.last_dissipation_rate", last_dissipation_rate_);
  a.field("ledger.last_wall_power", last_wall_power_);
  if (a.reading()) {
    // Every index must be in range and every array the right length: a checkpoint is input.
    bool sizes_ok = p_.id.size() == n && wall_contact_bits_.size() == n && plate_side_bits_.size() == n &&
                    in_contact_.size() == n &&
                    in_contact_prev_.size() == n;
    p_.for_each_array([&](const char*, std::vector<double>& v) { sizes_ok = sizes_ok && v.size() == n; });
    for (const auto& r : list_.reference_positions()) sizes_ok = sizes_ok && r.size() == n;
    if (!sizes_ok) throw CheckpointError("checkpoint: particle arrays of inconsistent length");
    const auto below = [](const std::vector<std::uint32_t>& v, std::uint64_t limit) {
      return std::all_of(v.begin(), v.end(), [&](std::uint32_t k) { return k < limit; });
    };
    const std::uint64_t nwalls = walls_.size() + plates_.size();
    if (!below(list_.first(), n) || !below(list_.second(), n) || !below(wall_entry_particle_, n) || !below(p_.id, n)) {
      throw CheckpointError("checkpoint: a particle or wall index out of range");
    }
    // One run of wall entries per wall, in order, covering the entry list.
    if (wall_entry_start_.size() != nwalls + 1 || wall_entry_start_.front() != 0 ||
        wall_entry_start_.back() != wall_entry_particle_.size() ||
        !std::is_sorted(wall_entry_start_.begin(), wall_entry_start_.end())) {
      throw CheckpointError("checkpoint: wall entry runs inconsistent with the entry list");
    }
    size_scan_scratch();
    const std::uint32_t wall_mask = nwalls >= 32 ? 0xffffffffu : ((1u << nwalls) - 1u);
    if (!std::all_of(wall_contact_bits_.begin(), wall_contact_bits_.end(),
                     [&](std::uint32_t b) { return (b & ~wall_mask) == 0; })) {
      throw CheckpointError("checkpoint: contact flags for walls that do not exist");
    }
    const auto is_flag = [](const std::vector<std::uint8_t>& v) {
      return std::all_of(v.begin(), v.end(), [](std::uint8_t f) { return f <= 1; });
    };
    if (!is_flag(in_contact_) || !is_flag(in_contact_prev_)) throw CheckpointError("checkpoint: contact flags not 0 or 1");
    touched_lists_from_flags();
    displacement_bound_ = std::numeric_limits<double>::infinity();  // not saved: the next step measures
    const std::uint32_t plate_mask = plates_.size() >= 32 ? 0xffffffffu : ((1u << plates_.size()) - 1u);
    if (!std::all_of(plate_side_bits_.begin(), plate_side_bits_.end(),
                     [&](std::uint32_t b) { return (b & ~plate_mask) == 0; })) {
      throw CheckpointError("checkpoint: side flags for plates that do not exist");
    }
    onsets_.clear();  // the onsets and crossings of the saved step were seen by the observers before the save
    crossings_.clear();
  }
}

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

void System::sort_by_cell() {
  list_.cell_order(p_, order_);
  const std::size_t n = p_.size();
  auto gather = [&](auto& v, auto& scratch) {  // v[k] = v[order_[k]], through a reused buffer
    scratch.resize(n);
    for (std::size_t k = 0; k < n; ++k) scratch[k] = v[order_[k]];
    std::swap(v, scratch);
  };
  p_.for_each_array([&](const char*, std::vector<double>& v) { gather(v, sort_scratch_); });
  gather(p_.id, sort_scratch_u32_);
  gather(wall_contact_bits_, sort_scratch_u32_);
  gather(plate_side_bits_, sort_scratch_u32_);
  gather(in_contact_, sort_scratch_u8_);
  gather(in_contact_prev_, sort_scratch_u8_);
  touched_lists_from_flags();
}

// The filters of the scans write a slot for every entry they look at.
void System::size_scan_scratch() {
  for (BlockBuffers& b : scan_) {
    b.wall_hits.resize(wall_entry_particle_.size());
    b.pair_hits.resize(list_.pairs());
  }
}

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
  // wall; a contact flag survives only for a particle that is still a candidate of its wall.
  wall_contact_bits_scratch_.assign(n, 0u);
  wall_entry_particle_.clear();
  auto add = [&](std::size_t wall, std::size_t i) {
    wall_entry_particle_.push_back(static_cast<std::uint32_t>(i));
    wall_contact_bits_scratch_[i] |= wall_contact_bits_[i] & (1u << wall);
  };
  const double* pos[3] = {p_.x.data(), p_.y.data(), p_.z.data()};
  wall_entry_start_.assign(1, 0u);
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    const PlaneWall& w = walls_[k];
    const PlaneWallAt swept = w.swept(reach);
    const double *a = pos[w.axis], *u = pos[w.tangent_axis(0)], *v = pos[w.tangent_axis(1)];
    for (std::size_t i = 0; i < n; ++i)
      if (swept.distance(a[i]) < reach && swept.covers(u[i], v[i])) add(k, i);
    wall_entry_start_.push_back(static_cast<std::uint32_t>(wall_entry_particle_.size()));
  }
  for (std::size_t k = 0; k < plates_.size(); ++k) {
    const DividerPlate& d = plates_[k];
    for (std::size_t i = 0; i < n; ++i)
      if (d.within(p_.x[i], p_.y[i], p_.z[i], reach)) add(walls_.size() + k, i);
    wall_entry_start_.push_back(static_cast<std::uint32_t>(wall_entry_particle_.size()));
  }
  std::swap(wall_contact_bits_, wall_contact_bits_scratch_);
  size_scan_scratch();
}

namespace {

// The drift streams positions, velocities and the reference positions of the list; with
// baseline SSE2 (two doubles per operation) such loops are bound by
// instruction throughput: clones for wider vectors, picked at load time for the CPU at hand,
// make them faster without tying the binary to one ISA. No contraction into FMAs
// (-ffp-contract=off), so every clone computes bitwise the same numbers.
#if defined(GRANSEG_KERNEL_CLONES) && !defined(__SANITIZE_ADDRESS__)
#define GRANSEG_KERNEL __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define GRANSEG_KERNEL
#endif

// Kernels over the particle arrays. The pointers are restrict-qualified parameters because
// GCC honours restrict there (not on local variables): without it the streams defeat its
// alias checks and the loops stay scalar.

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
template <bool kPendingKick, bool kGravity>
GRANSEG_KERNEL double kick_drift_kernel(std::size_t lo, std::size_t hi_end, double dt, double ax, double ay, double az,
                                        const std::uint8_t* __restrict in_contact, double* __restrict x,
                                        double* __restrict y, double* __restrict z, double* __restrict vx,
                                        double* __restrict vy, double* __restrict vz) {
  double max2 = 0.0;
#pragma omp simd reduction(max : max2)
  for (std::size_t i = lo; i < hi_end; ++i) {
    if constexpr (kGravity) {
      if (!in_contact[i]) {
        if constexpr (kPendingKick) {
          vx[i] += ax;
          vy[i] += ay;
          vz[i] += az;
        }
        vx[i] += ax;
        vy[i] += ay;
        vz[i] += az;
      }
    }
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    z[i] += dt * vz[i];
    const double v2 = vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
    max2 = v2 > max2 ? v2 : max2;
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
    if (!in_contact[i]) {
      vx[i] += ax;
      vy[i] += ay;
      vz[i] += az;
    }
  }
}

// For the listed particles (those with a contact): `times` half kicks v += hm (m g + F) and
// w += hi T.
void contact_kick(const std::uint32_t* list, std::size_t count, int times, double hm, double hi, const Vec3& mg,
                  ParticleStore& p, const std::vector<double>& fx, const std::vector<double>& fy,
                  const std::vector<double>& fz, const std::vector<double>& tx, const std::vector<double>& ty,
                  const std::vector<double>& tz) {
  for (std::size_t k = 0; k < count; ++k) {
    const std::uint32_t i = list[k];
    const double ax = hm * (mg.x + fx[i]), ay = hm * (mg.y + fy[i]), az = hm * (mg.z + fz[i]);
    const double bx = hi * tx[i], by = hi * ty[i], bz = hi * tz[i];
    for (int n = 0; n < times; ++n) {
      p.vx[i] += ax; p.vy[i] += ay; p.vz[i] += az;
      p.wx[i] += bx; p.wy[i] += by; p.wz[i] += bz;
    }
  }
}

// The pair contacts listed in hits (indices into the pair list, all touching): force and
// torque on i, overlap and dissipated power, into the arrays out_*. No branch depends on the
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
    const double* __restrict ty, const double* __restrict tz, double* __restrict out_fx, double* __restrict out_fy,
    double* __restrict out_fz, double* __restrict out_tx, double* __restrict out_ty, double* __restrict out_tz,
    double* __restrict out_delta, double* __restrict out_dissipation) {
#pragma omp simd
  for (std::size_t h = 0; h < nhits; ++h) {
    const std::uint32_t i = first[hits[h]], j = second[hits[h]];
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

// The plane-wall contacts of the filtered entries hits (indices into entry): whether each
// touches (within R, and inside the wall's extent), and for those that do the force and
// torque, overlap, dissipated power and the wall's power on the particle. The wall's normal
// is +-e_axis and it moves along it at wall_v. Arithmetic term by term as evaluate() and the
// scalar path had it; the values of non-touching entries are discarded by the caller. Written
// for vectorization like pair_contact_kernel, but GCC 12 keeps this loop scalar in every clone
// ("control flow in loop"); the branch-free loop is still faster than the branchy one was.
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

// Run body(t, nt) on `threads` OpenMP threads, or directly when there is one. Calling the
// kernels from inside the region, rather than putting `omp for` on their loops, keeps their
// restrict-qualified parameters (an outlined omp-for body loses them, and its vectorization).
template <class Body>
void on_threads(int threads, Body&& body) {
  if (threads <= 1) {
    body(0, 1);
    return;
  }
#pragma omp parallel num_threads(threads)
  {
#ifdef _OPENMP
    body(omp_get_thread_num(), omp_get_num_threads());
#else
    body(0, 1);
#endif
  }
}

}  // namespace

// One step in one parallel region (a region costs about 1 us to open, a barrier 0.3 us). Each
// block of particles, spatially compact since the store is in cell order, is written by one
// thread only: it drifts them, scans the block's share of the pair and wall lists, and after a
// barrier adds every recorded contact force to the particles of the block, in record order.
// Every particle therefore receives the same additions in the same order for any thread
// count, and no cache line of particle data travels between cores but at block boundaries.
void System::step() {
  // The forces just computed become *_prev (the drift kicks with them, the ledger's velocity
  // estimate uses them); the arrays of the evaluation before receive the new sums.
  swap_force_arrays();
  const bool pending = kick_pending_;
  kick_pending_ = false;
  ++step_;  // the forces are evaluated at the new time (moving walls)
  on_threads(threads_, [&](int t, int nt) {
    const double bound = displacement_bound_;  // read by all before thread 0 updates it
    for (int b = t; b < blocks_; b += nt) block_max_[static_cast<std::size_t>(b)] = kick_drift(b, pending);
#pragma omp barrier
    // The neighbour list stays valid while no particle has moved more than skin/2 since it was
    // built. Measuring that needs the reference positions, three more streams than the drift;
    // instead the drift returns the largest speed, and dt vmax summed over steps bounds every
    // displacement. Only when the bound passes skin/2 are the displacements measured (and the
    // bound reset to the measurement): the rebuilds happen at exactly the steps a measurement
    // every step would choose. The margin covers the rounding of x += dt v (below 1e-17 m per
    // step for positions under 1 m) with room to spare. Every thread decides the same.
    const double vmax = std::sqrt(*std::max_element(block_max_.begin(), block_max_.end()));
    double next_bound = bound + dt_ * vmax * (1.0 + 1e-12) + 1e-14;
    bool rebuild = false;
    if (next_bound > 0.5 * list_.skin()) {
      for (int b = t; b < blocks_; b += nt) block_disp_[static_cast<std::size_t>(b)] = largest_displacement2(b);
#pragma omp barrier
      const double max2 = *std::max_element(block_disp_.begin(), block_disp_.end());
      rebuild = list_.needs_rebuild(max2);
      next_bound = rebuild ? 0.0 : std::sqrt(max2) * (1.0 + 1e-12) + 1e-14;
    }
    if (t == 0) displacement_bound_ = next_bound;
    if (rebuild) {
      if (t == 0) rebuild_lists();
#pragma omp barrier
    }
    for (int b = t; b < blocks_; b += nt) scan_contacts(b);
#pragma omp barrier
    for (int b = t; b < blocks_; b += nt) apply_contacts(b);
    if (t == 0) keep_contact_books();  // no particle arrays: may overlap the other threads' apply
  });
  // The closing half kick v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m is left pending: the next
  // step's drift loop does it (one pass over memory instead of two); snapshot() applies it to
  // a copy, edit_particles() to the store. Same arithmetic either way.
  kick_pending_ = true;
#ifdef GRANSEG_CHECK_INVARIANTS
  check_invariants();
#endif
}

void System::check_invariants() const {
  const std::size_t n = p_.size();
  const auto fail = [&](const std::string& what) {
    throw std::logic_error("System invariant broken at step " + std::to_string(step_) + ": " + what);
  };
  const auto check_lists = [&](const std::vector<std::uint8_t>& flags, bool prev, const char* which) {
    if (flags.size() != n) fail(std::string(which) + " flags of the wrong length");
    std::vector<std::uint8_t> listed(n, 0);
    for (int b = 0; b < blocks_; ++b) {
      std::size_t lo, hi;
      block_of(n, b, blocks_, lo, hi);
      const BlockBuffers& buf = scan_[static_cast<std::size_t>(b)];
      const std::size_t count = prev ? buf.touched_prev_count : buf.touched_count;
      const std::vector<std::uint32_t>& list = prev ? buf.touched_prev : buf.touched;
      for (std::size_t k = 0; k < count; ++k) {
        const std::uint32_t i = list[k];
        if (i < lo || i >= hi)
          fail(std::string(which) + " list of block " + std::to_string(b) + " holds particle " + std::to_string(i) +
               " of another block");
        if (listed[i]++) fail(std::string(which) + " list holds particle " + std::to_string(i) + " twice");
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (flags[i] > 1) fail(std::string(which) + " flag of particle " + std::to_string(i) + " is neither 0 nor 1");
      if (flags[i] != listed[i])
        fail(std::string(which) + " flag of particle " + std::to_string(i) + " is " + std::to_string(flags[i]) +
             " but the particle is " + (listed[i] ? "" : "not ") + "in its block's list");
    }
  };
  check_lists(in_contact_, false, "contact");
  check_lists(in_contact_prev_, true, "previous contact");
  const auto check_sparse = [&](const std::vector<std::uint8_t>& flags,
                                std::initializer_list<const std::vector<double>*> sums, const char* which) {
    for (const std::vector<double>* a : sums)
      for (std::size_t i = 0; i < n; ++i)
        if (!flags[i] && (*a)[i] != 0.0)
          fail(std::string(which) + " force or torque sum of particle " + std::to_string(i) +
               " is nonzero without a contact");
  };
  check_sparse(in_contact_, {&p_.fx, &p_.fy, &p_.fz, &p_.tx, &p_.ty, &p_.tz}, "current");
  check_sparse(in_contact_prev_, {&p_.fx_prev, &p_.fy_prev, &p_.fz_prev, &p_.tx_prev, &p_.ty_prev, &p_.tz_prev},
               "previous");
  for (std::size_t k = 0; k < plates_.size(); ++k)
    for (std::size_t i = 0; i < n; ++i)
      if (plates_[k].upper_side(p_.y[i]) != (((plate_side_bits_[i] >> k) & 1u) != 0))
        fail("the side flag of particle " + std::to_string(i) + " for plate '" + plates_[k].name +
             "' disagrees with its centre");
  const auto& ref = list_.reference_positions();
  const double half_skin2 = 0.25 * list_.skin() * list_.skin();
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = p_.x[i] - ref[0][i], dy = p_.y[i] - ref[1][i], dz = p_.z[i] - ref[2][i];
    if (dx * dx + dy * dy + dz * dz > half_skin2)
      fail("particle " + std::to_string(i) + " moved more than skin/2 since the neighbour list was built");
  }
}

void System::swap_force_arrays() {
  std::swap(p_.fx, p_.fx_prev); std::swap(p_.fy, p_.fy_prev); std::swap(p_.fz, p_.fz_prev);
  std::swap(p_.tx, p_.tx_prev); std::swap(p_.ty, p_.ty_prev); std::swap(p_.tz, p_.tz_prev);
  std::swap(in_contact_, in_contact_prev_);
  for (BlockBuffers& b : scan_) {
    std::swap(b.touched, b.touched_prev);
    std::swap(b.touched_count, b.touched_prev_count);
  }
}

ParticleStore System::snapshot() const {
  ParticleStore copy = p_;
  if (kick_pending_) kick(copy);
  return copy;
}

ParticleStore& System::edit_particles() {
  if (kick_pending_) kick(p_);
  kick_pending_ = false;
  return p_;
}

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
  for (std::size_t k = 0; k < buf.touched_count; ++k) {
    const std::uint32_t i = buf.touched[k];
    p_.fx[i] = p_.fy[i] = p_.fz[i] = 0.0;
    p_.tx[i] = p_.ty[i] = p_.tz[i] = 0.0;
    in_contact_[i] = 0;
  }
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

void System::advance(std::uint64_t nsteps, std::span<Observer* const> observers) {
  for (std::uint64_t s = 0; s < nsteps; ++s) {
    step();
    for (Observer* o : observers) o->after_step(*this);
  }
}

void System::compute_forces() {
  for (int b = 0; b < blocks_; ++b) scan_contacts(b);
  for (int b = 0; b < blocks_; ++b) apply_contacts(b);
  keep_contact_books();
}

// Read-only on the shared state: the contacts of share b of the pair and wall lists.
void System::scan_contacts(int b) {
  BlockBuffers& out = scan_[static_cast<std::size_t>(b)];
  out.forces.clear();
  out.books.clear();
  out.onsets.clear();
  out.releases.clear();
  out.crossings.clear();
  std::size_t lo, hi;
  block_of(list_.pairs(), b, blocks_, lo, hi);
  scan_pairs(lo, hi, out);
  out.pair_records = out.forces.size();
  block_of(wall_entry_particle_.size(), b, blocks_, lo, hi);
  scan_walls(lo, hi, out);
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

// The energy ledger, wall contact flags and onsets; reads no particle arrays.
void System::keep_contact_books() {
  onsets_.clear();
  crossings_.clear();
  double elastic = 0.0, max_overlap = 0.0, dissipation = 0.0, wall_power = 0.0;
  std::uint64_t contacts = 0;
  // Sums in the order of the full walk (pairs of every block, then walls), as apply_contacts.
  for (const bool walls : {false, true}) {
    for (const BlockBuffers& buf : scan_) {
      const std::size_t from = walls ? buf.pair_records : 0, to = walls ? buf.books.size() : buf.pair_records;
      for (std::size_t r = from; r < to; ++r) {
        const ContactBookRecord& c = buf.books[r];
        elastic += c.elastic;
        max_overlap = std::max(max_overlap, c.delta);
        dissipation += c.dissipation;
        wall_power += c.wall_power;
      }
    }
  }
  for (const BlockBuffers& buf : scan_) {
    contacts += buf.books.size();
    for (const WallContactOnset& o : buf.onsets) note_wall_contact(o);
    for (const ContactRelease& r : buf.releases) wall_contact_bits_[r.i] &= ~(1u << r.wall);
    for (PlateCrossing c : buf.crossings) {
      const std::uint32_t i = c.id;
      plate_side_bits_[i] ^= 1u << c.plate;
      c.id = p_.id[i];
      crossings_.push_back(c);
    }
  }
  // Trapezoidal integration of the power terms over the step that led here.
  if (step_ > 0) {
    ledger_.dissipated += 0.5 * dt_ * (last_dissipation_rate_ + dissipation);
    ledger_.work_by_walls += 0.5 * dt_ * (last_wall_power_ + wall_power);
  }
  last_dissipation_rate_ = dissipation;
  last_wall_power_ = wall_power;
  ledger_.elastic = elastic;
  ledger_.max_overlap = max_overlap;
  ledger_.contacts = contacts;
}

void System::record_contact(BlockBuffers& out, std::uint32_t i, std::uint32_t j, const Vec3& force,
                            const Vec3& torque, double delta, double dissipation, double k, double wall_power) {
  out.forces.push_back({i, j, force.x, force.y, force.z, torque.x, torque.y, torque.z});
  out.books.push_back({0.5 * k * delta * delta, delta, dissipation, wall_power});
}

// Two passes, as the wall scan: a branch-free filter compacts the pairs that touch, then the
// contacts are evaluated in a loop without a data-dependent branch. In a dense bed about two
// thirds of the listed pairs touch, and a branch taken at random would flush the long
// sqrt/div chains of the contacts in flight.
void System::scan_pairs(std::size_t begin, std::size_t end, BlockBuffers& out) const {
  const double d0 = 2.0 * p_.radius, d02 = d0 * d0;
  const std::uint32_t* __restrict first = list_.first().data();
  const std::uint32_t* __restrict second = list_.second().data();
  const double* __restrict x = p_.x.data();
  const double* __restrict y = p_.y.data();
  const double* __restrict z = p_.z.data();
  std::uint32_t* __restrict hits = out.pair_hits.data();
  std::size_t nhits = 0;
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = first[k], j = second[k];
    const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
    hits[nhits] = static_cast<std::uint32_t>(k);
    nhits += dx * dx + dy * dy + dz * dz < d02;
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
  ContactScratch& c = out.contact_scratch;
  c.resize(nhits);
  pair_contact_kernel(nhits, hits, first, second, d0, 0.5 * dt_ / p_.mass, 0.5 * dt_ / p_.inertia, pair_law_, pair_arm_,
                      x, y, z,
                      p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(),
                      p_.fx_prev.data(), p_.fy_prev.data(), p_.fz_prev.data(), p_.tx_prev.data(), p_.ty_prev.data(),
                      p_.tz_prev.data(), c.fx.data(), c.fy.data(), c.fz.data(), c.tx.data(), c.ty.data(), c.tz.data(),
                      c.delta.data(), c.dissipation.data());
  for (std::size_t h = 0; h < nhits; ++h)
    record_contact(out, first[hits[h]], second[hits[h]], {c.fx[h], c.fy[h], c.fz[h]}, {c.tx[h], c.ty[h], c.tz[h]},
                   c.delta[h], c.dissipation[h], pair_law_.k, 0.0);
}

// Wall entries are scanned wall by wall in two passes: a tight filter keeps the entries whose
// particle is within R of the wall's plane or was touching it the step before (a release to
// record), and only those are evaluated in full (plane walls by a branch-free kernel). Almost every
// candidate is a miss.
void System::scan_walls(std::size_t begin, std::size_t end, BlockBuffers& out) const {
  const double R = p_.radius;
  const double t = time();
  const double* pos[3] = {p_.x.data(), p_.y.data(), p_.z.data()};
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  const Vec3 mg = p_.mass * gravity_;
  const std::uint32_t nplanes = static_cast<std::uint32_t>(walls_.size());
  const std::uint32_t* __restrict entry = wall_entry_particle_.data();
  const std::uint32_t* __restrict bits = wall_contact_bits_.data();
  std::uint32_t* __restrict hits = out.wall_hits.data();
  for (std::uint32_t k = 0; k < nplanes + plates_.size(); ++k) {
    const std::size_t lo = std::max(begin, std::size_t{wall_entry_start_[k]});
    const std::size_t hi_e = std::min(end, std::size_t{wall_entry_start_[k + 1]});
    if (lo >= hi_e) continue;
    const std::uint32_t bit = 1u << k;
    std::size_t nhits = 0;
    if (k < nplanes) {
      const PlaneWall& w = walls_[k];
      const PlaneWallAt now = w.at(t);
      const int a = w.axis;
      const double* __restrict pa = pos[a];
      for (std::size_t e = lo; e < hi_e; ++e) {
        const std::uint32_t i = entry[e];
        hits[nhits] = static_cast<std::uint32_t>(e);
        nhits += (now.distance(pa[i]) < R) | ((bits[i] & bit) != 0);
      }
      ContactScratch& c = out.contact_scratch;
      c.resize(nhits);
      plane_contact_kernel(nhits, hits, entry, now, R, hm, hi, mg, wall_law_, wall_arm_, pos[a], pos[w.tangent_axis(0)], pos[w.tangent_axis(1)], p_.vx.data(),
                           p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx_prev.data(),
                           p_.fy_prev.data(), p_.fz_prev.data(), p_.tx_prev.data(), p_.ty_prev.data(),
                           p_.tz_prev.data(), c.touching.data(), c.fx.data(), c.fy.data(), c.fz.data(), c.tx.data(),
                           c.ty.data(), c.tz.data(), c.delta.data(), c.dissipation.data(), c.wall_power.data());
      for (std::size_t h = 0; h < nhits; ++h) {
        const std::uint32_t i = entry[hits[h]];
        const bool was_touching = (bits[i] & bit) != 0;
        if (!c.touching[h]) {
          if (was_touching) out.releases.push_back({i, k});
          continue;
        }
        record_contact(out, i, kWall, {c.fx[h], c.fy[h], c.fz[h]}, {c.tx[h], c.ty[h], c.tz[h]}, c.delta[h],
                       c.dissipation[h], wall_law_.k, c.wall_power[h]);
        if (!was_touching) {
          double cp[3] = {pos[0][i], pos[1][i], pos[2][i]};
          cp[a] = now.plane;  // the contact point: the centre's projection on the wall
          out.onsets.push_back({i, k, cp[0], cp[1], cp[2]});
        }
      }
      continue;
    }
    // Divider plate: face, edge or corner by one rule, the normal from the closest solid point
    // to the centre. Few particles touch a plate; these stay scalar.
    const DividerPlate& d = plates_[k - nplanes];
    for (std::size_t e = lo; e < hi_e; ++e) {
      const std::uint32_t i = entry[e];
      hits[nhits] = static_cast<std::uint32_t>(e);
      nhits += (std::abs(pos[1][i] - d.y0) < R) | ((bits[i] & bit) != 0);
    }
    const std::uint32_t plate_bit = 1u << (k - nplanes);
    for (std::size_t h = 0; h < nhits; ++h) {
      const std::uint32_t i = entry[hits[h]];
      // Only a centre within R of the plane can have crossed it in the last step.
      const bool upper = d.upper_side(pos[1][i]);
      if (upper != ((plate_side_bits_[i] & plate_bit) != 0))
        out.crossings.push_back({i, k - nplanes, upper, pos[0][i], pos[1][i], pos[2][i]});
      const bool was_touching = (bits[i] & bit) != 0;
      double cx, cz;
      const bool solid = d.closest_point(pos[0][i], pos[2][i], cx, cz);
      const double dx = pos[0][i] - cx, dy = pos[1][i] - d.y0, dz = pos[2][i] - cz;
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
      record_contact(out, i, kWall, {c.fx, c.fy, c.fz}, contact_torque(arm, nx, ny, nz, c), delta, c.dissipation,
                     wall_law_.k, 0.0);  // a plate does no work
      if (!was_touching) out.onsets.push_back({i, k, cx, d.y0, cz});
    }
  }
}

void System::note_wall_contact(const WallContactOnset& o) {
  wall_contact_bits_[o.particle] |= 1u << o.wall;
  onsets_.push_back(o);
}

double System::kinetic_translational() const {
  const ParticleStore p = snapshot();
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
  return 0.5 * p.mass * s;
}

double System::kinetic_rotational() const {
  const ParticleStore p = snapshot();
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i];
  return 0.5 * p.inertia * s;
}

double System::potential_gravity() const {
  const ParticleStore& p = p_;  // positions only: exact without the pending kick
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += gravity_.x * p.x[i] + gravity_.y * p.y[i] + gravity_.z * p.z[i];
  return -p.mass * s;
}

}  // namespace granseg
