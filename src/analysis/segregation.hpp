#pragma once
// The one definition of the segregation measures (physics-brief section 5), used by the
// double-cell DEM, the flux model, the sweeps and the studies alike. Works on time series only.
//
//   eps_1(t) = (N_1 - N/2) / N                                  (paper Eq. 11)
//   eps_raw  = mean of |eps_1| over the last quarter of the run (the steady window)
//   verdict  = segregated / not segregated / not resolved, from a test of the steady window's
//              mean of eps_1 against the even state (mean 0) that accounts for the series'
//              correlation time; see segregation.cpp for the test
//   eps      = eps_raw when segregated, 0 when not segregated, absent when not resolved
//   tau      = first time at which |eps_1|, averaged over a centred window of 5 s, reaches
//              90 % of eps (segregated runs only); censored (absent, with the last time the
//              window fits in the run as a lower bound) when the level is never reached
#include <cmath>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace granseg {

// Paper Eq. 11, the one definition of eps_1 for the DEM and the flux model alike.
inline double eps1_of(double n1, double n_total) { return (n1 - 0.5 * n_total) / n_total; }

// The even state's fluctuation of eps_1 for N particles placed independently in two equal
// halves: the binomial standard deviation 1/(2 sqrt N).
inline double even_state_fluctuation(double n_total) { return 0.5 / std::sqrt(n_total); }

struct SegregationSettings {
  double steady_fraction = 0.25;  // last quarter of the run
  double tau_window = 5.0;        // centred averaging window for tau [s]
  double tau_level = 0.9;         // tau: the averaged |eps_1| reaches this fraction of eps
  double change_tolerance = 0.1;  // "still changing": the steady part drifts by more than this fraction of eps
  // Total particle number N, for the even state's binomial fluctuation 1/(2 sqrt N) (the floor
  // of the test) and the count resolution 0.5/N; 0 = not a particle count (no floor).
  double particles = 0.0;
  double block_correlation_times = 5.0;  // block length, in correlation times
  std::size_t min_blocks = 10;           // fewer blocks in the steady window: not resolved
  double sokal_window = 5.0;             // autocorrelation sum cut at the first lag M >= this x (1 + 2 sum rho)
  double sigmas = 3.0;                   // significance: the two-sided normal tail beyond 3 sd (0.27 %)
  // A DEM count: the window's crossings over the whole run, both ways (CompartmentCounter);
  // absent for a series without them (the flux model, synthetic series): then no
  // far-from-even bound.
  std::optional<double> crossings;
  // Far from even: when the correlation time cannot be measured, a steady window whose every
  // sample lies farther from the even state, and from the run's start, than this many
  // sqrt(crossings) particles (and 3 binomial spreads) is still segregated (segregation.cpp).
  double far_sigmas = 5.0;
  // A DEM count that never moved over a steady window at least this long [s], at the even
  // state within the threshold: no exchange, not segregated (shorter: not resolved).
  double no_exchange_window = 5.0;
  // A deterministic series (the flux model) has no fluctuation to measure: a steady window
  // constant within the threshold is even, not "too short to tell" as a frozen DEM count is.
  bool deterministic = false;
};

// The settings granseg uses for N particles.
inline SegregationSettings segregation_settings_for(double n_total) {
  SegregationSettings s;
  s.particles = n_total;
  return s;
}

enum class SegregationVerdict { segregated, not_segregated, not_resolved };
const char* to_string(SegregationVerdict v);

// Which form of the test decided (segregation.cpp): the block test on a resolved correlation
// time, a window constant within half a particle, the far-from-even bound, a DEM count that
// never moved over a long enough window (no exchange), or one whose run had too few crossings to
// leave the even state's band (slow exchange).
enum class SegregationTest { blocks, constant, far_from_even, no_exchange, slow_exchange };
const char* to_string(SegregationTest t);

// The version of these rules, written into each summary's segregation block: a finished run
// analysed under other rules is analysed again from its time series when it is reused
// (ensemble), so that every table follows one set of rules. Raise it with any change of rule.
// 6 = the rules of 4 again: version 5's "few blocks" (4-9 blocks deciding "segregated" at three
// times the threshold) was withdrawn the same day, since it called slowly wandering even states
// near the critical N segregated (docs/statistics.md). 7 = 6 and slow exchange (a count whose
// run had fewer crossings than 1.5 sqrt N, inside 3 binomial spreads of even over 5 s or more:
// not segregated instead of not resolved). 8 = the rules of 7, raised so that every reused run
// is analysed again from its step times (refresh_segregation's snap): version 7's re-analysis
// read timeseries.csv's 10-digit times and could move a verdict on an integer boundary.
inline constexpr int kSegregationRulesVersion = 8;

struct SegregationResult {
  SegregationVerdict verdict = SegregationVerdict::not_resolved;
  bool segregated = false;    // verdict == segregated
  std::optional<double> eps;  // eps_raw when segregated, 0 when not segregated, absent when not resolved
  double eps_raw = 0.0;       // mean |eps_1| over the steady window, whatever the verdict
  double eps_raw_stderr = 0.0;  // its standard error (blocks; see segregation.cpp)
  double eps1_mean = 0.0;       // mean of the signed eps_1 over the steady window (the test statistic)
  double eps1_mean_stderr = 0.0;  // its block standard error
  double eps_fluctuation = 0.0;   // standard deviation of eps_1 over the steady window
  // Integrated autocorrelation time of eps_1 over the steady window [s]: (dt/2)(1 + 2 sum rho_k),
  // which for an exponential autocorrelation is its decay time. correlation_time_resolved is
  // false when the autocorrelation sum never settled within half the window: the value is then
  // only what the window shows (a lower bound in practice) and the verdict is not resolved.
  double correlation_time = 0.0;
  bool correlation_time_resolved = false;
  std::size_t blocks = 0;        // blocks in the steady window
  double block_length = 0.0;     // [s]
  double even_floor = 0.0;       // 1/(2 sqrt N), the even state's binomial fluctuation (0 without N)
  double threshold = 0.0;        // |eps1_mean| above this is segregation (when resolved)
  SegregationTest test = SegregationTest::blocks;
  // Far from even: over the steady window, the least of eps_1 and of eps_1 - eps_1(t_0), on m's
  // side; and max(far_sigmas sqrt(crossings) / N, sigmas / (2 sqrt N)), which it must exceed
  // (both 0 for a constant window or without crossings).
  double least_distance = 0.0;
  double far_threshold = 0.0;
  std::string reason;            // why not resolved; empty otherwise
  std::optional<double> tau;     // waiting time [s]; segregated runs whose level was reached
  bool tau_censored = false;     // segregated, but the level was never reached before the end
  std::optional<double> tau_lower_bound;  // when censored: the run's end - tau_window/2
  double steady_start = 0.0;     // start of the steady window [s]
  double run_end = 0.0;          // last sample time [s]
  // Change of |eps_1| across the steady window, from a least-squares line through it; and
  // whether that change exceeds change_tolerance x eps (segregated runs only): then the run
  // ended before a plateau, eps is a lower bound and tau is not yet the waiting time.
  double steady_drift = 0.0;
  bool still_changing = false;
  // How fast the run develops, whatever the verdict: the first time the centred tau_window mean
  // of |eps_1| reaches each of kDevelopmentLevels (the tau rule at a fixed level, e.g. the
  // SJ-10 flight's "segregation appears"); empty when never (then at least the run's end -
  // tau_window/2).
  std::vector<std::optional<double>> development;
};

// The fixed levels of SegregationResult::development.
inline constexpr double kDevelopmentLevels[] = {0.1, 0.2, 0.3};

// t: sample times (increasing, not necessarily uniform); eps1: eps_1 at those times.
SegregationResult analyze_segregation(std::span<const double> t, std::span<const double> eps1,
                                      const SegregationSettings& settings = {});

// The tau rule at any level: the first time the mean of abs_eps over the centred window
// [t - window/2, t + window/2] reaches `level` (the window shrinks symmetrically near the start
// and is used up to window/2 before the end); empty when never. tau is this at tau_level x eps.
std::optional<double> first_time_window_mean_reaches(std::span<const double> t, std::span<const double> abs_eps,
                                                     double level, double window);

// Time average of the piecewise-linear y over [from, to], clipped to the samples' span.
// Throws std::invalid_argument for no samples or an interval outside them.
double time_average(std::span<const double> t, std::span<const double> y, double from, double to);

// The result as summary.json writes it, with the definition spelled out.
nlohmann::json segregation_json(const SegregationResult& r);

}  // namespace granseg
