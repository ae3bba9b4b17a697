#include "engine/system.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace granseg {

System::System(SystemSetup s)
    : p_(std::move(s.particles)),
      walls_(std::move(s.walls)),
      pair_law_(SpringDashpot::from(s.pair_material, 0.5 * p_.mass)),
      wall_law_(SpringDashpot::from(s.wall_material, p_.mass)),
      gravity_(s.gravity),
      dt_(s.dt),
      list_(2.0 * p_.radius, s.skin, s.domain) {
  if (walls_.size() > kMaxWalls) throw std::invalid_argument("System: more than 32 walls");
  if (!(dt_ > 0.0)) throw std::invalid_argument("System: dt must be > 0");
  wall_candidates_.resize(walls_.size());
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
  std::swap(wall_contact_bits_, wall_contact_bits_scratch_);
}

void System::step() {
  kick_drift();
  ++step_;
  if (list_.needs_rebuild(p_)) rebuild_lists();
  compute_forces();
  kick();
}

void System::kick_drift() {
  const std::size_t n = p_.size();
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia, dt = dt_;
  double* __restrict x = p_.x.data();
  double* __restrict y = p_.y.data();
  double* __restrict z = p_.z.data();
  double* __restrict vx = p_.vx.data();
  double* __restrict vy = p_.vy.data();
  double* __restrict vz = p_.vz.data();
  double* __restrict wx = p_.wx.data();
  double* __restrict wy = p_.wy.data();
  double* __restrict wz = p_.wz.data();
  const double* __restrict fx = p_.fx.data();
  const double* __restrict fy = p_.fy.data();
  const double* __restrict fz = p_.fz.data();
  const double* __restrict tx = p_.tx.data();
  const double* __restrict ty = p_.ty.data();
  const double* __restrict tz = p_.tz.data();
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += hm * fx[i];
    vy[i] += hm * fy[i];
    vz[i] += hm * fz[i];
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    z[i] += dt * vz[i];
    wx[i] += hi * tx[i];
    wy[i] += hi * ty[i];
    wz[i] += hi * tz[i];
  }
}

void System::kick() {
  const std::size_t n = p_.size();
  const double hm = 0.5 * dt_ / p_.mass, hi = 0.5 * dt_ / p_.inertia;
  double* __restrict vx = p_.vx.data();
  double* __restrict vy = p_.vy.data();
  double* __restrict vz = p_.vz.data();
  double* __restrict wx = p_.wx.data();
  double* __restrict wy = p_.wy.data();
  double* __restrict wz = p_.wz.data();
  const double* __restrict fx = p_.fx.data();
  const double* __restrict fy = p_.fy.data();
  const double* __restrict fz = p_.fz.data();
  const double* __restrict tx = p_.tx.data();
  const double* __restrict ty = p_.ty.data();
  const double* __restrict tz = p_.tz.data();
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += hm * fx[i];
    vy[i] += hm * fy[i];
    vz[i] += hm * fz[i];
    wx[i] += hi * tx[i];
    wy[i] += hi * ty[i];
    wz[i] += hi * tz[i];
  }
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
  const std::size_t n = p_.size();
  const double d0 = 2.0 * p_.radius, d02 = d0 * d0;
  const auto& start = list_.start();
  const auto& nbr = list_.neighbors();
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
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i];
    for (std::uint32_t k = start[i]; k < start[i + 1]; ++k) {
      const std::uint32_t j = nbr[k];
      const double dx = xi - x[j], dy = yi - y[j], dz = zi - z[j];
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
        wall_contact_bits_[i] |= bit;
        double cp[3] = {pos[0][i], pos[1][i], pos[2][i]};
        cp[a] = plane;
        onsets_.push_back({i, static_cast<std::uint32_t>(k), cp[0], cp[1], cp[2]});
      }
    }
  }
}

double System::kinetic_translational() const {
  double s = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) s += p_.vx[i] * p_.vx[i] + p_.vy[i] * p_.vy[i] + p_.vz[i] * p_.vz[i];
  return 0.5 * p_.mass * s;
}

double System::kinetic_rotational() const {
  double s = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) s += p_.wx[i] * p_.wx[i] + p_.wy[i] * p_.wy[i] + p_.wz[i] * p_.wz[i];
  return 0.5 * p_.inertia * s;
}

double System::potential_gravity() const {
  double s = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) s += gravity_.x * p_.x[i] + gravity_.y * p_.y[i] + gravity_.z * p_.z[i];
  return -p_.mass * s;
}

}  // namespace granseg
