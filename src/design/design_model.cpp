#include "design/design_model.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "analysis/segregation.hpp"
#include "core/constants.hpp"
#include "flux/flux_model.hpp"
#include "flux/flux_uncertainty.hpp"

namespace granseg {

std::vector<DesignCandidate> design_candidates(const DesignSpec& spec, double base_gravity_magnitude) {
  std::vector<DesignCandidate> out;
  for (const bool g : spec.gravity)
    for (const auto& d : spec.drives)
      for (const auto n : spec.counts)
        for (const double x : spec.window_centers) {
          DesignCandidate c;
          c.id = fmt::format("c{:03}", out.size());
          c.n = n;
          c.window_center = x;
          c.drive = d;
          c.gravity = g;
          c.gravity_magnitude = g ? base_gravity_magnitude : 0.0;
          c.gamma = vibration_gamma(d.amplitude, d.frequency);
          out.push_back(c);
        }
  return out;
}

ModelOutcome model_outcome(const FluxFunction& f, std::int64_t n, const ModelPredictionSettings& s) {
  const double total = static_cast<double>(n);
  ModelOptions mo;
  mo.total = total;
  mo.n1_initial = s.start_at_fluctuation
                      ? std::floor(0.5 * total) + std::max(1.0, std::round(even_state_fluctuation(total) * total))
                      : seeded_initial_n1(total);
  mo.duration = s.horizon_factor * s.time_limit;
  mo.sample_interval = s.sample_interval;
  const FluxModelRun run = run_flux_model(f, mo);
  const SegregationSettings rules = segregation_settings_for(total);
  std::vector<double> abs_eps(run.eps1.size());
  for (std::size_t i = 0; i < abs_eps.size(); ++i) abs_eps[i] = std::abs(run.eps1[i]);
  const auto& t = run.solution.t;
  ModelOutcome o;
  o.segregated = run.segregation.segregated;
  o.eps = run.segregation.eps.value_or(0.0);
  o.tau = run.segregation.tau;
  const double T = s.time_limit;
  o.eps_at_time = time_average(t, abs_eps, T - rules.tau_window, T);
  // What an experiment of length T sees: the series up to T, as a confirmation run's is read (the
  // tau rule at 90 % of the mean |eps_1| over the run's last quarter, whatever the verdict: a
  // curve still rising or nearly frozen at T gets no "segregated" verdict from the correlation
  // test, in the model as in the DEM).
  const auto end = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), T * (1.0 + 1e-12)) - t.begin());
  const std::span<const double> t_run = std::span(t).first(end), abs_run = std::span(abs_eps).first(end);
  const double eps_raw = time_average(t_run, abs_run, T - rules.steady_fraction * (T - t_run.front()), T);
  o.tau_within_time = first_time_window_mean_reaches(t_run, abs_run, rules.tau_level * eps_raw, rules.tau_window);
  if (s.target_eps) {
    o.time_to_eps = first_time_window_mean_reaches(t_run, abs_run, *s.target_eps, rules.tau_window);
  }
  return o;
}

double observed_abs_eps(double eps, std::int64_t n) {
  const double s = even_state_fluctuation(static_cast<double>(n));
  const double m = std::abs(eps);
  return s * std::sqrt(2.0 / kPi) * std::exp(-m * m / (2.0 * s * s)) + m * std::erf(m / (s * std::sqrt(2.0)));
}

ModelPrediction predict_candidate(const std::vector<FluxPoint>& table, std::int64_t n,
                                  const ModelPredictionSettings& s) {
  const FluxFunction f(table, s.smoothing);
  if (static_cast<double>(n) > f.n_max()) {
    throw FluxTableError(fmt::format("the flux table reaches N = {}, below the candidate's N = {}: the model needs F "
                                     "up to N (N_1 can reach N)",
                                     f.n_max(), n));
  }
  ModelPrediction p;
  p.value = model_outcome(f, n, s);
  if (s.bootstrap == 0) return p;
  std::vector<double> eps, tau, tau_within, at_time, to_eps;
  std::size_t used = 0, reached_target = 0;
  for_each_flux_replicate(table, s.smoothing, s.bootstrap, s.seed, [&](const FluxFunction& g) {
    const ModelOutcome o = model_outcome(g, n, s);
    ++used;
    eps.push_back(o.eps);
    at_time.push_back(o.eps_at_time);
    if (o.tau) tau.push_back(*o.tau);
    if (o.tau_within_time) tau_within.push_back(*o.tau_within_time);
    if (o.time_to_eps) {
      ++reached_target;
      to_eps.push_back(*o.time_to_eps);
    }
  });
  p.replicates = used;
  p.eps_at_time_replicates = at_time;
  const auto sd = [](std::vector<double> v) {
    const auto r = replicate_spread(std::move(v));
    return r ? std::optional<double>(r->standard_deviation) : std::nullopt;
  };
  p.eps_stderr = sd(eps);
  p.eps_at_time_stderr = sd(at_time);
  // A spread of a waiting time only where most replicates have one: over a few, it would
  // describe the replicates that happened to reach the level, not the uncertainty.
  if (2 * tau.size() > used && p.value.tau) p.tau_stderr = sd(tau);
  if (2 * tau_within.size() > used && p.value.tau_within_time) p.tau_within_time_stderr = sd(tau_within);
  if (2 * reached_target > used && p.value.time_to_eps) p.time_to_eps_stderr = sd(to_eps);
  return p;
}

std::vector<CandidateVerdict> rank_candidates(const std::vector<DesignCandidate>& candidates,
                                              const std::vector<std::optional<ModelPrediction>>& predictions,
                                              const DesignLimits& limits, DesignObjective objective,
                                              std::optional<double> target_eps) {
  std::vector<CandidateVerdict> v(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const auto& c = candidates[i];
    auto& r = v[i];
    std::vector<std::pair<double, std::string>> broken;  // relative violation, reason
    if (c.gamma > limits.max_gamma) {
      broken.push_back({c.gamma / limits.max_gamma - 1.0,
                        fmt::format("Gamma = {:.3g} > max_gamma = {:g}", c.gamma, limits.max_gamma)});
    } else if (!predictions[i]) {
      broken.push_back({1.0, "no model prediction"});
    } else {
      const ModelOutcome& m = predictions[i]->value;
      if (limits.min_eps && m.eps_at_time < *limits.min_eps) {
        broken.push_back({1.0 - m.eps_at_time / *limits.min_eps,
                          fmt::format("eps(T) = {:.3f} < min_eps = {:g}", m.eps_at_time, *limits.min_eps)});
      }
      if (objective == DesignObjective::time_to_eps && !m.time_to_eps) {
        // eps(T) (a trailing mean) may pass the target where the centred mean has no room to:
        // never a violation of 0, which would make an infeasible candidate the "nearest".
        broken.push_back({std::max(1e-6, 1.0 - std::min(1.0, m.eps_at_time / *target_eps)),
                          fmt::format("eps = {:g} not reached within T = {:g} s (eps(T) = {:.3f})", *target_eps,
                                      limits.time_limit, m.eps_at_time)});
      }
    }
    r.feasible = broken.empty();
    for (const auto& [amount, why] : broken) {
      r.violation = std::max(r.violation, amount);
      r.reason += (r.reason.empty() ? "" : "; ") + why;
    }
  }
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (v[i].feasible) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const ModelOutcome& ma = predictions[a]->value;
    const ModelOutcome& mb = predictions[b]->value;
    if (objective == DesignObjective::time_to_eps) return *ma.time_to_eps < *mb.time_to_eps;
    return ma.eps_at_time > mb.eps_at_time;
  });
  for (std::size_t k = 0; k < order.size(); ++k) v[order[k]].rank = k + 1;
  return v;
}

}  // namespace granseg
