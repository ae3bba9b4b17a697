#include "sweep/plan.hpp"

#include "core/constants.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <queue>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

namespace granseg {

CostModel read_cost_model(const std::filesystem::path& file) {
  const toml::table t = read_toml_file(file, "--cost-model");
  CostModel model;
  for (const auto& [key, node] : t) {
    const std::string name(key.str());
    const toml::table* regime = node.as_table();
    if (!regime) throw ConfigError(name, fmt::format("expected a table [{}] in {}", name, file.string()));
    RegimeCost c;
    for (const auto& [field, value] : *regime) {
      const std::string path = name + "." + std::string(field.str());
      if (field.str() == "ns_per_particle_step") {
        const auto v = value.value<double>();
        if (!v || !(*v > 0.0))
          throw ConfigError(path, fmt::format("must be a positive number (in {})", file.string()));
        c.ns_per_particle_step = *v;
      } else if (field.str() == "measured") {
        c.measured = value.value_or(std::string{});
      } else {
        throw ConfigError(path, fmt::format("unknown key in {} (a regime has ns_per_particle_step and measured)",
                                            file.string()));
      }
    }
    if (c.ns_per_particle_step <= 0.0)
      throw ConfigError(name + ".ns_per_particle_step", fmt::format("missing in {}", file.string()));
    model[name] = c;
  }
  return model;
}

std::string regime_of(const Config& c) {
  const auto& g = c.gravity.vector;
  const double g_abs = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  if (g_abs > 0.0) {
    // The piston's peak acceleration against this gravity: from twice g on, the measured
    // state is a gas thrown off the piston, not a bed resting on it (docs/performance.md).
    const double omega = 2.0 * kPi * c.drive.frequency;
    return c.drive.amplitude * omega * omega >= kFluidizedGamma * g_abs ? "gravity_fluidized" : "gravity_bed";
  }
  return c.cell.kind == "double" ? "double_zero_g" : "single_zero_g";
}

double makespan_in_order(const std::vector<double>& order_by, const std::vector<double>& takes, int cores) {
  std::vector<std::size_t> order(order_by.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return order_by[a] > order_by[b]; });
  // The time each core becomes free, earliest on top.
  std::priority_queue<double, std::vector<double>, std::greater<>> free_at;
  for (int k = 0; k < std::max(cores, 1); ++k) free_at.push(0.0);
  double end = 0.0;
  for (std::size_t k : order) {
    const double start = free_at.top();
    free_at.pop();
    free_at.push(start + takes[k]);
    end = std::max(end, start + takes[k]);
  }
  return end;
}

double longest_first_makespan(std::vector<double> durations, int cores) {
  return makespan_in_order(durations, durations, cores);
}

ReproductionPlan plan_reproduction(const std::vector<PlannedStudyRuns>& studies, const CostModel& model, int cores,
                                   bool count_finished) {
  ReproductionPlan plan;
  plan.cores = std::max(cores, 1);
  struct Left {
    std::size_t study;
    std::string regime;
    bool adaptive;
    double seconds;
  };
  std::vector<Left> left;
  std::map<std::string, std::pair<double, double>> regime_used;  // particle-steps done, allowed
  for (const auto& s : studies) {
    StudyPlan p;
    p.name = s.name;
    for (const auto& run : s.runs) {
      const std::string regime = regime_of(run.config);
      const auto it = model.find(regime);
      if (it == model.end())
        throw ConfigError("--cost-model", fmt::format("no figure for the regime [{}] (needed by {})", regime, run.label));
      const double steps = particle_steps_of(run.config);
      const double seconds = steps * it->second.ns_per_particle_step * 1e-9;
      const bool adaptive = run.config.run.until_steady;
      ++p.runs;
      ++p.regimes[regime];
      if (adaptive) ++p.adaptive;
      p.core_hours_all += seconds / 3600.0;
      if (count_finished) {
        const nlohmann::json summary = finished_summary(run, false);
        if (!summary.is_null()) {
          ++p.done;
          if (adaptive && summary.contains("steps") && summary.contains("N")) {
            const double done = summary["steps"].get<double>() * summary["N"].get<double>();
            ++p.adaptive_done;
            p.adaptive_steps_done += done;
            p.adaptive_steps_max += steps;
            regime_used[regime].first += done;
            regime_used[regime].second += steps;
          }
          continue;
        }
      }
      p.particle_steps_left += steps;
      p.core_hours_left += seconds / 3600.0;
      left.push_back({plan.studies.size(), regime, adaptive, seconds});
    }
    plan.runs += p.runs;
    plan.done += p.done;
    plan.adaptive += p.adaptive;
    plan.core_hours_left += p.core_hours_left;
    plan.core_hours_all += p.core_hours_all;
    plan.studies.push_back(std::move(p));
  }
  std::vector<double> left_seconds, expected_seconds;
  for (const Left& l : left) {
    StudyPlan& p = plan.studies[l.study];
    double fraction = 1.0;
    if (l.adaptive && p.adaptive_steps_max > 0.0) {
      fraction = p.adaptive_steps_done / p.adaptive_steps_max;
    } else if (l.adaptive) {
      const auto r = regime_used.find(l.regime);
      if (r != regime_used.end() && r->second.second > 0.0) fraction = r->second.first / r->second.second;
    }
    fraction = std::min(fraction, 1.0);
    left_seconds.push_back(l.seconds);
    expected_seconds.push_back(l.seconds * fraction);
    p.expected_core_hours_left += l.seconds * fraction / 3600.0;
    plan.expected_core_hours_left += l.seconds * fraction / 3600.0;
  }
  plan.wall_hours_left = longest_first_makespan(left_seconds, plan.cores) / 3600.0;
  plan.expected_wall_hours_left = makespan_in_order(left_seconds, expected_seconds, plan.cores) / 3600.0;
  return plan;
}

std::string plan_text(const ReproductionPlan& plan, const CostModel& model) {
  std::string out =
      "| study | runs | done | adaptive | regimes (runs) | particle-steps left | core-hours left | expected | "
      "core-hours all |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : plan.studies) {
    std::string regimes;
    for (const auto& [name, n] : s.regimes) regimes += fmt::format("{}{} ({})", regimes.empty() ? "" : ", ", name, n);
    out += fmt::format("| {} | {} | {} | {} | {} | {:.3g} | {:.2f} | {:.2f} | {:.2f} |\n", s.name, s.runs, s.done,
                       s.adaptive, regimes, s.particle_steps_left, s.core_hours_left, s.expected_core_hours_left,
                       s.core_hours_all);
  }
  out += fmt::format("| **total** | {} | {} | {} | | | **{:.2f}** | {:.2f} | {:.2f} |\n\n", plan.runs, plan.done,
                     plan.adaptive, plan.core_hours_left, plan.expected_core_hours_left, plan.core_hours_all);
  out += fmt::format("Wall time of the runs left on {} core{}: **{:.2f} h** (longest first, each run on one core, as "
                     "reproduce schedules them); {:.2f} h at the expected costs (the same order).\n",
                     plan.cores, plan.cores == 1 ? "" : "s", plan.wall_hours_left, plan.expected_wall_hours_left);
  if (plan.adaptive) {
    out += fmt::format("The {} adaptive runs (run.until_steady) are costed at their run.max_duration: upper bounds, "
                       "since they stop once their plateau is established.\n",
                       plan.adaptive);
    std::string used;
    for (const auto& s : plan.studies)
      if (s.adaptive_done)
        used += fmt::format("{}{} {:.0f} % ({} run{})", used.empty() ? "" : ", ", s.name,
                            100.0 * s.adaptive_steps_done / s.adaptive_steps_max, s.adaptive_done,
                            s.adaptive_done == 1 ? "" : "s");
    out += "Expected: each adaptive run left at the fraction of its maximum that the finished adaptive runs used, "
           "its study's where it has some, else its regime's, else the maximum";
    out += used.empty() ? " (none finished yet).\n"
                        : fmt::format(" ({}); an estimate, low while the longest runs are in progress.\n", used);
  }
  out += "Cost per particle-step, one run on one core:\n";
  for (const auto& [name, c] : model)
    out += fmt::format("- {}: {:g} ns ({})\n", name, c.ns_per_particle_step, c.measured.empty() ? "no source given" : c.measured);
  return out;
}

}  // namespace granseg
