#include "design/design_report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <boost/math/distributions/students_t.hpp>
#include <fmt/format.h>

#include "core/build_info.hpp"
#include "flux/flux_function.hpp"
#include "flux/flux_uncertainty.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_text.hpp"

namespace granseg {
namespace {

std::string num(const std::optional<double>& v) { return v ? fmt::format("{:.6g}", *v) : std::string(); }
nlohmann::json opt(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }
// "0.21 ± 0.02", or the value alone without an error.
std::string pm(double v, const std::optional<double>& e, int digits = 3) {
  return e ? fmt::format("{:.{}f} ± {:.{}f}", v, digits, *e, digits) : fmt::format("{:.{}f}", v, digits);
}

bool confirmed(const DesignResult& r, std::size_t i) {
  return std::any_of(r.confirmations.begin(), r.confirmations.end(),
                     [&](const DesignConfirmation& c) { return c.candidate == i; });
}

std::string describe(const DesignCandidate& c) {
  return fmt::format("N = {}, x_l = {:g} mm, {:g} Hz, A = {:g} mm (Gamma = {:.2f}){}", c.n, c.window_center * 1e3,
                     c.drive.frequency, c.drive.amplitude * 1e3, c.gamma,
                     c.gravity ? fmt::format(", g = {:g} m/s^2", c.gravity_magnitude) : std::string(", zero gravity"));
}

nlohmann::json candidate_json(const DesignResult& r, std::size_t i) {
  const auto& c = r.candidates[i];
  const auto& v = r.verdicts[i];
  nlohmann::json j = {{"candidate", c.id},
                      {"N", c.n},
                      {"window_center", c.window_center},
                      {"drive_frequency", c.drive.frequency},
                      {"drive_amplitude", c.drive.amplitude},
                      {"gamma", c.gamma},
                      {"gravity", c.gravity_magnitude},
                      {"feasible", v.feasible},
                      {"reason", v.reason},
                      {"rank", v.rank == 0 ? nlohmann::json(nullptr) : nlohmann::json(v.rank)}};
  if (const auto& p = r.predictions[i]) {
    j["model"] = {{"segregated", p->value.segregated},
                  {"eps", p->value.eps},
                  {"eps_stderr", opt(p->eps_stderr)},
                  {"tau", opt(p->value.tau)},
                  {"tau_stderr", opt(p->tau_stderr)},
                  {"eps_at_T", p->value.eps_at_time},
                  {"eps_at_T_stderr", opt(p->eps_at_time_stderr)},
                  {"time_to_eps", opt(p->value.time_to_eps)},
                  {"time_to_eps_stderr", opt(p->time_to_eps_stderr)},
                  {"bootstrap_replicates", p->replicates}};
  }
  return j;
}

std::optional<std::size_t> ranked(const DesignResult& r, std::size_t rank) {
  for (std::size_t i = 0; i < r.verdicts.size(); ++i)
    if (r.verdicts[i].rank == rank) return i;
  return std::nullopt;
}

// The DEM's rank-1 design against the base's own choice, when both were confirmed and differ.
std::optional<DemComparison> best_against_base(const DesignResult& r) {
  const auto best = ranked(r, 1);
  if (!best || !r.base_candidate || *best == *r.base_candidate) return std::nullopt;
  const DesignConfirmation *b = nullptr, *base = nullptr;
  for (const auto& k : r.confirmations) {
    if (k.candidate == *best) b = &k;
    if (k.candidate == *r.base_candidate) base = &k;
  }
  if (!b || !base) return std::nullopt;
  return compare_dem(*b, *base);
}

// With no feasible design: the candidate whose broken limit is broken least (relative).
std::optional<std::size_t> nearest_infeasible(const DesignResult& r) {
  std::optional<std::size_t> nearest;
  for (std::size_t i = 0; i < r.verdicts.size(); ++i)
    if (!nearest || r.verdicts[i].violation < r.verdicts[*nearest].violation) nearest = i;
  return nearest;
}

// The model's eps(T) as the DEM would show it (observed_abs_eps), with its error carried through
// (d E|eps + xi| / d eps = erf(eps / (s sqrt 2)) <= 1).
std::pair<double, std::optional<double>> observed_at_time(const DesignCandidate& c, const ModelPrediction& p) {
  const double m = p.value.eps_at_time;
  const double value = observed_abs_eps(m, c.n);
  std::optional<double> error;
  if (p.eps_at_time_stderr) {
    const double s = even_state_fluctuation(static_cast<double>(c.n));
    error = *p.eps_at_time_stderr * std::erf(m / (s * std::sqrt(2.0)));
  }
  return {value, error};
}

std::string agreement_of(const DesignResult& r, const DesignConfirmation& k) {
  const auto [value, error] = observed_at_time(r.candidates[k.candidate], *r.predictions[k.candidate]);
  return design_agreement(value, error, k.eps_at_time, k.eps_at_time_stderr, k.runs);
}

}  // namespace

DemComparison compare_dem(const DesignConfirmation& best, const DesignConfirmation& base) {
  DemComparison c;
  if (!best.eps_at_time || !base.eps_at_time || !best.eps_at_time_stderr || !base.eps_at_time_stderr ||
      best.runs < 2 || base.runs < 2) {
    c.verdict = "not resolved";
    return c;
  }
  c.difference = *best.eps_at_time - *base.eps_at_time;
  c.standard_error = std::hypot(*best.eps_at_time_stderr, *base.eps_at_time_stderr);
  c.degrees = best.runs + base.runs - 2;
  c.t = agreement_tolerance_factor(c.degrees + 1);  // its quantile for `seeds - 1` degrees of freedom
  c.verdict = c.difference > c.t * c.standard_error    ? "better"
              : c.difference < -c.t * c.standard_error ? "worse"
                                                : "not distinguishable";
  return c;
}

double agreement_tolerance_factor(std::size_t seeds) {
  if (seeds < 2) return std::numeric_limits<double>::infinity();
  return boost::math::quantile(boost::math::complement(boost::math::students_t(static_cast<double>(seeds - 1)), 0.025));
}

std::string design_agreement(double model, std::optional<double> model_stderr, std::optional<double> dem,
                             std::optional<double> dem_stderr, std::size_t seeds) {
  if (!dem || !dem_stderr || seeds < 2) return "not resolved";
  const double s = std::sqrt(*dem_stderr * *dem_stderr + model_stderr.value_or(0.0) * model_stderr.value_or(0.0));
  return std::abs(model - *dem) <= agreement_tolerance_factor(seeds) * s ? "agrees" : "differs";
}

std::string design_csv_text(const DesignResult& r) {
  std::string csv =
      "candidate,drive,N,window_center,drive_frequency,drive_amplitude,gamma,gravity,model_eps,model_eps_stderr,"
      "model_tau,model_tau_stderr,model_tau_censored,model_eps_at_T,model_eps_at_T_stderr,model_time_to_eps,"
      "model_time_to_eps_stderr,feasible,reason,rank,confirmed\n";
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const auto& c = r.candidates[i];
    const auto& v = r.verdicts[i];
    std::string model = ",,,,,,,,";  // the 9 model columns, empty
    if (const auto& p = r.predictions[i]) {
      const bool censored = p->value.segregated && !p->value.tau;
      model = fmt::format("{:.6g},{},{},{},{},{:.6g},{},{},{}", p->value.eps, num(p->eps_stderr), num(p->value.tau),
                          num(p->tau_stderr), censored ? 1 : 0, p->value.eps_at_time, num(p->eps_at_time_stderr),
                          num(p->value.time_to_eps), num(p->time_to_eps_stderr));
    }
    csv += fmt::format("{},{},{},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g},{},{},{},{},{}\n", c.id, drive_label(c.drive, c.gravity),
                       c.n, c.window_center, c.drive.frequency, c.drive.amplitude, c.gamma, c.gravity_magnitude, model,
                       v.feasible ? 1 : 0, csv_field(v.reason), v.rank == 0 ? std::string() : std::to_string(v.rank),
                       confirmed(r, i) ? 1 : 0);
  }
  return csv;
}

std::string confirm_csv_text(const DesignResult& r) {
  std::string csv =
      "candidate,rank,N,window_center,drive_frequency,drive_amplitude,gamma,gravity,seeds,dem_segregated,"
      "dem_not_segregated,dem_not_resolved,dem_eps_at_T,dem_eps_at_T_stderr,dem_eps_raw,dem_eps_raw_stderr,dem_tau,"
      "dem_tau_kind,dem_tau_lower_bound,model_eps_at_T,model_eps_at_T_stderr,model_eps_at_T_observed,"
      "model_eps_at_T_observed_stderr,model_tau_T,model_tau_T_stderr,agreement,agreement_tolerance,"
      "dem_time_to_90pct_eps_raw,dem_time_to_90pct_runs,base\n";
  for (const auto& k : r.confirmations) {
    const auto& c = r.candidates[k.candidate];
    const auto& p = *r.predictions[k.candidate];
    const auto& s = k.stats;
    const std::string kind = s.tau_median ? "median" : s.tau_lower_bound ? "lower_bound" : "";
    const auto [observed, observed_error] = observed_at_time(c, p);
    csv += fmt::format("{},{},{},{:.9g},{:.9g},{:.9g},{:.6g},{:.6g},{},{},{},{},{},{},{},{},{},{},{},{:.6g},{},{:.6g},{},{},{},{},{},{},{},{}\n",
                       c.id, r.verdicts[k.candidate].rank, c.n, c.window_center, c.drive.frequency, c.drive.amplitude,
                       c.gamma, c.gravity_magnitude, k.runs, s.segregated, s.not_segregated, s.not_resolved,
                       num(k.eps_at_time), num(k.eps_at_time_stderr), num(s.eps_raw_mean), num(s.eps_raw_stderr),
                       num(s.tau_median), kind, num(s.tau_median ? std::nullopt : s.tau_lower_bound),
                       p.value.eps_at_time, num(p.eps_at_time_stderr), observed, num(observed_error),
                       num(p.value.tau_within_time), num(p.tau_within_time_stderr), agreement_of(r, k),
                       k.runs >= 2 ? fmt::format("{:.3g}", agreement_tolerance_factor(k.runs)) : std::string(),
                       num(k.time_to_level_median), k.time_to_level_runs, k.base ? 1 : 0);
  }
  return csv;
}

nlohmann::json design_summary(const DesignResult& r) {
  const auto& spec = r.spec;
  nlohmann::json s;
  s["kind"] = "design";
  s["granseg_version"] = build_version();
  s["design_file"] = std::filesystem::absolute(spec.file).string();
  s["time_limit"] = spec.limits.time_limit;
  s["objective"] = to_string(spec.objective);
  s["target_eps"] = opt(spec.target_eps);
  s["limits"] = {{"max_gamma", spec.limits.max_gamma}, {"max_time", spec.limits.time_limit},
                 {"min_eps", opt(spec.limits.min_eps)}};
  s["definitions"] = {
      {"eps_at_T", "|eps_1| averaged over the last 5 s (the tau window) before T; the model's from its N_1(t), the "
                   "DEM's from each confirmation run's timeseries.csv"},
      {"eps", "the model's plateau eps (analysis/segregation.hpp on its series to 4 T), 0 when it does not segregate"},
      {"tau", "the brief's tau on the model's series; censored (null) when not reached within 4 T"},
      {"uncertainty", "standard deviation over a parametric bootstrap of the flux table (model), standard error over "
                      "the seeds (DEM)"},
      {"eps_at_T_observed", "the model's eps(T) as a DEM run would show it: E|eps + xi| with xi the even state's "
                            "binomial fluctuation, normal with s = 1/(2 sqrt N)"},
      {"tau_T", "the tau rule on the model's series up to T at 90 % of its last quarter's mean |eps_1|, whatever the "
                "verdict: what confirm.csv's dem_time_to_90pct_eps_raw is for each DEM run"},
      {"agreement", "model eps(T)_observed and the DEM's seed mean of eps(T) within t x the combined standard error, "
                    "t the two-sided 95 % Student-t quantile for seeds - 1 degrees of freedom"}};
  s["model"] = {{"smoothing", to_string(spec.smoothing)},
                {"start", spec.start_at_fluctuation ? "fluctuation: N/2 + sqrt(N)/2" : "seed: N/2 + 1"},
                {"bootstrap", spec.bootstrap},
                {"horizon", kModelHorizonFactor * spec.limits.time_limit}};
  s["candidates"] = r.candidates.size();
  const auto feasible = std::count_if(r.verdicts.begin(), r.verdicts.end(), [](const auto& v) { return v.feasible; });
  s["feasible"] = feasible;
  s["flux_tables"] = r.flux_sources;
  s["flux_without_maximum"] = nlohmann::json::array();
  for (const auto& w : r.flux_without_maximum)
    s["flux_without_maximum"].push_back({{"drive", w.drive}, {"window", w.window}, {"flux_table_N_max", w.n_max}});
  if (const auto b = ranked(r, 1)) {
    s["answer"] = "best feasible design";
    s["best"] = candidate_json(r, *b);
    if (const auto ru = ranked(r, 2)) s["runner_up"] = candidate_json(r, *ru);
  } else {
    s["answer"] = "no feasible design";
    if (const auto nearest = nearest_infeasible(r)) {
      s["nearest"] = candidate_json(r, *nearest);
      s["nearest_breaks"] = r.verdicts[*nearest].reason;
    }
  }
  if (r.base_candidate) s["base_choice"] = candidate_json(r, *r.base_candidate);
  nlohmann::json conf = nlohmann::json::array();
  for (const auto& k : r.confirmations) {
    const auto& p = *r.predictions[k.candidate];
    conf.push_back({{"candidate", r.candidates[k.candidate].id},
                    {"rank", r.verdicts[k.candidate].rank},
                    {"seeds", k.seeds},
                    {"runs_finished", k.runs},
                    {"dem_eps_at_T", opt(k.eps_at_time)},
                    {"dem_eps_at_T_stderr", opt(k.eps_at_time_stderr)},
                    {"dem_segregated", k.stats.segregated},
                    {"dem_tau_median", opt(k.stats.tau_median)},
                    {"dem_tau_lower_bound", opt(k.stats.tau_lower_bound)},
                    {"dem_time_to_90pct_eps_raw", opt(k.time_to_level_median)},
                    {"model_eps_at_T", p.value.eps_at_time},
                    {"model_eps_at_T_observed", observed_at_time(r.candidates[k.candidate], p).first},
                    {"agreement", agreement_of(r, k)},
                    {"base", k.base}});
  }
  s["confirmed"] = conf;
  if (const auto cmp = best_against_base(r)) {
    s["dem_best_against_base"] = {{"difference", cmp->difference}, {"stderr", cmp->standard_error}, {"t", cmp->t},
                                  {"verdict", cmp->verdict}};
  }
  s["confirmations_pending"] = r.confirmations_pending;
  s["confirmation_runs_failed"] = r.confirmation_runs_failed;
  return s;
}

std::string design_report_markdown(const DesignResult& r) {
  const auto& spec = r.spec;
  const double T = spec.limits.time_limit;
  std::string md = "# granseg design: " + spec.file.filename().string() + "\n\n";
  md += fmt::format("Base scenario: `{}`. Limits: Gamma <= {:g}, experiment time T = {:g} s{}. Objective: {}.\n\n",
                    spec.base.string(), spec.limits.max_gamma, T,
                    spec.limits.min_eps ? fmt::format(", eps(T) >= {:g}", *spec.limits.min_eps) : std::string(),
                    spec.objective == DesignObjective::eps_at_time
                        ? std::string("the largest eps(T)")
                        : fmt::format("the shortest time to eps = {:g}", *spec.target_eps));
  const auto feasible = std::count_if(r.verdicts.begin(), r.verdicts.end(), [](const auto& v) { return v.feasible; });
  md += fmt::format("Flux model: F(N) smoothed by {}, started at {}, {} bootstrap replicates of the flux table for the "
                    "errors (the standard deviation of the replicates; docs/design.md).\n\n",
                    to_string(spec.smoothing), spec.start_at_fluctuation ? "N/2 + sqrt(N)/2" : "N/2 + 1", spec.bootstrap);
  md += fmt::format("{} candidates ({} drive(s) x {} N x {} window positions{}), {} feasible.\n\n", r.candidates.size(),
                    spec.drives.size(), spec.counts.size(), spec.window_centers.size(),
                    spec.gravity.size() > 1 ? " x gravity on/off" : "", feasible);
  md += "## Answer\n\n";
  const auto values = [&](std::size_t i) {  // the model's numbers of a candidate, in words
    const auto& p = *r.predictions[i];
    std::string tau = p.value.tau        ? pm(*p.value.tau, p.tau_stderr, 0) + " s"
                      : p.value.segregated ? fmt::format("> {:g} s (censored)", kModelHorizonFactor * T)
                                           : "none (no segregation)";
    return fmt::format("eps(T) = {}, plateau eps = {}, tau = {}{}", pm(p.value.eps_at_time, p.eps_at_time_stderr),
                       pm(p.value.eps, p.eps_stderr), tau,
                       p.value.time_to_eps ? fmt::format(", time to eps = {} s", pm(*p.value.time_to_eps,
                                                                                   p.time_to_eps_stderr, 0))
                                           : std::string());
  };
  const auto row = [&](std::size_t i) { return describe(r.candidates[i]) + ": " + values(i); };
  if (const auto b = ranked(r, 1)) {
    md += "**Best feasible design** (flux model): " + row(*b) + ".\n\n";
    if (const auto ru = ranked(r, 2)) {
      md += "Runner-up: " + row(*ru) + ".\n\n";
      const auto& pb = *r.predictions[*b];
      const auto& pr = *r.predictions[*ru];
      const double d = spec.objective == DesignObjective::eps_at_time
                           ? pb.value.eps_at_time - pr.value.eps_at_time
                           : pr.value.time_to_eps.value_or(0.0) - pb.value.time_to_eps.value_or(0.0);
      const auto eb = spec.objective == DesignObjective::eps_at_time ? pb.eps_at_time_stderr : pb.time_to_eps_stderr;
      const auto er = spec.objective == DesignObjective::eps_at_time ? pr.eps_at_time_stderr : pr.time_to_eps_stderr;
      std::optional<double> paired;  // eps(T): the spread of the replicate-by-replicate difference
      if (spec.objective == DesignObjective::eps_at_time &&
          pb.eps_at_time_replicates.size() == pr.eps_at_time_replicates.size() && pb.eps_at_time_replicates.size() > 1) {
        std::vector<double> diff(pb.eps_at_time_replicates.size());
        for (std::size_t k = 0; k < diff.size(); ++k)
          diff[k] = pb.eps_at_time_replicates[k] - pr.eps_at_time_replicates[k];
        paired = replicate_spread(std::move(diff))->standard_deviation;
      }
      if (paired || (eb && er)) {
        const double s = paired ? *paired : std::sqrt(*eb * *eb + *er * *er);
        md += std::abs(d) > 2.0 * s
                  ? fmt::format("The best is ahead of the runner-up by {:.3g}, more than 2 standard deviations "
                                "({:.3g}) of the difference over the model's bootstrap replicates.\n\n",
                                d, 2.0 * s)
                  : fmt::format("The best and the runner-up differ by {:.3g}, within 2 standard deviations ({:.3g}) "
                                "of the difference over the model's bootstrap replicates: the flux tables do not tell "
                                "them apart; choose between them on other grounds, or measure F(N) longer.\n\n",
                                d, 2.0 * s);
      }
    }
  } else {
    md += "**No feasible design**: no candidate meets every limit.";
    if (const auto nearest = nearest_infeasible(r)) md += fmt::format(" The nearest: {}, which breaks: {}.", describe(r.candidates[*nearest]),
                                   r.verdicts[*nearest].reason);
    md += "\n\n";
  }
  if (r.base_candidate) {
    const auto i = *r.base_candidate;
    md += "The base scenario's own choice, " + describe(r.candidates[i]) + ", " +
          (r.verdicts[i].feasible ? fmt::format("ranks {} of {} feasible", r.verdicts[i].rank, feasible)
                                  : "is not feasible: " + r.verdicts[i].reason) +
          (r.predictions[i] ? "; " + values(i) : std::string()) + ".\n\n";
  }
  if (!r.flux_without_maximum.empty()) {
    md += "**Windows where F(N) has no maximum**, so that the model predicts no segregation at any N there:";
    for (const auto& w : r.flux_without_maximum)
      md += fmt::format(" {} at {} (table up to N = {:g}),", w.drive, w.window, w.n_max);
    md.back() = '.';
    md += fmt::format(" {}.\n\n", kNoMaximumReasons);
  }
  md += "## Confirmation with the DEM\n\n";
  if (r.confirmations_pending > 0) {
    md += fmt::format("**Pending**: the DEM runs of the best {} candidates were not finished when this was written; "
                      "run the same command again to go on (finished runs are reused).\n\n",
                      r.confirmations_pending);
  } else if (r.confirmations.empty()) {
    md += "None (`--confirm 0`, or no feasible candidate).\n\n";
  } else {
    md += fmt::format("The best {} feasible candidates, each as {} double-cell DEM runs of T = {:g} s. eps(T) is the "
                      "same average for both (|eps_1| over the last 5 s before T), and the model's tau within T is the "
                      "tau rule on its series up to T at 90 % of its last quarter's mean. Agreement: the difference within t x the "
                      "combined standard error (model bootstrap, DEM seed scatter), t = {:.3g} the two-sided 95 % "
                      "quantile of Student's t for {} seeds (one seed has no scatter: not resolved).\n\n",
                      std::count_if(r.confirmations.begin(), r.confirmations.end(), [](const auto& k) { return !k.base; }),
                      r.confirmations.front().seeds, T,
                      agreement_tolerance_factor(r.confirmations.front().seeds), r.confirmations.front().seeds);
    md += "The model has no fluctuation; a DEM run's |eps_1| has the even state's, binomial for independent "
          "particles, s = 1/(2 sqrt N), so the model's value is compared as a DEM run would show it, E|eps + xi| with "
          "xi normal of deviation s (s sqrt(2/pi) at eps = 0; eps itself once eps >> s).\n\n";
    md += "DEM tau is the brief's (segregated runs only); 'DEM 90 %' is the same rule at 90 % of each run's own "
          "eps_raw whatever its verdict (median over the runs), which is what the model's tau within T is.\n\n";
    md += "| rank | candidate | model eps(T) | model, as observed | DEM eps(T) | DEM segregated runs | model tau within T [s] | "
          "DEM tau [s] | DEM 90 % [s] | agreement (eps(T)) |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& k : r.confirmations) {
      const auto& p = *r.predictions[k.candidate];
      const auto& s = k.stats;
      const std::string dem_tau = s.tau_median        ? fmt::format("{:.0f} (median)", *s.tau_median)
                                  : s.tau_lower_bound ? fmt::format("> {:.0f} (censored)", *s.tau_lower_bound)
                                                      : "–";
      const auto [observed, observed_error] = observed_at_time(r.candidates[k.candidate], p);
      md += fmt::format("| {} | {} | {} | {} | {} | {} of {} | {} | {} | {} | {} |\n", r.verdicts[k.candidate].rank,
                        describe(r.candidates[k.candidate]) + (k.base ? " (the base's own)" : ""),
                        pm(p.value.eps_at_time, p.eps_at_time_stderr),
                        pm(observed, observed_error),
                        k.eps_at_time ? pm(*k.eps_at_time, k.eps_at_time_stderr) : std::string("–"), s.segregated,
                        k.runs, p.value.tau_within_time ? pm(*p.value.tau_within_time, p.tau_within_time_stderr, 0)
                                                        : std::string("–"),
                        dem_tau,
                        k.time_to_level_median ? fmt::format("{:.0f} ({} of {})", *k.time_to_level_median,
                                                             k.time_to_level_runs, k.runs)
                                               : std::string("–"),
                        agreement_of(r, k));
    }
    if (r.confirmation_runs_failed > 0) {
      md += fmt::format("\n**{} confirmation runs failed** (see the command's messages); their candidates have fewer "
                        "seeds than asked for.\n",
                        r.confirmation_runs_failed);
    }
    if (const auto cmp = best_against_base(r)) {
      const auto i = *r.base_candidate;
      md += fmt::format("\n**The best against the base's own choice in the DEM** ({}, confirmed with the same seeds): "
                        "eps(T) differs by {:+.3f} ± {:.3f} (best minus base; standard error from the seed scatter of "
                        "both), t = {:.3g} (95 %, {} degrees of freedom): **{}**.\n",
                        describe(r.candidates[i]), cmp->difference, cmp->standard_error, cmp->t,
                        cmp->degrees,
                        cmp->verdict == "better" ? "the best design segregates more than the base's within T"
                        : cmp->verdict == "worse" ? "the base's choice segregates more than the model's best within T"
                        : cmp->verdict == "not distinguishable" ? "not distinguishable with these seeds"
                                                               : "not resolved (fewer than 2 seeds)");
    }
    md += "\nWhere the DEM and the model differ, trust the DEM: the model takes the single cell's wall-collision "
          "rate at x_l for the window's exchange rate, which neglects the window's own effect on the gas.\n\n";
  }
  md += "## How to read this\n\n";
  md += "- design.csv: every candidate, the model's eps, tau, eps(T) (and time to eps) with bootstrap errors, "
        "feasible and why not, rank. confirm.csv: the DEM beside the model. summary.json: the answer.\n";
  md += "- figures/design_<drive>.png: eps(T) and tau over (x_l, N) per drive, the feasible region outlined, "
        "confirmed candidates circled, the best starred; figures/confirm.png: model against DEM.\n";
  md += "- The flux tables the model used:";
  for (const auto& [label, file] : r.flux_sources) md += fmt::format(" {} (`{}`)", label, file);
  md += ". Pass them to another design with `--flux FILE` to skip the scans.\n";
  return md;
}

void write_design_outputs(const std::filesystem::path& dir, const DesignResult& r) {
  write_file_atomic(dir / "design.csv", design_csv_text(r));
  if (!r.confirmations.empty()) {
    write_file_atomic(dir / "confirm.csv", confirm_csv_text(r));
  } else {
    std::filesystem::remove(dir / "confirm.csv");
    std::filesystem::remove(dir / "figures" / "confirm.png");
  }
  write_file_atomic(dir / "summary.json", design_summary(r).dump(2) + "\n");
  write_file_atomic(dir / "report.md", design_report_markdown(r));
}

}  // namespace granseg
