#include "analysis/segregation.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/block_average.hpp"

// granseg's segregation measures (physics-brief section 5). The paper defines none, so the
// choices are all here:
//
// * eps_raw is time-weighted (trapezoid rule on the samples), so a run written at a non-uniform
//   interval is not biased towards a densely sampled stretch.
//
// * Steady window: the samples with t >= t_end - steady_fraction (t_end - t_0); if that leaves a
//   single sample, the one before it as well. steady_start is the first sample used.
//
// * The test against the even state. In the even state eps_1 fluctuates about 0, so the
//   statistic is m, the mean of the signed eps_1 over the steady window (eps_raw, the mean of
//   |eps_1|, is positive even then). eps_1 is strongly correlated in time, so m's standard
//   error is not sd / sqrt(samples):
//     1. the window is resampled on a uniform grid of as many points (linear interpolation; the
//        identity for uniformly written runs);
//     2. the integrated autocorrelation of eps_1 there, g = 1 + 2 sum_{k=1..M} rho_k (in samples),
//        with the sum cut at the first M >= sokal_window x g(M) (Sokal's automatic window); no
//        such M within half the window = the correlation time is not resolved;
//        correlation_time = g dt / 2 (the decay time of an exponential autocorrelation);
//     3. blocks of block_correlation_times correlation times; the standard errors of m and of
//        eps_raw are the spread of the block means / sqrt(blocks); fewer than min_blocks blocks
//        = not resolved (the run is too short to tell);
//     4. segregated when |m| exceeds the threshold max(t x SE(m), sigmas x 1/(2 sqrt N), 0.5/N),
//        with t the Student-t quantile (blocks - 1 degrees of freedom) of the two-sided normal
//        probability beyond `sigmas` standard deviations (3: 0.27 %). The floor 1/(2 sqrt N) is
//        the even state's own binomial fluctuation (N independent particles): an offset within
//        3 of them is not called segregation however small its standard error, and half a
//        particle (0.5/N) is below what a count can show.
//   A window whose eps_1 varies by no more than half a particle (sd <= 0.5/N; exactly constant
//   without N) has nothing to correlate: correlation time 0, standard errors the sd itself. It
//   is segregated when |m| exceeds the threshold; below it, a deterministic series (the flux
//   model at its fixed point) is not segregated, and so is a DEM count that never moved over a
//   steady window of at least no_exchange_window (5 s; the same count at every sample): the
//   compartments do not exchange (the bed with gravity below lift-off, whose particles never
//   reach the window) and stay at the even state within the threshold (test = "no_exchange").
//   What that shows is bounded by the window: no net crossing in D seconds puts the exchange
//   rate below about 3/D per second (95 %), which over a run much longer than D could still
//   segregate; the study that relies on it says why none is expected (fig10b: Gamma < 1 with
//   gravity). A shorter window that never moved (a run far too short) is not resolved.
//   Slow exchange (a DEM count, rules 7): a window that the tests above leave not resolved is
//   not segregated when it lasts no_exchange_window or more, every sample lies within the floor
//   sigmas / (2 sqrt N) of even, and the run's crossings are fewer than that floor's count of
//   particles (1.5 sqrt N: 73.5 at N = 2400): transfers alone could not have carried the count
//   out of the band, so the run shows the even state and an exchange rate of C / T (test =
//   "slow_exchange"). Like no exchange it is bounded by the run: a far longer one could still
//   segregate (the window far above the bed with gravity: fig10b, fig12).
//   Far from even (a DEM count whose crossings are known): when steps 2-3 cannot be done
//   (the autocorrelation does not settle, or fewer than min_blocks blocks fit) the run is still
//   segregated if every sample of the window lies on m's side farther than
//   max(far_sigmas sqrt(C) / N, sigmas / (2 sqrt N)) from the even state and from the run's
//   first sample, C the window's crossings over the whole run (both ways). Without a drift
//   away from even, the count moves only by the imbalance of its crossings: after C of them,
//   a random walk whose net displacement has a standard deviation of sqrt(C) particles (less
//   with a restoring drift), and by the reflection principle it passes 5 sqrt(C) at any time
//   with probability below 2 x 2.9e-7. A count that stays farther than that from where it
//   started was driven there: the even state is unstable, which is segregation. This is the
//   strongly segregated run whose eps_1 sits near 0.39 and drifts slowly over the window (the
//   SJ-10 design's confirmations: 3000 crossings in the window, sqrt(12000) = 110 particles
//   over the run against a transfer of 1100), whose autocorrelation does not settle within
//   half the window. Slow wandering of a critical even state cannot pass it: its excursions
//   are made of the same crossings (fluctuation-dissipation: var = F tau_c / N^2). Crossings
//   in bursts (clusters) inflate the walk's variance; 5 leaves a factor 2.8 at 3 sigma. The
//   standard errors are then the window's sd (a lower bound: the correlation may be as long
//   as the window), test = "far_from_even".
//   Not resolved: eps and tau absent; eps_raw, its error and the correlation time still given.
//
// * tau (segregated runs): the first time t at which the time average of |eps_1| over the
//   centred window [t - h, t + h], h = tau_window/2, reaches tau_level x eps. Within h of the
//   start the window shrinks symmetrically to [t_0, 2t - t_0], so it stays centred on t; the
//   average is evaluated only up to t_end - h, the last time the whole window lies in the run
//   (a window shrunk at the end would follow the last samples' noise). |eps_1| is piecewise
//   linear between samples (the interpolant the trapezoid rule integrates); the average is
//   evaluated at the sample times and the crossing placed by linear interpolation. A centred
//   window has no lag on a linear rise (a trailing one lags by half its length); a step at t_s
//   (beyond h from the start) gives t_s + (tau_level - 1/2) tau_window. Never reached: tau is
//   censored, absent, with tau_lower_bound = t_end - h (the averaged curve stayed below the
//   level wherever it is known; a longer run could place the crossing anywhere after that).
//
// * still_changing: a least-squares line through |eps_1| over the steady window, weighted like
//   the means; its rise across the window is steady_drift. A segregated run whose drift exceeds
//   change_tolerance (10 %) of eps has not reached its plateau: eps is a lower bound, and tau is
//   where the averaged curve crossed 90 % of it, not yet the waiting time.

namespace granseg {

const char* to_string(SegregationTest t) {
  switch (t) {
    case SegregationTest::blocks: return "blocks";
    case SegregationTest::constant: return "constant";
    case SegregationTest::far_from_even: return "far_from_even";
    case SegregationTest::no_exchange: return "no_exchange";
    case SegregationTest::slow_exchange: return "slow_exchange";
  }
  return "?";
}

const char* to_string(SegregationVerdict v) {
  switch (v) {
    case SegregationVerdict::segregated: return "segregated";
    case SegregationVerdict::not_segregated: return "not segregated";
    case SegregationVerdict::not_resolved: return "not resolved";
  }
  return "?";
}

namespace {

void validate(std::span<const double> t, std::span<const double> eps1, const SegregationSettings& s) {
  if (t.size() != eps1.size()) {
    throw std::invalid_argument("analyze_segregation: t and eps1 differ in size (" + std::to_string(t.size()) +
                                " vs " + std::to_string(eps1.size()) + ")");
  }
  if (t.size() < 2) {
    throw std::invalid_argument("analyze_segregation: need at least 2 samples, got " + std::to_string(t.size()));
  }
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i]) || !std::isfinite(eps1[i])) {
      throw std::invalid_argument("analyze_segregation: non-finite t or eps1 at sample " + std::to_string(i));
    }
    if (i > 0 && !(t[i] > t[i - 1])) {
      throw std::invalid_argument("analyze_segregation: t must be strictly increasing, but t[" +
                                  std::to_string(i) + "] = " + std::to_string(t[i]) + " <= t[" +
                                  std::to_string(i - 1) + "] = " + std::to_string(t[i - 1]));
    }
  }
  if (!(s.steady_fraction > 0.0 && s.steady_fraction <= 1.0)) {
    throw std::invalid_argument("analyze_segregation: steady_fraction must be in (0, 1], got " +
                                std::to_string(s.steady_fraction));
  }
  if (!(s.tau_window >= 0.0) || !std::isfinite(s.tau_window)) {
    throw std::invalid_argument("analyze_segregation: tau_window must be finite and >= 0, got " +
                                std::to_string(s.tau_window));
  }
  if (!(s.tau_level > 0.0 && s.tau_level <= 1.0)) {
    throw std::invalid_argument("analyze_segregation: tau_level must be in (0, 1], got " +
                                std::to_string(s.tau_level));
  }
  if (!(s.particles >= 0.0) || !(s.block_correlation_times > 0.0) || s.min_blocks < 2 || !(s.sokal_window > 0.0) ||
      !(s.sigmas > 0.0) || !(s.far_sigmas > 0.0) || !(s.no_exchange_window >= 0.0) ||
      (s.crossings && !(*s.crossings >= 0.0))) {
    throw std::invalid_argument("analyze_segregation: particles >= 0, block_correlation_times > 0, min_blocks >= 2, "
                                "sokal_window > 0, sigmas > 0, far_sigmas > 0, no_exchange_window >= 0 and crossings >= 0 are required");
  }
}

// Integral of the piecewise-linear y from t[0] to x (x in [t[0], t[n-1]]); prefix[i] is the
// integral up to t[i].
double integral_to(std::span<const double> t, std::span<const double> y, const std::vector<double>& prefix, double x) {
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  std::size_t j = static_cast<std::size_t>(it - t.begin());
  if (j == 0) return 0.0;
  if (j >= t.size()) return prefix.back();
  --j;  // t[j] <= x < t[j+1]
  const double h = x - t[j];
  const double yx = y[j] + (y[j + 1] - y[j]) * (h / (t[j + 1] - t[j]));
  return prefix[j] + 0.5 * h * (y[j] + yx);
}

// The steady window on a uniform grid of as many points (linear interpolation).
std::vector<double> uniform_resample(std::span<const double> t, std::span<const double> y, std::size_t first) {
  const std::size_t n = t.size() - first;
  const double t0 = t[first], t1 = t[t.size() - 1];
  std::vector<double> out(n);
  std::size_t j = first;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = i + 1 == n ? t1 : t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(n - 1);
    while (j + 2 < t.size() && t[j + 1] <= x) ++j;
    const double f = std::clamp((x - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0);
    out[i] = y[j] + (y[j + 1] - y[j]) * f;
  }
  return out;
}

struct Autocorrelation {
  double inefficiency = 1.0;  // g = 1 + 2 sum rho_k, in samples
  bool resolved = false;
};

// Sokal's automatic window on the sample autocorrelation of x (variance > 0).
Autocorrelation integrated_autocorrelation(const std::vector<double>& x, double c) {
  const std::size_t n = x.size();
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = x[i] - mean;
  double c0 = 0.0;
  for (double v : d) c0 += v * v;
  Autocorrelation a;
  double g = 1.0;
  for (std::size_t m = 1; m <= n / 2; ++m) {
    double cm = 0.0;
    for (std::size_t i = 0; i + m < n; ++i) cm += d[i] * d[i + m];
    g += 2.0 * cm / c0;
    if (static_cast<double>(m) >= c * g) {
      a.inefficiency = std::max(g, 1.0 / static_cast<double>(n));
      a.resolved = true;
      return a;
    }
  }
  a.inefficiency = std::max(g, 1.0);
  return a;
}

double standard_deviation(const std::vector<double>& x) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / static_cast<double>(x.size()));
}

// The test against the even state (steps 1-4 at the top) into r.
void test_against_even_state(std::span<const double> t, std::span<const double> eps1, std::size_t first,
                             const SegregationSettings& s, SegregationResult& r) {
  const std::vector<double> x = uniform_resample(t, eps1, first);
  const std::size_t n = x.size();
  // A window long enough to read a count that (nearly) does not move as the compartments'
  // exchange: the nominal window, so that the last quarter of a 20 s run whose last step falls
  // a fraction of a step before 20 s still counts as 5 s (half a sample interval of slack).
  const double nominal = s.steady_fraction * (t[t.size() - 1] - t[0]);
  const double sample = (t[t.size() - 1] - t[0]) / static_cast<double>(t.size() - 1);
  const bool long_enough = nominal + 0.5 * sample >= s.no_exchange_window;
  const double dt = (t[t.size() - 1] - t[first]) / static_cast<double>(n - 1);
  std::vector<double> ax(n);
  for (std::size_t i = 0; i < n; ++i) ax[i] = std::abs(x[i]);
  r.eps_fluctuation = standard_deviation(x);
  r.even_floor = s.particles > 0.0 ? even_state_fluctuation(s.particles) : 0.0;
  const double half_particle = s.particles > 0.0 ? 0.5 / s.particles : 0.0;
  double sum = 0.0;
  for (double v : x) sum += v;
  r.eps1_mean = sum / static_cast<double>(n);

  if (r.eps_fluctuation <= std::max(half_particle, 1e-12 * std::abs(r.eps1_mean))) {
    // Nothing to correlate: the window is constant to within half a particle.
    r.test = SegregationTest::constant;
    r.correlation_time = 0.0;
    r.correlation_time_resolved = true;
    r.blocks = n;
    r.block_length = dt;
    r.eps1_mean_stderr = r.eps_fluctuation;
    r.eps_raw_stderr = standard_deviation(ax);
    r.threshold = std::max({s.sigmas * r.eps1_mean_stderr, s.sigmas * r.even_floor, half_particle});
    // No exchange needs the count itself unchanged at every sample (not merely within half a
    // particle), over the nominal window.
    const double window = t[t.size() - 1] - t[first];
    const bool unchanged =
        std::all_of(eps1.begin() + static_cast<std::ptrdiff_t>(first), eps1.end(), [&](double v) { return v == eps1[first]; });
    if (!s.deterministic && !(std::abs(r.eps1_mean) > r.threshold) && unchanged && long_enough) {
      r.test = SegregationTest::no_exchange;
    } else if (!s.deterministic && !(std::abs(r.eps1_mean) > r.threshold)) {
      r.reason = fmt::format("eps_1 does not change over the steady window ({:.3g} s) by more than half a particle: nothing "
                             "to measure its fluctuation with; run longer (a steady window of {:.3g} s or more with "
                             "no crossing is read as no exchange)",
                             window, s.no_exchange_window);
    }
  } else {
    const Autocorrelation ac = integrated_autocorrelation(x, s.sokal_window);
    r.correlation_time = 0.5 * ac.inefficiency * dt;
    r.correlation_time_resolved = ac.resolved;
    const auto length = static_cast<std::size_t>(std::ceil(s.block_correlation_times * 0.5 * ac.inefficiency));
    const std::size_t b = std::max<std::size_t>(1, length);
    r.blocks = n / b;
    r.block_length = static_cast<double>(b) * dt;
    if (r.blocks >= 2) {
      // The last blocks x b samples; the few left over at the window's start are dropped.
      std::vector<double> signed_means, abs_means;
      for (std::size_t k = 0; k < r.blocks; ++k) {
        double ss = 0.0, sa = 0.0;
        for (std::size_t i = n - (k + 1) * b; i < n - k * b; ++i) ss += x[i], sa += ax[i];
        signed_means.push_back(ss / static_cast<double>(b));
        abs_means.push_back(sa / static_cast<double>(b));
      }
      r.eps1_mean_stderr = block_mean(signed_means).standard_error;
      r.eps_raw_stderr = block_mean(abs_means).standard_error;
    } else {
      // The window is shorter than one block: its mean is as uncertain as one sample.
      r.eps1_mean_stderr = r.eps_fluctuation;
      r.eps_raw_stderr = standard_deviation(ax);
    }
    const double tail = boost::math::cdf(boost::math::complement(boost::math::normal(), s.sigmas));
    const double t_quantile =
        r.blocks >= 2
            ? boost::math::quantile(boost::math::complement(
                  boost::math::students_t(static_cast<double>(r.blocks - 1)), tail))
            : s.sigmas;
    r.threshold = std::max({t_quantile * r.eps1_mean_stderr, s.sigmas * r.even_floor, half_particle});
    if (!ac.resolved) {
      r.reason = fmt::format("the autocorrelation of eps_1 does not settle within half the steady window ({:.3g} s): "
                             "the correlation time is at least comparable to the window; run longer",
                             t[t.size() - 1] - t[first]);
    } else if (r.blocks < s.min_blocks) {
      r.reason = fmt::format("the steady window ({:.3g} s) holds {} blocks of {} correlation times ({:.3g} s), fewer "
                             "than {}; run about {:.0f} s or longer",
                             t[t.size() - 1] - t[first], r.blocks, s.block_correlation_times, r.block_length,
                             s.min_blocks,
                             static_cast<double>(s.min_blocks) * r.block_length / s.steady_fraction);
    }
    if (s.crossings && s.particles > 0.0) {
      const double side = r.eps1_mean < 0.0 ? -1.0 : 1.0;
      r.least_distance = std::numeric_limits<double>::infinity();
      for (std::size_t i = first; i < eps1.size(); ++i) {
        r.least_distance = std::min({r.least_distance, side * eps1[i], side * (eps1[i] - eps1[0])});
      }
      r.far_threshold = std::max(s.far_sigmas * std::sqrt(std::max(*s.crossings, 1.0)) / s.particles,
                                 s.sigmas * r.even_floor);
      if (!r.reason.empty() && r.least_distance > r.far_threshold) {
        r.test = SegregationTest::far_from_even;
        r.reason.clear();
        r.eps1_mean_stderr = r.eps_fluctuation;
        r.eps_raw_stderr = standard_deviation(ax);
        r.threshold = r.far_threshold;
      }
    }
  }
  // Slow exchange: a DEM count whose crossings over the whole run are fewer than the floor's
  // count of particles (3 binomial spreads, 1.5 sqrt N) cannot have been carried out of that band
  // from an even start; every sample of a long enough window inside it is the even state as far
  // as this run can show (the window far above the bed with gravity, a few crossings a minute).
  if (!r.reason.empty() && !s.deterministic && s.crossings && s.particles > 0.0 && long_enough) {
    const double band = s.sigmas * r.even_floor;
    const bool inside = std::all_of(eps1.begin() + static_cast<std::ptrdiff_t>(first), eps1.end(),
                                    [&](double v) { return std::abs(v) <= band; });
    if (*s.crossings < band * s.particles && inside) {
      r.test = SegregationTest::slow_exchange;
      r.reason.clear();
      // As for far from even: no block errors were possible, so the window's own spread.
      r.eps1_mean_stderr = r.eps_fluctuation;
      r.eps_raw_stderr = standard_deviation(ax);
    }
  }
  if (!r.reason.empty()) {
    r.verdict = SegregationVerdict::not_resolved;
  } else if (r.test == SegregationTest::far_from_even || std::abs(r.eps1_mean) > r.threshold) {
    r.verdict = SegregationVerdict::segregated;
  } else {
    r.verdict = SegregationVerdict::not_segregated;
  }
}

}  // namespace

std::optional<double> first_time_window_mean_reaches(std::span<const double> t, std::span<const double> abs_eps,
                                                     double level, double window) {
  const std::size_t n = t.size();
  if (n == 0) return std::nullopt;
  std::vector<double> prefix(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    prefix[i] = prefix[i - 1] + 0.5 * (t[i] - t[i - 1]) * (abs_eps[i] + abs_eps[i - 1]);
  }
  const double last = t[n - 1] - 0.5 * window;
  double prev_avg = 0.0;
  for (std::size_t i = 0; i < n && t[i] <= last; ++i) {
    const double half = std::min(0.5 * window, t[i] - t[0]);
    double avg = abs_eps[i];  // a window of zero length (t_0, or tau_window = 0) is the value itself
    if (half > 0.0) {
      avg = (integral_to(t, abs_eps, prefix, t[i] + half) - integral_to(t, abs_eps, prefix, t[i] - half)) /
            (2.0 * half);
    }
    if (avg >= level) {
      if (i == 0 || !(avg > prev_avg)) return t[i];
      return t[i - 1] + (level - prev_avg) / (avg - prev_avg) * (t[i] - t[i - 1]);
    }
    prev_avg = avg;
  }
  return std::nullopt;
}

double time_average(std::span<const double> t, std::span<const double> y, double from, double to) {
  if (t.empty() || !(to > from)) throw std::invalid_argument("time_average: needs samples and to > from");
  from = std::max(from, t.front());
  to = std::min(to, t.back());
  if (!(to > from)) throw std::invalid_argument("time_average: the interval lies outside the samples");
  std::vector<double> prefix(t.size(), 0.0);
  for (std::size_t i = 1; i < t.size(); ++i) prefix[i] = prefix[i - 1] + 0.5 * (t[i] - t[i - 1]) * (y[i] + y[i - 1]);
  return (integral_to(t, y, prefix, to) - integral_to(t, y, prefix, from)) / (to - from);
}

SegregationResult analyze_segregation(std::span<const double> t, std::span<const double> eps1,
                                      const SegregationSettings& settings) {
  validate(t, eps1, settings);
  const std::size_t n = t.size();
  const double t0 = t[0];
  const double t_end = t[n - 1];
  const double start = t_end - settings.steady_fraction * (t_end - t0);

  std::size_t first = n - 1;
  while (first > 0 && t[first - 1] >= start) --first;
  if (first == n - 1) first = n - 2;  // keep an interval, see the comment at the top

  std::vector<double> abs_eps(n);
  for (std::size_t i = 0; i < n; ++i) abs_eps[i] = std::abs(eps1[i]);

  const double duration = t_end - t[first];
  double int_abs = 0.0;
  for (std::size_t i = first + 1; i < n; ++i) int_abs += 0.5 * (t[i] - t[i - 1]) * (abs_eps[i] + abs_eps[i - 1]);

  SegregationResult r;
  r.steady_start = t[first];
  r.run_end = t_end;
  r.eps_raw = int_abs / duration;
  for (const double level : kDevelopmentLevels)
    r.development.push_back(first_time_window_mean_reaches(t, abs_eps, level, settings.tau_window));
  test_against_even_state(t, eps1, first, settings, r);
  r.segregated = r.verdict == SegregationVerdict::segregated;
  if (r.verdict == SegregationVerdict::not_segregated) r.eps = 0.0;
  if (!r.segregated) return r;

  // Weighted least squares of |eps_1| against t over the steady window (trapezoid weights).
  const auto weight = [&](std::size_t i) {
    return 0.5 * ((i > first ? t[i] - t[i - 1] : 0.0) + (i + 1 < n ? t[i + 1] - t[i] : 0.0));
  };
  double sw = 0.0, st = 0.0, sa = 0.0;
  for (std::size_t i = first; i < n; ++i) {
    sw += weight(i);
    st += weight(i) * t[i];
    sa += weight(i) * abs_eps[i];
  }
  const double tm = st / sw, am = sa / sw;
  double stt = 0.0, sta = 0.0;
  for (std::size_t i = first; i < n; ++i) {
    stt += weight(i) * (t[i] - tm) * (t[i] - tm);
    sta += weight(i) * (t[i] - tm) * (abs_eps[i] - am);
  }
  r.steady_drift = stt > 0.0 ? sta / stt * duration : 0.0;

  r.eps = r.eps_raw;
  r.still_changing = std::abs(r.steady_drift) > settings.change_tolerance * r.eps_raw;
  r.tau = first_time_window_mean_reaches(t, abs_eps, settings.tau_level * r.eps_raw, settings.tau_window);
  if (!r.tau) {
    r.tau_censored = true;
    r.tau_lower_bound = std::max(t0, t_end - 0.5 * settings.tau_window);
  }
  return r;
}

nlohmann::json segregation_json(const SegregationResult& r) {
  const auto optional = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  nlohmann::json g;
  g["verdict"] = to_string(r.verdict);
  g["segregated"] = r.segregated;
  g["eps"] = optional(r.eps);
  g["eps_raw"] = r.eps_raw;
  g["eps_raw_stderr"] = r.eps_raw_stderr;
  g["eps1_mean"] = r.eps1_mean;
  g["eps1_mean_stderr"] = r.eps1_mean_stderr;
  g["eps_fluctuation"] = r.eps_fluctuation;
  g["correlation_time"] = r.correlation_time;
  g["correlation_time_resolved"] = r.correlation_time_resolved;
  g["blocks"] = r.blocks;
  g["block_length"] = r.block_length;
  g["even_state_fluctuation"] = r.even_floor;
  g["threshold"] = r.threshold;
  g["test"] = to_string(r.test);
  g["least_distance"] = r.least_distance;
  g["far_threshold"] = r.far_threshold;
  g["rules"] = kSegregationRulesVersion;
  nlohmann::json development = nlohmann::json::array();
  for (std::size_t k = 0; k < r.development.size(); ++k)
    development.push_back({{"level", kDevelopmentLevels[k]}, {"time", optional(r.development[k])}});
  g["development"] = development;
  g["not_resolved_reason"] = r.reason.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.reason);
  g["tau"] = optional(r.tau);
  g["tau_censored"] = r.tau_censored;
  g["tau_lower_bound"] = optional(r.tau_lower_bound);
  g["steady_start"] = r.steady_start;
  g["steady_drift"] = r.steady_drift;
  g["still_changing"] = r.still_changing;
  g["definition"] =
      "eps_raw = mean |eps_1| over the last quarter, with its block standard error; test: m = mean eps_1 there, "
      "its standard error from blocks of 5 integrated autocorrelation times (Sokal window); segregated when "
      "|m| > max(t-quantile(blocks-1, 3 sigma two-sided) x SE(m), 3/(2 sqrt N), 0.5/N); when the "
      "autocorrelation does not settle or fewer than 10 blocks fit: segregated (test far_from_even, standard "
      "errors = the window's sd, a lower bound) if every sample of the last quarter lies on one side farther than "
      "max(5 sqrt(C)/N, 3/(2 sqrt N)) from even and from the first sample, C the window's crossings over the "
      "run (more than random crossings can move a count), else not resolved; a DEM count that never moved over a last quarter of 5 s or more, within the "
      "threshold of even: not segregated (test no_exchange), over a shorter one: not resolved; a DEM count not "
      "resolved otherwise whose crossings over the whole run are fewer than 1.5 sqrt(N), with a last quarter of 5 s or "
      "more inside 3/(2 sqrt N) of even: not segregated (test slow_exchange); eps = eps_raw (segregated), 0 (not segregated), null (not resolved); tau = first time the centred 5 s mean of |eps_1| reaches 0.9 eps (segregated only; "
      "the window shrinks symmetrically near the start and is used up to 2.5 s before the end), censored (tau "
      "null, tau_lower_bound = the run's end - 2.5 s) when never reached; still_changing when a line fitted "
      "to |eps_1| over the last quarter rises or falls by more than 0.1 eps across it (eps a lower bound); "
      "development: the first time the centred 5 s mean of |eps_1| reaches 0.1, 0.2 and 0.3, whatever the "
      "verdict (null: not within the run)";
  return g;
}

}  // namespace granseg
