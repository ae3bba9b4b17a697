#include "measure/compartment_counter.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/system.hpp"
#include "io/state_archive.hpp"
#include "measure/containment_guard.hpp"

namespace granseg {

CompartmentCounter::CompartmentCounter(double divider_y, Rect2 opening, double tolerance)
    : y0_(divider_y), opening_(opening), tol_(tolerance) {}

void CompartmentCounter::start(const System& s) {
  const auto y = s.positions().y;
  n_ = y.size();
  in_second_.resize(n_);
  n1_ = 0;
  const auto id = s.positions().id;
  for (std::size_t i = 0; i < n_; ++i) {
    in_second_[id[i]] = y[i] >= y0_ ? 1 : 0;
    n1_ += in_second_[id[i]] ? 0 : 1;
  }
  n1_initial_ = n1_;
  t_row_ = s.time();
}

void CompartmentCounter::after_step(const System& s) {
  const auto pos = s.positions();
  const double* y = pos.y.data();
  const std::uint32_t* id = pos.id.data();
  std::uint8_t* side = in_second_.data();  // by particle id: the store is renumbered at rebuilds
  for (std::size_t i = 0; i < n_; ++i) {
    const std::uint8_t now = y[i] >= y0_ ? 1 : 0;
    if (now == side[id[i]]) continue;
    side[id[i]] = now;
    const double x = pos.x[i], z = pos.z[i];
    if (x < opening_.x_lo - tol_ || x > opening_.x_hi + tol_ || z < opening_.z_lo - tol_ || z > opening_.z_hi + tol_)
      throw ContainmentError(fmt::format(
          "particle {} crossed the divider outside the window at t = {:.6g} s: centre ({:.6g}, {:.6g}, {:.6g}) m, "
          "window x in [{:g}, {:g}], z in [{:g}, {:g}] m",
          id[i], s.time(), x, y[i], z, opening_.x_lo, opening_.x_hi, opening_.z_lo, opening_.z_hi));
    if (now) {
      ++c12_;
      --n1_;
    } else {
      ++c21_;
      ++n1_;
    }
  }
}

void CompartmentCounter::column_names(std::vector<std::string>& names) const {
  for (const char* n : {"N_1", "N_2", "eps_1", "flux_12", "flux_21", "crossings_12", "crossings_21"}) names.emplace_back(n);
}

void CompartmentCounter::sample(const System& s, std::vector<double>& v) {
  const double n = static_cast<double>(n_);
  const double eps1 = eps1_of(static_cast<double>(n1_), n);
  const double span = s.time() - t_row_;
  v.push_back(static_cast<double>(n1_));
  v.push_back(n - static_cast<double>(n1_));
  v.push_back(eps1);
  // Crossings per second since the previous row (0 for the row at t = 0).
  v.push_back(span > 0 ? static_cast<double>(c12_ - c12_row_) / span : 0.0);
  v.push_back(span > 0 ? static_cast<double>(c21_ - c21_row_) / span : 0.0);
  v.push_back(static_cast<double>(c12_));
  v.push_back(static_cast<double>(c21_));
  c12_row_ = c12_;
  c21_row_ = c21_;
  t_row_ = s.time();
  t_.push_back(s.time());
  eps1_.push_back(eps1);
}

SegregationResult CompartmentCounter::segregation() const {
  return analyze_segregation(t_, eps1_, segregation_settings_for(static_cast<double>(n_)));
}

void CompartmentCounter::write_summary(nlohmann::json& summary) const {
  nlohmann::json c;
  c["N_1_initial"] = n1_initial_;
  c["N_1_final"] = n1_;
  c["crossings_12"] = c12_;
  c["crossings_21"] = c21_;
  summary["compartments"] = c;
  if (t_.size() >= 2) {
    summary["segregation"] = segregation_json(segregation());
  }
}

void CompartmentCounter::checkpoint(StateArchive& a) {
  a.field("compartments.particles", n_);
  a.field("compartments.in_second", in_second_);
  a.field("compartments.n1", n1_);
  a.field("compartments.n1_initial", n1_initial_);
  a.field("compartments.c12", c12_);
  a.field("compartments.c21", c21_);
  a.field("compartments.c12_row", c12_row_);
  a.field("compartments.c21_row", c21_row_);
  a.field("compartments.t_row", t_row_);
  a.field("compartments.t", t_);
  a.field("compartments.eps1", eps1_);
  if (a.reading() && (in_second_.size() != n_ || t_.size() != eps1_.size()))
    throw CheckpointError("checkpoint: compartment counter arrays of inconsistent length");
}

void CompartmentCounter::resume(const System& s) {
  if (n_ != s.positions().y.size() || in_second_.size() != n_) {
    throw CheckpointError("checkpoint: compartment counter of another particle count");
  }
}

}  // namespace granseg
