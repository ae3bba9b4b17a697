#include "analysis/seed_statistics.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "analysis/block_average.hpp"

namespace granseg {
namespace {

// Mean and standard error of the mean (sample standard deviation / sqrt(n)) over the seeds:
// the seeds are independent samples, as block_mean's blocks are.
void mean_and_error(const std::vector<double>& v, std::optional<double>& mean, std::optional<double>& error) {
  if (v.empty()) return;
  const MeanWithError m = block_mean(v);
  mean = m.mean;
  if (v.size() >= 2) error = m.standard_error;
}

}  // namespace

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

SeedStatistics seed_statistics(const std::vector<SeedOutcome>& runs) {
  SeedStatistics s;
  s.runs = runs.size();
  std::vector<double> eps, changing_eps, eps_raw, reached, bounds;
  for (const auto& r : runs) {
    eps_raw.push_back(r.eps_raw);
    switch (r.verdict) {
      case SegregationVerdict::not_resolved: ++s.not_resolved; continue;
      case SegregationVerdict::not_segregated: ++s.not_segregated; eps.push_back(0.0); continue;
      case SegregationVerdict::segregated: ++s.segregated; break;
    }
    ++s.tau_runs;
    if (r.still_changing) {
      ++s.still_changing;
      if (r.eps) changing_eps.push_back(*r.eps);
    } else if (r.eps) {
      eps.push_back(*r.eps);
    }
    if (r.tau && !r.still_changing) {
      reached.push_back(*r.tau);
    } else if (r.tau) {
      bounds.push_back(*r.tau);
    } else if (r.tau_lower_bound) {
      bounds.push_back(*r.tau_lower_bound);
    }
  }
  s.eps_runs = eps.size();
  mean_and_error(eps, s.eps_mean, s.eps_stderr);
  if (!changing_eps.empty()) s.eps_lower_bound = block_mean(changing_eps).mean;
  mean_and_error(eps_raw, s.eps_raw_mean, s.eps_raw_stderr);
  s.tau_reached = reached.size();
  if (2 * reached.size() > s.tau_runs) {
    std::vector<double> all = reached;
    all.insert(all.end(), bounds.size(), std::numeric_limits<double>::infinity());
    s.tau_median = median(all);
  } else if (s.tau_runs > 0) {
    std::vector<double> all = reached;
    all.insert(all.end(), bounds.begin(), bounds.end());
    s.tau_lower_bound = median(all);
  }
  if (!reached.empty() && reached.size() == s.tau_runs) mean_and_error(reached, s.tau_mean, s.tau_stderr);
  return s;
}

SegregationVerdict segregation_verdict_from(const std::string& text) {
  for (const auto v : {SegregationVerdict::segregated, SegregationVerdict::not_segregated, SegregationVerdict::not_resolved})
    if (text == to_string(v)) return v;
  throw std::invalid_argument("not a segregation verdict: '" + text + "'");
}

SeedOutcome seed_outcome_of(const nlohmann::json& seg) {
  const auto optional_of = [](const nlohmann::json& j) {
    return j.is_number() ? std::optional<double>(j.get<double>()) : std::nullopt;
  };
  SeedOutcome o;
  o.verdict = segregation_verdict_from(seg.at("verdict").get<std::string>());
  o.eps = optional_of(seg.at("eps"));
  o.eps_raw = seg.at("eps_raw").get<double>();
  o.still_changing = seg.at("still_changing").get<bool>();
  o.tau = optional_of(seg.at("tau"));
  o.tau_lower_bound = optional_of(seg.at("tau_lower_bound"));
  return o;
}

}  // namespace granseg
