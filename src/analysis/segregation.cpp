#include "analysis/segregation.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

// granseg's segregation measures (physics-brief section 5). The paper defines none, so the
// choices are all here:
//
// * Averages are time-weighted (trapezoid rule on the samples), not plain sample means, so a
//   run written at a non-uniform interval (a denser burst, a restart) is not biased towards
//   the densely sampled stretch. For uniform sampling they equal the sample mean up to the
//   half weights of the two end samples.
//
// * Steady part: the samples with t >= t_end - steady_fraction (t_end - t_0). If that leaves
//   a single sample, the sample before it is taken in as well, so that the mean and the
//   fluctuation always cover a time interval. steady_start is the time of the first sample
//   used, i.e. the start of the interval the steady averages actually cover.
//
// * Criterion "segregated": |time mean of the signed eps_1| > 3 * (time standard deviation of
//   eps_1) over the steady part, and eps_raw > 0. A segregated state sits at one sign with
//   noise small against its offset; an even state fluctuates around 0, where the mean of the
//   signed series stays inside its standard deviation, even though the mean of |eps_1| (the
//   eps_raw reported) is positive, of order the fluctuation. Using the signed mean rather
//   than eps_raw is what separates the two. A noise-free segregated run (fluctuation 0) counts
//   as segregated as long as eps_raw exceeds min_eps (half a particle, 0.5/N, in granseg's
//   runs: segregation_settings_for).
//
// * tau: the first time t at which the time average of |eps_1| over [max(t_0, t - tau_window),
//   t] reaches tau_level * eps. |eps_1| is taken as piecewise linear between samples (the same
//   interpolant the trapezoid rule integrates); the window average is evaluated at the
//   sample times and the crossing is placed by linear interpolation between the last sample
//   below and the first at or above the level. If the level is never reached, tau is the
//   last sample time.
//
// * Still changing: a least-squares line through |eps_1| over the steady part, weighted like
//   the means; its rise across the part is steady_drift. A segregated run whose drift exceeds
//   change_tolerance (10 %) of eps has not reached its plateau: the "steady" eps is then a
//   lower bound, and tau is where the averaged curve crossed 90 % of it, not the waiting time.

namespace granseg {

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
}

// Integral of the linear interpolant of y over [t[j], x], x in [t[j], t[j+1]].
double partial_segment(std::span<const double> t, std::span<const double> y, std::size_t j, double x) {
  const double h = x - t[j];
  if (h <= 0.0) return 0.0;
  const double yx = y[j] + (y[j + 1] - y[j]) * (h / (t[j + 1] - t[j]));
  return 0.5 * h * (y[j] + yx);
}

double find_tau(std::span<const double> t, std::span<const double> abs_eps, double level, double window) {
  const std::size_t n = t.size();
  // prefix[i] = integral of |eps_1| from t_0 to t_i, so any window integral costs O(1).
  std::vector<double> prefix(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    prefix[i] = prefix[i - 1] + 0.5 * (t[i] - t[i - 1]) * (abs_eps[i] + abs_eps[i - 1]);
  }
  std::size_t j = 0;  // segment holding the window start; only moves forward, hence O(n) overall
  double prev_avg = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double start = std::max(t[0], t[i] - window);
    while (j + 1 < i && t[j + 1] <= start) ++j;
    const double length = t[i] - start;
    double avg = abs_eps[i];  // a window of zero length (t_0, or tau_window = 0) is the value itself
    if (length > 0.0) {
      const double at_start = prefix[j] + partial_segment(t, abs_eps, j, start);
      avg = (prefix[i] - at_start) / length;
    }
    if (avg >= level) {
      if (i == 0 || !(avg > prev_avg)) return t[i];
      return t[i - 1] + (level - prev_avg) / (avg - prev_avg) * (t[i] - t[i - 1]);
    }
    prev_avg = avg;
  }
  return t[n - 1];
}

}  // namespace

SegregationResult analyze_segregation(std::span<const double> t, std::span<const double> eps1,
                                      const SegregationSettings& settings) {
  validate(t, eps1, settings);
  const std::size_t n = t.size();
  const double t0 = t[0];
  const double t_end = t[n - 1];
  const double threshold = t_end - settings.steady_fraction * (t_end - t0);

  std::size_t first = n - 1;
  while (first > 0 && t[first - 1] >= threshold) --first;
  if (first == n - 1) first = n - 2;  // keep an interval, see the comment at the top

  std::vector<double> abs_eps(n);
  for (std::size_t i = 0; i < n; ++i) abs_eps[i] = std::abs(eps1[i]);

  // Trapezoid means over [t[first], t_end]; two passes for the variance, which stays accurate
  // when the fluctuation is tiny against the mean (a clean segregated state).
  const double duration = t_end - t[first];
  double int_abs = 0.0;
  double int_signed = 0.0;
  for (std::size_t i = first + 1; i < n; ++i) {
    const double h = 0.5 * (t[i] - t[i - 1]);
    int_abs += h * (abs_eps[i] + abs_eps[i - 1]);
    int_signed += h * (eps1[i] + eps1[i - 1]);
  }
  const double mean_abs = int_abs / duration;
  const double mean_signed = int_signed / duration;
  double int_sq = 0.0;
  for (std::size_t i = first + 1; i < n; ++i) {
    const double a = eps1[i] - mean_signed;
    const double b = eps1[i - 1] - mean_signed;
    int_sq += 0.5 * (t[i] - t[i - 1]) * (a * a + b * b);
  }

  SegregationResult r;
  r.steady_start = t[first];
  r.eps_raw = mean_abs;
  r.eps_fluctuation = std::sqrt(int_sq / duration);
  r.segregated = std::abs(mean_signed) > 3.0 * r.eps_fluctuation && r.eps_raw > settings.min_eps;
  if (!r.segregated) return r;

  // Weighted least squares of |eps_1| against t over the steady part (trapezoid weights).
  double sw = 0.0, st = 0.0, sa = 0.0;
  for (std::size_t i = first; i < n; ++i) {
    const double w = 0.5 * ((i > first ? t[i] - t[i - 1] : 0.0) + (i + 1 < n ? t[i + 1] - t[i] : 0.0));
    sw += w;
    st += w * t[i];
    sa += w * abs_eps[i];
  }
  const double tm = st / sw, am = sa / sw;
  double stt = 0.0, sta = 0.0;
  for (std::size_t i = first; i < n; ++i) {
    const double w = 0.5 * ((i > first ? t[i] - t[i - 1] : 0.0) + (i + 1 < n ? t[i + 1] - t[i] : 0.0));
    stt += w * (t[i] - tm) * (t[i] - tm);
    sta += w * (t[i] - tm) * (abs_eps[i] - am);
  }
  r.steady_drift = stt > 0.0 ? sta / stt * duration : 0.0;

  r.eps = r.eps_raw;
  r.still_changing = std::abs(r.steady_drift) > settings.change_tolerance * r.eps;
  r.tau = find_tau(t, abs_eps, settings.tau_level * r.eps, settings.tau_window);
  return r;
}

nlohmann::json segregation_json(const SegregationResult& r) {
  nlohmann::json g;
  g["segregated"] = r.segregated;
  g["eps"] = r.eps;
  g["eps_raw"] = r.eps_raw;
  g["eps_fluctuation"] = r.eps_fluctuation;
  g["tau"] = r.tau ? nlohmann::json(*r.tau) : nlohmann::json(nullptr);
  g["steady_start"] = r.steady_start;
  g["steady_drift"] = r.steady_drift;
  g["still_changing"] = r.still_changing;
  g["definition"] =
      "eps = mean |eps_1| over the last quarter; tau = first time the 5 s sliding mean of |eps_1| reaches "
      "0.9 eps; segregated when |mean eps_1| over the last quarter exceeds 3 standard deviations of eps_1 there "
      "and half a particle (0.5/N); still_changing when a line fitted to |eps_1| over the last quarter rises or "
      "falls by more than 0.1 eps across it (no plateau yet: eps is a lower bound, tau not yet the waiting time)";
  return g;
}

}  // namespace granseg
