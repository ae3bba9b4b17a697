#include "measure/compartment_counter.hpp"

#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "engine/system.hpp"
#include "io/state_archive.hpp"
#include "io/timeseries_csv.hpp"

namespace granseg {

CompartmentCounter::CompartmentCounter(std::string plate_name) : plate_name_(std::move(plate_name)) {}

void CompartmentCounter::start(const System& s) {
  plate_ = s.plate_index(plate_name_);
  const DividerPlate& d = s.plates()[plate_];
  const auto pos = s.positions();
  n_ = pos.y.size();
  n1_ = 0;
  for (std::size_t i = 0; i < n_; ++i) n1_ += d.upper_side(pos.y[i]) ? 0 : 1;
  n1_initial_ = n1_;
  t_row_ = s.time();
}

// The engine reports every centre that passed the divider's plane; the containment guard
// fails the run for one that passed outside the window, so each crossing here is real.
void CompartmentCounter::after_step(const System& s) {
  for (const PlateCrossing& c : s.plate_crossings()) {
    if (c.plate != plate_) continue;
    if (c.to_upper) {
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
  SegregationSettings s = segregation_settings_for(static_cast<double>(n_));
  s.crossings = static_cast<double>(c12_ + c21_);
  return analyze_segregation(t_, eps1_, s);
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
  a.field("compartments.n1", n1_);
  a.field("compartments.n1_initial", n1_initial_);
  a.field("compartments.c12", c12_);
  a.field("compartments.c21", c21_);
  a.field("compartments.c12_row", c12_row_);
  a.field("compartments.c21_row", c21_row_);
  a.field("compartments.t_row", t_row_);
  a.field("compartments.t", t_);
  a.field("compartments.eps1", eps1_);
  if (a.reading() && t_.size() != eps1_.size())
    throw CheckpointError("checkpoint: compartment counter arrays of inconsistent length");
}

void CompartmentCounter::resume(const System& s) {
  if (n_ != s.positions().y.size()) throw CheckpointError("checkpoint: compartment counter of another particle count");
  plate_ = s.plate_index(plate_name_);
}

namespace {

// timeseries.csv writes 10 significant digits, but the run analysed its rows at step x dt
// exactly (System::time), and a verdict on an integer boundary (a block count, say) can move
// with the last digit. Each time is snapped back to its step when every row lies within a
// quarter step of one (dt from summary.json); returns whether they were.
bool snap_to_steps(std::vector<double>& t, const nlohmann::json& summary) {
  const auto dt_field = summary.find("dt");
  if (dt_field == summary.end() || !dt_field->is_number()) return false;
  const double dt = dt_field->get<double>();
  if (!(dt > 0.0)) return false;
  std::vector<double> snapped(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double step = std::round(t[i] / dt);
    if (!(std::abs(t[i] - step * dt) <= 0.25 * dt)) return false;
    snapped[i] = step * dt;
  }
  t = std::move(snapped);
  return true;
}

}  // namespace

bool refresh_segregation(const std::filesystem::path& run_dir, nlohmann::json& summary) {
  if (!summary.is_object() || !summary.contains("segregation")) return false;
  const nlohmann::json& old = summary["segregation"];
  if (old.is_object() && old.value("rules", 1) == kSegregationRulesVersion) return false;
  nlohmann::json fresh;
  bool on_steps = false;
  try {
    const auto columns =
        read_timeseries_columns(run_dir / "timeseries.csv", {"t", "N_1", "N_2", "crossings_12", "crossings_21"});
    if (!columns || (*columns)[0].size() < 2) throw std::runtime_error("no time series of two rows or more");
    std::vector<double> t = (*columns)[0];
    on_steps = snap_to_steps(t, summary);
    const std::vector<double>& n1 = (*columns)[1];
    const std::vector<double>& n2 = (*columns)[2];
    const double n = n1[0] + n2[0];
    if (!(n > 0.0)) throw std::runtime_error("N_1 + N_2 is not positive");
    std::vector<double> eps1(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) eps1[i] = eps1_of(n1[i], n);
    SegregationSettings s = segregation_settings_for(n);
    s.crossings = (*columns)[3].back() + (*columns)[4].back();
    fresh = segregation_json(analyze_segregation(t, eps1, s));
  } catch (const std::exception& e) {
    // Kept as it was, and said so: a table row of it follows the older rules.
    if (summary["segregation"].is_object() && !summary["segregation"].contains("refresh_error")) {
      summary["segregation"]["refresh_error"] =
          std::string("not analysed again under rules version ") + std::to_string(kSegregationRulesVersion) + ": " +
          e.what();
      return true;
    }
    return false;
  }
  fresh["reanalyzed_from"] = "timeseries.csv";
  fresh["reanalyzed_times"] = on_steps ? "step times" : "as written";
  summary["segregation"] = std::move(fresh);
  return true;
}

}  // namespace granseg
