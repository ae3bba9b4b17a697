// The system: construction, the accessors, and the step that calls the parts in order
// (drift.cpp, scan_pairs.cpp, scan_walls.cpp, apply.cpp, books.cpp, list_upkeep.cpp).
#include "engine/system.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;
using engine_detail::on_threads;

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
  pos4_.assign(4 * p_.size() + 4, 0.0);  // + room to start the rows on 32 bytes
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

// One step in one parallel region (a region costs about 1 us to open, a barrier 0.3 us). Each
// block of particles, spatially compact since the store is in cell order, is written by one
// thread only: it drifts them, scans their pairs and wall entries, and after a barrier adds
// the contact forces to its particles: its own contacts, and before them the pair contacts of
// earlier blocks that reach into it. Every particle therefore receives the same additions in
// the same order (its pairs in list order, then its walls in wall order) for any thread count,
// and no cache line of particle data travels between cores but at block boundaries.
void System::step() {
  // The forces just computed become *_prev (the drift kicks with them, the ledger's velocity
  // estimate uses them); the arrays of the evaluation before receive the new sums.
  swap_force_arrays();
  const bool pending = kick_pending_;
  kick_pending_ = false;
  ++step_;  // the forces are evaluated at the new time (moving walls)
  on_threads(threads_, [&](int t, int nt) {
    const double bound = displacement_bound_;  // read by all before thread 0 updates them
    const double travel_before = travel_;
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
    const double moved = dt_ * vmax * (1.0 + 1e-12) + 1e-14;
    double next_bound = bound + moved;
    bool rebuild = false;
    if (next_bound > 0.5 * list_.skin()) {
      for (int b = t; b < blocks_; b += nt) block_disp_[static_cast<std::size_t>(b)] = largest_displacement2(b);
#pragma omp barrier
      const double max2 = *std::max_element(block_disp_.begin(), block_disp_.end());
      rebuild = list_.needs_rebuild(max2);
      next_bound = rebuild ? 0.0 : std::sqrt(max2) * (1.0 + 1e-12) + 1e-14;
    }
    const double travel = rebuild ? 0.0 : travel_before + moved;
    if (t == 0) {
      displacement_bound_ = next_bound;
      travel_ = travel;
    }
    if (rebuild) {
      if (t == 0) rebuild_lists();
#pragma omp barrier
    }
    const bool packed = packs_positions();
    if (packed) {
      for (int b = t; b < blocks_; b += nt) pack_positions(b);
#pragma omp barrier
    }
    for (int b = t; b < blocks_; b += nt) scan_contacts(b, packed, travel);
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

void System::advance(std::uint64_t nsteps, std::span<Observer* const> observers) {
  for (std::uint64_t s = 0; s < nsteps; ++s) {
    step();
    for (Observer* o : observers) o->after_step(*this);
  }
}

void System::compute_forces() {
  const bool packed = packs_positions();
  if (packed)
    for (int b = 0; b < blocks_; ++b) pack_positions(b);
  for (int b = 0; b < blocks_; ++b) scan_contacts(b, packed, travel_);
  for (int b = 0; b < blocks_; ++b) apply_contacts(b);
  keep_contact_books();
}

// The contacts of block b's particles (its pairs are those whose first particle is one of
// them: the list is sorted by first). Read-only on the shared state but for the block's own
// stretch of pair_due_.
void System::scan_contacts(int b, bool packed, double travel) {
  BlockBuffers& out = scan_[static_cast<std::size_t>(b)];
  out.onsets.clear();
  out.releases.clear();
  out.crossings.clear();
  std::size_t lo, hi;
  block_of(p_.size(), b, blocks_, lo, hi);
  const auto& first = list_.first();
  const auto pair_of = [&](std::size_t particle) {
    return static_cast<std::size_t>(std::lower_bound(first.begin(), first.end(), particle) - first.begin());
  };
  scan_pairs(pair_of(lo), pair_of(hi), static_cast<std::uint32_t>(hi), packed, travel, out);
  scan_walls(lo, hi, out);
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
