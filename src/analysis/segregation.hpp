#pragma once
// The one definition of the segregation measures (physics-brief section 5), used by the
// double-cell DEM, the flux model and the studies alike. Works on time series only.
//
//   eps_1(t) = (N_1 - N/2) / N                                  (paper Eq. 11)
//   eps      = mean of |eps_1| over the last quarter of the run (the steady state)
//   tau      = first time at which |eps_1|, averaged over a sliding window of 5 s,
//              reaches 90 % of eps
//   "no segregation" when eps is not clearly above the fluctuations; then eps is reported
//   as 0 and tau is absent. See segregation.cpp for the criterion.
#include <optional>
#include <span>

#include <nlohmann/json_fwd.hpp>

namespace granseg {

// Paper Eq. 11, the one definition of eps_1 for the DEM and the flux model alike.
inline double eps1_of(double n1, double n_total) { return (n1 - 0.5 * n_total) / n_total; }

struct SegregationSettings {
  double steady_fraction = 0.25;  // last quarter of the run
  double tau_window = 5.0;        // sliding-average window for tau [s]
  double tau_level = 0.9;         // tau: the averaged |eps_1| reaches this fraction of eps
  double change_tolerance = 0.1;  // "still changing": the steady part drifts by more than this fraction of eps
  double min_eps = 0.0;           // eps_raw at or below this is no segregation (see for_particles)
};

// The settings granseg uses for N particles: an eps below half a particle (0.5/N) is not
// segregation. A DEM eps_1 moves in steps of 1/N; the flux model's N_1 is continuous and
// relaxes toward N/2 without ever reaching it, so without this floor an even state whose
// last particle-fraction is still decaying would count as segregated.
inline SegregationSettings segregation_settings_for(double n_total) {
  SegregationSettings s;
  s.min_eps = 0.5 / n_total;
  return s;
}

struct SegregationResult {
  bool segregated = false;
  double eps = 0.0;            // steady |eps_1|; 0 when not segregated
  double eps_raw = 0.0;        // mean |eps_1| over the steady part, whatever the verdict
  double eps_fluctuation = 0.0;  // standard deviation of eps_1 over the steady part
  std::optional<double> tau;   // waiting time [s]; absent when not segregated
  double steady_start = 0.0;   // start of the steady part [s]
  // Change of |eps_1| across the steady part, from a least-squares line through it; and
  // whether that change exceeds change_tolerance x eps (segregated runs only): then the run
  // ended before a plateau, eps is a lower bound and tau is not yet the waiting time.
  double steady_drift = 0.0;
  bool still_changing = false;
};

// t: sample times (increasing, not necessarily uniform); eps1: eps_1 at those times.
SegregationResult analyze_segregation(std::span<const double> t, std::span<const double> eps1,
                                      const SegregationSettings& settings = {});

// The result as summary.json writes it, with the definition spelled out.
nlohmann::json segregation_json(const SegregationResult& r);

}  // namespace granseg
