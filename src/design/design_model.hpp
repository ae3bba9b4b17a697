#pragma once
// `granseg design`: the flux model's prediction for each candidate and the ranking.
//
// For a candidate (N, x_l, drive) the model (flux/flux_model.hpp) is solved from N_1 = N/2 + 1
// with the F(N) measured at x_l under that drive, up to a horizon of 4 T, sampled like a DEM
// run. From that series, with the DEM's definitions (analysis/segregation.hpp):
//   eps          the plateau eps (0 when the model does not segregate)
//   tau          the waiting time, censored when the level is not reached within the horizon
//   eps(T)       |eps_1| averaged over the last 5 s (the tau window) before T: what an
//                experiment of length T ends with; the DEM's confirmation uses the same rule
//   time_to_eps  the first time the centred 5 s mean of |eps_1| reaches the target eps, within
//                T (the tau rule at another level), for the time_to_eps objective
//   tau within T the tau rule on the series up to T at 90 % of its last quarter's mean, as a
//                confirmation run's time to 90 % of its eps_raw is read
// Each comes with the spread of a parametric bootstrap of the flux table
// (flux/flux_uncertainty.hpp): the same replicates for every quantity of a candidate.
//
// Feasibility: Gamma <= max_gamma (else the model is not solved); eps(T) >= min_eps when given;
// with time_to_eps, the target reached within T. The feasible candidates are ranked by eps(T),
// largest first, or by time_to_eps, shortest first; ties keep the candidates' order.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "design/design_spec.hpp"
#include "flux/flux_table.hpp"

namespace granseg {

struct DesignCandidate {
  std::string id;  // c000, c001, ...
  std::int64_t n = 0;
  double window_center = 0.0;
  DesignDrive drive;
  bool gravity = false;          // the base's gravity.vector (true) or zero gravity
  double gravity_magnitude = 0.0;  // |g| of the candidate [m/s^2]
  double gamma = 0.0;
};

// Every combination, gravity x drive x N x x_l (x_l fastest), numbered in that order.
std::vector<DesignCandidate> design_candidates(const DesignSpec& spec, double base_gravity_magnitude);

// The model runs to this many times T: long enough for the plateau of anything that could
// matter within T, and tau beyond T is still told (censored beyond the horizon).
inline constexpr double kModelHorizonFactor = 4.0;

struct ModelPredictionSettings {
  double time_limit = 0.0;  // T [s]
  std::optional<double> target_eps;
  std::size_t bootstrap = 100;
  FluxSmoothing smoothing = FluxSmoothing::makima;
  std::uint64_t seed = 1;
  double horizon_factor = kModelHorizonFactor;
  double sample_interval = 0.05;  // the model's output spacing: the base's run.output_interval
  // The model's start: N/2 + 1 (`granseg model`'s one-particle seed, the default), or N/2 plus
  // the even state's fluctuation, sqrt(N)/2 particles (what a DEM run's own noise puts in within
  // its first exchanges; it carries the deterministic model past noise bumps of F at N/2).
  bool start_at_fluctuation = false;
};

// The model's values for one flux function (one replicate, or the table itself).
struct ModelOutcome {
  bool segregated = false;
  double eps = 0.0;
  std::optional<double> tau;
  double eps_at_time = 0.0;
  std::optional<double> time_to_eps;
  // The tau rule on the series up to T at 90 % of its last quarter's mean |eps_1|, whatever the
  // verdict: what a confirmation run's dem_time_to_90pct_eps_raw is (empty when never reached).
  std::optional<double> tau_within_time;
};
ModelOutcome model_outcome(const FluxFunction& f, std::int64_t n, const ModelPredictionSettings& settings);

// What a DEM run would show as the mean of |eps_1| where the model has eps: the model has no
// fluctuation, the DEM's eps_1 = eps + xi with xi the even state's binomial fluctuation,
// normal with s = 1/(2 sqrt N) (the segregation test's floor): E|eps + xi| =
// s sqrt(2/pi) exp(-eps^2 / 2 s^2) + eps erf(eps / (s sqrt 2)). s sqrt(2/pi) at eps = 0;
// eps itself once eps >> s.
double observed_abs_eps(double eps, std::int64_t n);

struct ModelPrediction {
  ModelOutcome value;  // from the table's F
  std::optional<double> eps_stderr, tau_stderr, eps_at_time_stderr, time_to_eps_stderr;  // bootstrap
  std::optional<double> tau_within_time_stderr;
  std::size_t replicates = 0;  // replicates used (the smoothing refused the others)
  // eps(T) of each replicate, in draw order: every candidate's replicate k uses the same seed's
  // k-th draws, so two candidates of one table are compared replicate by replicate.
  std::vector<double> eps_at_time_replicates;
};

// Throws FluxTableError when the table does not reach N (F is not extrapolated).
ModelPrediction predict_candidate(const std::vector<FluxPoint>& table, std::int64_t n,
                                  const ModelPredictionSettings& settings);

struct CandidateVerdict {
  bool feasible = false;
  std::string reason;      // why not, empty when feasible
  double violation = 0.0;  // how far beyond its limit, relative (0 when feasible): "nearest"
  std::size_t rank = 0;    // 1 = best; 0 when infeasible
};

// predictions[i] is empty for a candidate whose drive breaks the Gamma limit.
std::vector<CandidateVerdict> rank_candidates(const std::vector<DesignCandidate>& candidates,
                                              const std::vector<std::optional<ModelPrediction>>& predictions,
                                              const DesignLimits& limits, DesignObjective objective,
                                              std::optional<double> target_eps);

}  // namespace granseg
