#pragma once
// The seeds of one sweep point together (one definition, used by the sweep tables and read by
// the report): how many runs said segregated / not segregated / not resolved, eps over the
// seeds that measured a steady value, and tau with censoring handled.
//
//   eps_mean, eps_stderr   over the steady resolved runs: not segregated (eps = 0) and
//                          segregated without still_changing; standard error of the mean over
//                          them (two or more)
//   eps_lower_bound        the mean eps of the still-changing runs, counted apart: each is a
//                          lower bound of its plateau
//   eps_raw_mean, _stderr  mean |eps_1| over every run, whatever its verdict
//   tau                    over the segregated runs. A run "reached" when its tau exists and it
//                          is not still changing; the others are censored, with their lower
//                          bound (tau_lower_bound of a censored run; the tau of a still-changing
//                          one, whose plateau and hence 90 % level lie higher). More than half
//                          reached: tau_median, the median with the censored runs above every
//                          reached one. Otherwise: tau_lower_bound, the median with each
//                          censored run at its bound, a lower bound of the median. tau_mean and
//                          tau_stderr only when every segregated run reached (never a mean over
//                          censored runs).
#include <cstddef>
#include <optional>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "analysis/segregation.hpp"

namespace granseg {

struct SeedOutcome {
  SegregationVerdict verdict = SegregationVerdict::not_resolved;
  std::optional<double> eps;
  double eps_raw = 0.0;
  bool still_changing = false;
  std::optional<double> tau;
  std::optional<double> tau_lower_bound;  // of a censored run
};

struct SeedStatistics {
  std::size_t runs = 0, segregated = 0, not_segregated = 0, not_resolved = 0, still_changing = 0;
  std::size_t eps_runs = 0;
  std::optional<double> eps_mean, eps_stderr, eps_lower_bound;
  std::optional<double> eps_raw_mean, eps_raw_stderr;
  std::size_t tau_runs = 0, tau_reached = 0;
  std::optional<double> tau_median, tau_lower_bound, tau_mean, tau_stderr;
};

SeedStatistics seed_statistics(const std::vector<SeedOutcome>& runs);

// The median of a non-empty set of values (the mean of the middle two for an even count).
double median(std::vector<double> values);

// One run's outcome from the "segregation" object of its summary.json (segregation_json).
SeedOutcome seed_outcome_of(const nlohmann::json& segregation);
SegregationVerdict segregation_verdict_from(const std::string& text);  // to_string's inverse

}  // namespace granseg
