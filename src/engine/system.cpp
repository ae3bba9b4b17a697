#include "engine/system.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace granseg {

System::System(SystemSetup s)
    : p_(std::move(s.particles)),
      walls_(std::move(s.walls)),
      plates_(std::move(s.plates)),
      pair_law_(SpringDashpot::from(s.pair_material, 0.5 * p_.mass)),
      wall_law_(SpringDashpot::from(s.wall_material, p_.mass)),
      gravity_(s.gravity),
      dt_(s.dt),
      list_(2.0 * p_.radius, s.skin, s.domain) {
  if (walls_.size() + plates_.size() > kMaxWalls) throw std::invalid_argument("System: more than 32 walls");
  if (!(dt_ > 0.0)) throw std::invalid_argument("System: dt must be > 0");
  wall_candidates_.resize(walls_.size() + plates_.size());
  refresh();
}

void System::refresh() {
  wall_contact_bits_.assign(p_.size(), 0u);
  rebuild_lists();
  compute_forces();
  onsets_.clear();  // contacts present in the initial state are not collisions of the run
}

void System::rebuild_lists() {
  list_.build(p_);
  const std::size_t n = p_.size();
  const double reach = p_.radius + list_.skin();
  // A particle is a wall candidate if, anywhere in the wall's stroke, it could come within
  // R of it before the next rebuild (it moves less than skin/2 in between).
  wall_contact_bits_scratch_.assign(n, 0u);
  const double* pos[3] = {p_.x.data(), p_.y.data(), p_.z.data()};
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    const PlaneWall& w = walls_[k];
    auto& cand = wall_candidates_[k];
    cand.clear();
    const double plane = w.reach();
    const int t0 = w.tangent_axis(0), t1 = w.tangent_axis(1);
    for (std::size_t i = 0; i < n; ++i) {
      if (w.side * (pos[w.axis][i] - plane) >= reach) continue;
      if (pos[t0][i] < w.extent_lo[0] - reach || pos[t0][i] > w.extent_hi[0] + reach) continue;
      if (pos[t1][i] < w.extent_lo[1] - reach || pos[t1][i] > w.extent_hi[1] + reach) continue;
      cand.push_back(static_cast<std::uint32_t>(i));
      wall_contact_bits_scratch_[i] |= wall_contact_bits_[i] & (1u << k);
    }
  }
  for (std::size_t k = 0; k < plates_.size(); ++k) {
    const DividerPlate& d = plates_[k];
    const std::size_t w = walls_.size() + k;
    auto& cand = wall_candidates_[w];
    cand.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (std::abs(p_.y[i] - d.y0) >= reach) continue;
      if (p_.x[i] < d.plate.x_lo - reach || p_.x[i] > d.plate.x_hi + reach) continue;
      if (p_.z[i] < d.plate.z_lo - reach || p_.z[i] > d.plate.z_hi + reach) continue;
      cand.push_back(static_cast<std::uint32_t>(i));
      wall_contact_bits_scratch_[i] |= wall_contact_bits_[i] & (1u << w);
    }
  }
  std::swap(wall_contact_bits_, wall_contact_bits_scratch_);
}

namespace {

// Kernels over the particle arrays. The pointers are restrict-qualified parameters because
// GCC honours restrict there (not on local variables): without it the 12-18 streams defeat
// its alias checks and the loops stay scalar.

// [v += hm F, w += hi T: the previous step's closing half kick, when still pending]
// v += hm F, x += dt v, w += hi T; returns the largest squared displacement from the
// reference positions (x0, y0, z0). Both half kicks are done as two separate additions, so
// the result is bitwise the same as running kick_kernel first. GCC vectorizes a max
// reduction of doubles only when told it may (omp simd, -fopenmp-simd; no OpenMP runtime).
template <bool kPendingKick>
double kick_drift_kernel(std::size_t n, double dt, double hm, double hi, double* __restrict x,
                         double* __restrict y, double* __restrict z, double* __restrict vx, double* __restrict vy,
                         double* __restrict vz, double* __restrict wx, double* __restrict wy, double* __restrict wz,
                         const double* __restrict fx, const double* __restrict fy, const double* __restrict fz,
                         const double* __restrict tx, const double* __restrict ty, const double* __restrict tz,
                         const double* __restrict x0, const double* __restrict y0, const double* __restrict z0) {
  double max2 = 0.0;
#pragma omp simd reduction(max : max2)
  for (std::size_t i = 0; i < n; ++i) {
    if constexpr (kPendingKick) {
      vx[i] += hm * fx[i];
      vy[i] += hm * fy[i];
      vz[i] += hm * fz[i];
      wx[i] += hi * tx[i];
      wy[i] += hi * ty[i];
      wz[i] += hi * tz[i];
    }
    vx[i] += hm * fx[i];
    vy[i] += hm * fy[i];
    vz[i] += hm * fz[i];
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    z[i] += dt * vz[i];
    wx[i] += hi * tx[i];
    wy[i] += hi * ty[i];
    wz[i] += hi * tz[i];
    const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    max2 = d2 > max2 ? d2 : max2;
  }
  return max2;
}

// v += hm F, w += hi T.
void kick_kernel(std::size_t n, double hm, double hi, double* __restrict vx, double* __restrict vy,
                 double* __restrict vz, double* __restrict wx, double* __restrict wy, double* __restrict wz,
                 const double* __restrict fx, const double* __restrict fy, const double* __restrict fz,
                 const double* __restrict tx, const double* __restrict ty, const double* __restrict tz) {
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += hm * fx[i];
    vy[i] += hm * fy[i];
    vz[i] += hm * fz[i];
    wx[i] += hi * tx[i];
    wy[i] += hi * ty[i];
    wz[i] += hi * tz[i];
  }
}

}  // namespace

void System::step() {
  const double max_displacement2 = kick_drift();
  ++step_;
  // The list stays valid while no particle has moved more than skin/2 since it was built.
  if (max_displacement2 > 0.25 * list_.skin() * list_.skin()) rebuild_lists();
  compute_forces();
  // The closing half kick v(t+dt) = v(t+dt/2) + dt/2 F(t+dt)/m is left pending: the next
  // step's drift loop does it (one pass over memory instead of two), or particles() does it
  // when someone looks at the velocities first. Same arithmetic either way.
  kick_pending_ = true;
}

void System::complete_pending_kick() const {
  if (!kick_pending_) return;
  kick();
  kick_pending_ = false;
}

double System::kick_drift() {
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  const auto& ref = list_.reference_positions();
  auto* kernel = kick_pending_ ? &kick_drift_kernel<true> : &kick_drift_kernel<false>;
  kick_pending_ = false;
  return kernel(p_.size(), dt_, hm, hi, p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(),
                           p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(),
                           p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(), ref[0].data(),
                           ref[1].data(), ref[2].data());
}

void System::kick() const {
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  kick_kernel(p_.size(), hm, hi, p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(),
              p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data());
}

void System::advance(std::uint64_t nsteps, std::span<Observer* const> observers) {
  for (std::uint64_t s = 0; s < nsteps; ++s) {
    step();
    for (Observer* o : observers) o->after_step(*this);
  }
}

void System::compute_forces() {
  // The forces of the previous evaluation become *_prev (the ledger uses them); O(1) swaps.
  std::swap(p_.fx, p_.fx_prev); std::swap(p_.fy, p_.fy_prev); std::swap(p_.fz, p_.fz_prev);
  std::swap(p_.tx, p_.tx_prev); std::swap(p_.ty, p_.ty_prev); std::swap(p_.tz, p_.tz_prev);
  const double gx = p_.mass * gravity_.x, gy = p_.mass * gravity_.y, gz = p_.mass * gravity_.z;
  std::fill(p_.fx.begin(), p_.fx.end(), gx);
  std::fill(p_.fy.begin(), p_.fy.end(), gy);
  std::fill(p_.fz.begin(), p_.fz.end(), gz);
  std::fill(p_.tx.begin(), p_.tx.end(), 0.0);
  std::fill(p_.ty.begin(), p_.ty.end(), 0.0);
  std::fill(p_.tz.begin(), p_.tz.end(), 0.0);
  onsets_.clear();
  double elastic = 0.0, max_overlap = 0.0, dissipation = 0.0, wall_power = 0.0;
  std::uint64_t contacts = 0;
  pair_forces(elastic, max_overlap, dissipation, contacts);
  wall_forces(elastic, max_overlap, dissipation, wall_power, contacts);
  if (!plates_.empty()) plate_forces(elastic, max_overlap, dissipation, contacts);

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

void System::pair_forces(double& elastic, double& max_overlap, double& dissipation, std::uint64_t& contacts) {
  const double d0 = 2.0 * p_.radius, d02 = d0 * d0;
  const std::size_t npairs = list_.pairs();
  const std::uint32_t* __restrict first = list_.first().data();
  const std::uint32_t* __restrict second = list_.second().data();
  const double* __restrict x = p_.x.data();
  const double* __restrict y = p_.y.data();
  const double* __restrict z = p_.z.data();
  const double* __restrict vx = p_.vx.data();
  const double* __restrict vy = p_.vy.data();
  const double* __restrict vz = p_.vz.data();
  const double* __restrict wx = p_.wx.data();
  const double* __restrict wy = p_.wy.data();
  const double* __restrict wz = p_.wz.data();
  double* __restrict fx = p_.fx.data();
  double* __restrict fy = p_.fy.data();
  double* __restrict fz = p_.fz.data();
  double* __restrict tx = p_.tx.data();
  double* __restrict ty = p_.ty.data();
  double* __restrict tz = p_.tz.data();
  const double* __restrict fxp = p_.fx_prev.data();
  const double* __restrict fyp = p_.fy_prev.data();
  const double* __restrict fzp = p_.fz_prev.data();
  const double* __restrict txp = p_.tx_prev.data();
  const double* __restrict typ = p_.ty_prev.data();
  const double* __restrict tzp = p_.tz_prev.data();
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  const SpringDashpot law = pair_law_;
  for (std::size_t k = 0; k < npairs; ++k) {
    const std::uint32_t i = first[k], j = second[k];
    const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
    const double r2 = dx * dx + dy * dy + dz * dz;
    if (r2 >= d02) continue;
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r, ny = dy * inv_r, nz = dz * inv_r;
    const double delta = d0 - r;
    // Equal spheres: the contact point is the middle of the overlap, r/2 from each centre.
    // Using this lever arm (not R) for both torques makes them sum with the orbital torque
    // to zero, so a pair collision conserves angular momentum exactly.
    const double arm = 0.5 * r;
    const RelativeMotion now{vx[i] - vx[j], vy[i] - vy[j], vz[i] - vz[j],
                             arm * (wx[i] + wx[j]), arm * (wy[i] + wy[j]), arm * (wz[i] + wz[j])};
    // Full-step estimate v(t+dt) ~ v(t+dt/2) + F(t) dt / 2m, for the dissipated power only.
    const RelativeMotion full{now.vx + hm * (fxp[i] - fxp[j]), now.vy + hm * (fyp[i] - fyp[j]),
                              now.vz + hm * (fzp[i] - fzp[j]), now.sx + arm * hi * (txp[i] + txp[j]),
                              now.sy + arm * hi * (typ[i] + typ[j]), now.sz + arm * hi * (tzp[i] + tzp[j])};
    const ContactForce c = evaluate(law, nx, ny, nz, delta, now, full);
    fx[i] += c.fx; fy[i] += c.fy; fz[i] += c.fz;
    fx[j] -= c.fx; fy[j] -= c.fy; fz[j] -= c.fz;
    // T = -a n x F_t, the same for i and j.
    const double ttx = -arm * (ny * c.ftz - nz * c.fty);
    const double tty = -arm * (nz * c.ftx - nx * c.ftz);
    const double ttz = -arm * (nx * c.fty - ny * c.ftx);
    tx[i] += ttx; ty[i] += tty; tz[i] += ttz;
    tx[j] += ttx; ty[j] += tty; tz[j] += ttz;
    elastic += 0.5 * law.k * delta * delta;
    max_overlap = std::max(max_overlap, delta);
    dissipation += c.dissipation;
    ++contacts;
  }
}

void System::wall_forces(double& elastic, double& max_overlap, double& dissipation, double& wall_power,
                         std::uint64_t& contacts) {
  const double R = p_.radius;
  const double t = time();
  const double* pos[3] = {p_.x.data(), p_.y.data(), p_.z.data()};
  const SpringDashpot law = wall_law_;
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  for (std::size_t k = 0; k < walls_.size(); ++k) {
    const PlaneWall& w = walls_[k];
    const int a = w.axis, t0 = w.tangent_axis(0), t1 = w.tangent_axis(1);
    const double plane = w.motion.position(t);
    const double wall_v = w.motion.velocity(t);
    const std::uint32_t bit = 1u << k;
    double n[3] = {0.0, 0.0, 0.0};
    n[a] = static_cast<double>(w.side);
    for (const std::uint32_t i : wall_candidates_[k]) {
      const double dist = w.side * (pos[a][i] - plane);
      const double delta = R - dist;
      const bool inside = pos[t0][i] >= w.extent_lo[0] && pos[t0][i] <= w.extent_hi[0] &&
                          pos[t1][i] >= w.extent_lo[1] && pos[t1][i] <= w.extent_hi[1];
      if (delta <= 0.0 || !inside) {
        wall_contact_bits_[i] &= ~bit;
        continue;
      }
      double v[3] = {p_.vx[i], p_.vy[i], p_.vz[i]};
      v[a] -= wall_v;
      // The contact point is the centre's projection on the wall, `dist` away.
      const RelativeMotion now{v[0], v[1], v[2], dist * p_.wx[i], dist * p_.wy[i], dist * p_.wz[i]};
      const RelativeMotion full{now.vx + hm * p_.fx_prev[i], now.vy + hm * p_.fy_prev[i],
                                now.vz + hm * p_.fz_prev[i], now.sx + dist * hi * p_.tx_prev[i],
                                now.sy + dist * hi * p_.ty_prev[i], now.sz + dist * hi * p_.tz_prev[i]};
      const ContactForce c = evaluate(law, n[0], n[1], n[2], delta, now, full);
      p_.fx[i] += c.fx; p_.fy[i] += c.fy; p_.fz[i] += c.fz;
      p_.tx[i] += -dist * (n[1] * c.ftz - n[2] * c.fty);
      p_.ty[i] += -dist * (n[2] * c.ftx - n[0] * c.ftz);
      p_.tz[i] += -dist * (n[0] * c.fty - n[1] * c.ftx);
      const double fa = (a == 0 ? c.fx : (a == 1 ? c.fy : c.fz));
      wall_power += fa * wall_v;
      elastic += 0.5 * law.k * delta * delta;
      max_overlap = std::max(max_overlap, delta);
      dissipation += c.dissipation;
      ++contacts;
      if (!(wall_contact_bits_[i] & bit)) {
        double cp[3] = {pos[0][i], pos[1][i], pos[2][i]};
        cp[a] = plane;
        note_wall_contact(i, static_cast<std::uint32_t>(k), cp[0], cp[1], cp[2]);
      }
    }
  }
}

void System::note_wall_contact(std::uint32_t i, std::uint32_t wall, double px, double py, double pz) {
  wall_contact_bits_[i] |= 1u << wall;
  onsets_.push_back({i, wall, px, py, pz});
}

void System::plate_forces(double& elastic, double& max_overlap, double& dissipation, std::uint64_t& contacts) {
  const double R = p_.radius;
  const SpringDashpot law = wall_law_;
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  for (std::size_t k = 0; k < plates_.size(); ++k) {
    const DividerPlate& d = plates_[k];
    const auto w = static_cast<std::uint32_t>(walls_.size() + k);
    const std::uint32_t bit = 1u << w;
    for (const std::uint32_t i : wall_candidates_[w]) {
      double cx, cz;
      const bool solid = d.closest_point(p_.x[i], p_.z[i], cx, cz);
      const double dx = p_.x[i] - cx, dy = p_.y[i] - d.y0, dz = p_.z[i] - cz;
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (!solid || r2 >= R * R || r2 == 0.0) {
        wall_contact_bits_[i] &= ~bit;
        continue;
      }
      // Face, edge or corner: one rule, the normal from the closest solid point to the centre.
      const double dist = std::sqrt(r2);
      const double nx = dx / dist, ny = dy / dist, nz = dz / dist;
      const double delta = R - dist;
      const RelativeMotion now{p_.vx[i], p_.vy[i], p_.vz[i], dist * p_.wx[i], dist * p_.wy[i], dist * p_.wz[i]};
      const RelativeMotion full{now.vx + hm * p_.fx_prev[i], now.vy + hm * p_.fy_prev[i],
                                now.vz + hm * p_.fz_prev[i], now.sx + dist * hi * p_.tx_prev[i],
                                now.sy + dist * hi * p_.ty_prev[i], now.sz + dist * hi * p_.tz_prev[i]};
      const ContactForce c = evaluate(law, nx, ny, nz, delta, now, full);
      p_.fx[i] += c.fx; p_.fy[i] += c.fy; p_.fz[i] += c.fz;
      p_.tx[i] += -dist * (ny * c.ftz - nz * c.fty);
      p_.ty[i] += -dist * (nz * c.ftx - nx * c.ftz);
      p_.tz[i] += -dist * (nx * c.fty - ny * c.ftx);
      elastic += 0.5 * law.k * delta * delta;
      max_overlap = std::max(max_overlap, delta);
      dissipation += c.dissipation;
      ++contacts;
      if (!(wall_contact_bits_[i] & bit)) note_wall_contact(i, w, cx, d.y0, cz);
    }
  }
}

double System::kinetic_translational() const {
  const ParticleStore& p = particles();
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
  return 0.5 * p.mass * s;
}

double System::kinetic_rotational() const {
  const ParticleStore& p = particles();
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += p.wx[i] * p.wx[i] + p.wy[i] * p.wy[i] + p.wz[i] * p.wz[i];
  return 0.5 * p.inertia * s;
}

double System::potential_gravity() const {
  const ParticleStore& p = particles();
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) s += gravity_.x * p.x[i] + gravity_.y * p.y[i] + gravity_.z * p.z[i];
  return -p.mass * s;
}

}  // namespace granseg
