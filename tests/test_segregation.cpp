// The segregation measures (physics-brief section 5) on series whose answer follows from the
// definitions or from the statistics of the noise put in: a tanh rise with noise (tau from the
// analytic curve with the centred window, computed here by brute force), its mirror image, AR(1)
// noise about 0 with short and long correlation times (the false-positive rate of the test, and
// the rate of the old uncorrelated rule on the same series, to show the cases can fail), a step
// to a small plateau (not resolved in a short run, segregated in a long one), a censored rise, a
// ramp, a step (tau = step + (level - 1/2) window), non-uniform sampling, time weighting, and
// bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "analysis/segregation.hpp"

using namespace granseg;

namespace {

// Box-Muller on our own uniform draws: std::normal_distribution is implementation-defined, and
// the noisy cases must see the same numbers with every standard library.
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : gen_(seed) {}
  double operator()(double sd) {
    if (have_spare_) {
      have_spare_ = false;
      return sd * spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log stays finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    have_spare_ = true;
    return sd * r * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  std::mt19937_64 gen_;
  double spare_ = 0.0;
  bool have_spare_ = false;
};

struct Series {
  std::vector<double> t, eps1;
};

// Uniform grid t_i = i * dt, i = 0..n (built from the index, so no drift from summing dt).
std::vector<double> uniform_times(double t_end, double dt) {
  const auto n = static_cast<std::size_t>(std::llround(t_end / dt));
  std::vector<double> t(n + 1);
  for (std::size_t i = 0; i <= n; ++i) t[i] = static_cast<double>(i) * dt;
  return t;
}

double rise(double t) { return 0.2 * (1.0 + std::tanh((t - 100.0) / 15.0)); }

Series noisy_rise(double sign) {
  Series s;
  s.t = uniform_times(300.0, 0.01);
  Gaussian g(20240611);
  for (double ti : s.t) s.eps1.push_back(sign * (rise(ti) + g(0.01)));
  return s;
}

// Average of |rise| over the centred window [t - w/2, t + w/2] cut to [0, 300], by the midpoint
// rule, directly.
double analytic_window_average(double t, double w) {
  const double a = std::max(0.0, t - 0.5 * w), b = std::min(300.0, t + 0.5 * w);
  if (b <= a) return rise(t);
  constexpr int kSteps = 2000;
  const double h = (b - a) / kSteps;
  double sum = 0.0;
  for (int k = 0; k < kSteps; ++k) sum += std::abs(rise(a + (k + 0.5) * h));
  return sum / kSteps;
}

// First t at which the analytic centred 5 s average reaches 0.9 * 0.4: scan, then bisect.
double analytic_tau() {
  const double level = 0.9 * 0.4;
  const double w = 5.0;
  double lo = 0.0;
  double hi = 0.0;
  for (double t = 0.0; t <= 300.0; t += 0.05) {
    if (analytic_window_average(t, w) >= level) {
      hi = t;
      break;
    }
    lo = t;
  }
  EXPECT_GT(hi, 0.0) << "analytic curve never reaches the level";
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (analytic_window_average(mid, w) >= level ? hi : lo) = mid;
  }
  return hi;
}

// AR(1) about 0 with standard deviation sd and correlation time tau (rho_k = exp(-k dt / tau)),
// started from its stationary distribution, sampled every dt over [0, t_end].
Series ar1(double t_end, double dt, double sd, double tau, Gaussian& g) {
  Series s;
  s.t = uniform_times(t_end, dt);
  const double phi = std::exp(-dt / tau), kick = sd * std::sqrt(1.0 - phi * phi);
  double x = g(sd);
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    s.eps1.push_back(x);
    x = phi * x + g(kick);
  }
  return s;
}

// The rule granseg used before: |mean eps_1| over the last quarter beyond 3 standard deviations
// of eps_1 there, blind to the correlation time.
bool uncorrelated_rule_says_segregated(const Series& s) {
  const double start = 0.75 * s.t.back();
  double sum = 0.0, sq = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (s.t[i] < start) continue;
    sum += s.eps1[i];
    sq += s.eps1[i] * s.eps1[i];
    ++n;
  }
  const double mean = sum / static_cast<double>(n);
  return std::abs(mean) > 3.0 * std::sqrt(std::max(0.0, sq / static_cast<double>(n) - mean * mean));
}

Series step_uniform() {
  Series s;
  s.t = uniform_times(200.0, 0.1);
  for (std::size_t i = 0; i < s.t.size(); ++i) s.eps1.push_back(i < 500 ? 0.0 : 0.3);  // t_500 = 50
  return s;
}

// Random spacings in [0.01, 0.19] s, with samples exactly at the step (50) and at the end (200).
Series step_nonuniform() {
  Series s;
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> spacing(0.01, 0.19);
  double t = 0.0;
  bool step_placed = false;
  while (t < 200.0) {
    s.t.push_back(t);
    double next = t + spacing(gen);
    if (!step_placed && next >= 50.0) {
      next = 50.0;
      step_placed = true;
    }
    t = std::min(next, 200.0);
  }
  s.t.push_back(200.0);
  for (double ti : s.t) s.eps1.push_back(ti < 50.0 ? 0.0 : 0.3);
  return s;
}

}  // namespace

TEST(Segregation, NoisyTanhRiseGivesPlateauAndAnalyticTau) {
  const Series s = noisy_rise(+1.0);
  const auto r = analyze_segregation(s.t, s.eps1);
  const double expected_tau = analytic_tau();
  // A centred window has no lag on the (locally linear) rise: the averaged curve crosses its
  // 90 % level within a fraction of a second of the instantaneous 90 % point 100 + 15 atanh(0.8).
  ASSERT_NEAR(expected_tau, 100.0 + 15.0 * std::atanh(0.8), 0.5);

  EXPECT_EQ(r.verdict, SegregationVerdict::segregated);
  EXPECT_TRUE(r.segregated);
  ASSERT_TRUE(r.eps.has_value());
  EXPECT_NEAR(*r.eps, 0.4, 0.005);
  EXPECT_DOUBLE_EQ(*r.eps, r.eps_raw);
  EXPECT_NEAR(r.eps_fluctuation, 0.01, 0.001);  // the noise; the plateau is flat to 1e-7
  // White noise: correlation time of order half a sample, so thousands of samples' worth of
  // blocks, and the standard error of eps_raw about 0.01 / sqrt(7500).
  EXPECT_TRUE(r.correlation_time_resolved);
  EXPECT_LT(r.correlation_time, 0.02);
  EXPECT_GE(r.blocks, 1000u);
  EXPECT_NEAR(r.eps_raw_stderr, 0.01 / std::sqrt(7500.0), 0.5 * 0.01 / std::sqrt(7500.0));
  EXPECT_NEAR(r.steady_start, 225.0, 0.01);
  ASSERT_TRUE(r.tau.has_value());
  EXPECT_FALSE(r.tau_censored);
  EXPECT_NEAR(*r.tau, expected_tau, 0.5);
  EXPECT_FALSE(r.still_changing);  // a plateau: the fitted drift is noise, far below 0.04
  EXPECT_LT(std::abs(r.steady_drift), 0.005);
}

// AR(1) noise about 0 (the even state) whose correlation time, 200 s, exceeds the 75 s steady
// window of a 300 s run: within the window the series sits at a random offset of order its
// standard deviation 0.03 and moves little. Three binomial fluctuations at N = 2400 are 0.031,
// so the floor alone would let about a third through; the old rule, which compares the offset
// with the window's own small spread, calls about half of them segregated. The test must call
// at most 5 % of 200 such series segregated.
TEST(Segregation, SlowAr1NoiseAboutZeroIsRarelyCalledSegregated) {
  Gaussian g(424242);
  int segregated = 0, uncorrelated_rule = 0, not_resolved = 0;
  for (int k = 0; k < 200; ++k) {
    const Series s = ar1(300.0, 0.05, 0.03, 200.0, g);
    const auto r = analyze_segregation(s.t, s.eps1, segregation_settings_for(2400.0));
    segregated += r.segregated ? 1 : 0;
    not_resolved += r.verdict == SegregationVerdict::not_resolved ? 1 : 0;
    uncorrelated_rule += uncorrelated_rule_says_segregated(s) ? 1 : 0;
    EXPECT_EQ(r.eps.has_value(), r.verdict != SegregationVerdict::not_resolved);
    EXPECT_GT(r.eps_raw, 0.0);  // reported whatever the verdict
  }
  RecordProperty("segregated_of_200", segregated);
  RecordProperty("not_resolved_of_200", not_resolved);
  RecordProperty("uncorrelated_rule_of_200", uncorrelated_rule);
  EXPECT_LE(segregated, 10);
  EXPECT_GE(uncorrelated_rule, 40) << "the series should be hard: the rule blind to correlation fails on them";
  EXPECT_GE(not_resolved, 100) << "a window shorter than the correlation time cannot tell";
}

// AR(1) about 0 with a 2 s correlation time in the 150 s window of a 600 s run (75 correlation
// times, 15 blocks), no floor
// (particles unknown): the block test alone must hold its nominal level (0.27 %; at most 5 % of
// 200 allowed for the block-length bias) and resolve most series as not segregated.
TEST(Segregation, FastAr1NoiseAboutZeroIsResolvedAsNotSegregated) {
  Gaussian g(777);
  int segregated = 0, not_segregated = 0, uncorrelated_rule = 0;
  double correlation_time_sum = 0.0;
  for (int k = 0; k < 200; ++k) {
    const Series s = ar1(600.0, 0.05, 0.03, 2.0, g);
    const auto r = analyze_segregation(s.t, s.eps1);
    segregated += r.segregated ? 1 : 0;
    not_segregated += r.verdict == SegregationVerdict::not_segregated ? 1 : 0;
    uncorrelated_rule += uncorrelated_rule_says_segregated(s) ? 1 : 0;
    correlation_time_sum += r.correlation_time;
  }
  RecordProperty("segregated_of_200", segregated);
  RecordProperty("not_segregated_of_200", not_segregated);
  EXPECT_LE(segregated, 10);
  EXPECT_GE(not_segregated, 170);
  // The estimate of the correlation time: 2 s, low by the finite window (mean subtraction) by
  // up to a third.
  EXPECT_NEAR(correlation_time_sum / 200.0, 2.0, 0.7);
  EXPECT_EQ(uncorrelated_rule, 0);  // fast noise is easy for either rule
}

// eps_1 = 0.05 (five binomial fluctuations at N = 2400, small against the paper's 0.3-0.4)
// from t = 10 s on, plus AR(1) noise of 0.01 with a 1 s correlation time. A 20 s run's 5 s
// window holds one block of 5 correlation times: not resolved (the few exceptions are windows
// whose short stretch hides the correlation; they are called segregated, which they are, and
// never not segregated). An 800 s run's 200 s window holds about 40 blocks (the estimated
// correlation time scatters by about 50 % at this length, so fewer than 10 is far off):
// segregated, eps within 3 standard errors of 0.05, tau after the step.
TEST(Segregation, StepToSmallPlateauIsDetectedOnceTheWindowHoldsEnoughCorrelationTimes) {
  Gaussian g(31337);
  int short_not_resolved = 0;
  for (int k = 0; k < 50; ++k) {
    for (const double t_end : {20.0, 800.0}) {
      Series s = ar1(t_end, 0.05, 0.01, 1.0, g);
      for (std::size_t i = 0; i < s.t.size(); ++i) s.eps1[i] += s.t[i] >= 10.0 ? 0.05 : 0.0;
      const auto r = analyze_segregation(s.t, s.eps1, segregation_settings_for(2400.0));
      EXPECT_NE(r.verdict, SegregationVerdict::not_segregated) << "series " << k << ", " << t_end << " s";
      if (t_end < 100.0) {
        if (r.verdict != SegregationVerdict::not_resolved) continue;
        ++short_not_resolved;
        EXPECT_FALSE(r.eps.has_value());
        EXPECT_FALSE(r.tau.has_value());
        EXPECT_FALSE(r.reason.empty());
      } else {
        ASSERT_EQ(r.verdict, SegregationVerdict::segregated) << "series " << k << ": " << r.reason;
        EXPECT_GE(r.blocks, 10u);
        EXPECT_NEAR(*r.eps, 0.05, 3.0 * r.eps_raw_stderr + 0.002);  // + the |.| of noise near 0.05: < 0.001
        ASSERT_TRUE(r.tau.has_value());
        // A step at 10 s: 10 + 0.4 x 5 s; the 5 s mean of the noise (sd about 0.006) is within
        // 0.005 of the 0.045 level, so crossing can wait for a favourable stretch.
        EXPECT_GE(*r.tau, 10.0);
        EXPECT_LE(*r.tau, 25.0);
      }
    }
  }
  RecordProperty("short_not_resolved_of_50", short_not_resolved);
  EXPECT_GE(short_not_resolved, 35);  // about 90 % in a scan of 200 such series
}

// A strongly segregated DEM run whose eps_1 sits near its plateau and drifts slowly (the SJ-10
// design's confirmations, N = 2800: eps_1 ~ -0.39, about 12000 crossings over 600 s): eps_1
// rises as -0.39 (1 + tanh((t - 150)/30))/2 plus AR(1) noise of sd 0.009 with a 300 s
// correlation time, longer than the 150 s window. The block test cannot measure an error;
// 5 sqrt(12000) / 2800 = 0.196 is the far-from-even bound, which the window (|eps_1| >~ 0.36)
// passes: segregated, eps within 4 noise sd of 0.39, tau where the tanh reaches 90 % (150 +
// 30 atanh(0.8) = 183.0 s; the slow noise moves the plateau and so the level: +-25 s covers
// a shift of the plateau by 0.036, four noise sd, at the tanh's slope there). Without the
// crossings (a synthetic series) the same windows are not resolved.
TEST(Segregation, SlowlyDriftingSegregatedCountIsSegregatedFarFromEven) {
  Gaussian g(2800);
  int far = 0;
  for (int k = 0; k < 50; ++k) {
    Series s = ar1(600.0, 0.1, 0.009, 300.0, g);
    for (std::size_t i = 0; i < s.t.size(); ++i) s.eps1[i] += -0.39 * 0.5 * (1.0 + std::tanh((s.t[i] - 150.0) / 30.0));
    SegregationSettings settings = segregation_settings_for(2800.0);
    settings.crossings = 12000.0;
    const auto r = analyze_segregation(s.t, s.eps1, settings);
    ASSERT_EQ(r.verdict, SegregationVerdict::segregated) << "series " << k << ": " << r.reason;
    EXPECT_NEAR(r.far_threshold, 5.0 * std::sqrt(12000.0) / 2800.0, 1e-12);
    if (r.test == SegregationTest::far_from_even) {
      ++far;
      EXPECT_GT(r.least_distance, r.far_threshold);
      EXPECT_DOUBLE_EQ(r.eps1_mean_stderr, r.eps_fluctuation);
      const auto blind = analyze_segregation(s.t, s.eps1, segregation_settings_for(2800.0));
      EXPECT_EQ(blind.verdict, SegregationVerdict::not_resolved) << "series " << k;
    }
    EXPECT_NEAR(*r.eps, 0.39, 4.0 * 0.009);
    ASSERT_TRUE(r.tau.has_value());
    EXPECT_NEAR(*r.tau, 150.0 + 30.0 * std::atanh(0.8), 25.0);
  }
  RecordProperty("far_from_even_of_50", far);
  EXPECT_GE(far, 40) << "most such windows are too short for the block test";
}

// A critical even state: mean 0, wide and slow fluctuations (sd 0.1 = ten binomial spreads at
// N = 2400, correlation times 300-3000 s, longer than the 150 s window of a 600 s run), with the
// crossings fluctuation-dissipation ties to them: for a count moved only by its crossings at a
// rate F each way, var(eps_1) = F tau_c / N^2, so C = 2 F T = 2 sd^2 N^2 T / tau_c (23 000 at
// 3000 s). Its wandering is made of those crossings, so the bound (5 sqrt(C) / N, 0.32 at
// 3000 s) lies beyond 3 sd: at most 1 % of 400 series called segregated by it at each
// correlation time (the window would have to stay 3.2 sd out; a window-sd bound called up to
// 14 % of them segregated at 3000 s).
TEST(Segregation, CriticalEvenStateIsRarelyCalledSegregatedFarFromEven) {
  Gaussian g(3000);
  for (const double tau_c : {300.0, 1000.0, 3000.0}) {
    int far = 0, by_blocks = 0;
    for (int k = 0; k < 400; ++k) {
      const Series s = ar1(600.0, 0.1, 0.1, tau_c, g);
      SegregationSettings settings = segregation_settings_for(2400.0);
      settings.crossings = 2.0 * 0.1 * 0.1 * 2400.0 * 2400.0 * 600.0 / tau_c;
      const auto r = analyze_segregation(s.t, s.eps1, settings);
      far += r.segregated && r.test == SegregationTest::far_from_even ? 1 : 0;
      by_blocks += r.segregated && r.test == SegregationTest::blocks ? 1 : 0;
    }
    RecordProperty("far_from_even_of_400_at_" + std::to_string(static_cast<int>(tau_c)), far);
    // The block test's own false calls on such series (about 2 % at 300 s) are its documented level.
    RecordProperty("blocks_segregated_of_400_at_" + std::to_string(static_cast<int>(tau_c)), by_blocks);
    EXPECT_LE(far, 4) << "tau_c = " << tau_c;
  }
}

// A 5 s run still rising: eps_1 = 0.06 t plus white noise 0.1. eps = mean over [3.75, 5] =
// 0.2625; the centred 5 s window fits in the run up to t = 2.5 s, where it averages [0, 5] to
// 0.15 < 0.9 eps = 0.236, so the level is never reached: tau censored, lower bound 2.5 s, never
// the run's end as a value.
TEST(Segregation, RiseCutOffByTheRunEndGivesACensoredTau) {
  Series s;
  s.t = uniform_times(5.0, 0.001);
  Gaussian g(5);
  for (double t : s.t) s.eps1.push_back(0.06 * t + g(0.1));
  const auto r = analyze_segregation(s.t, s.eps1, segregation_settings_for(2400.0));
  ASSERT_EQ(r.verdict, SegregationVerdict::segregated);
  EXPECT_NEAR(*r.eps, 0.2625, 0.01);
  EXPECT_FALSE(r.tau.has_value());
  EXPECT_TRUE(r.tau_censored);
  ASSERT_TRUE(r.tau_lower_bound.has_value());
  EXPECT_DOUBLE_EQ(*r.tau_lower_bound, 2.5);
  EXPECT_TRUE(r.still_changing);  // 0.075 across the window, 29 % of eps
}

// A run that ends while eps_1 still climbs: a linear ramp 0 -> 0.3 over [0, 300] s. Over the
// last quarter the noise-free ramp has no stationary fluctuation to measure an error with (its
// autocorrelation never decays): not resolved (no crossings given, so no far-from-even bound).
// With white noise of 0.1 on top, the noise sets the errors: segregated, and the fitted line
// rises by 0.001 x 75 = 0.075, 29 % of eps (0.2625): still changing, eps a lower bound.
TEST(Segregation, RampWithoutPlateauIsNotResolvedOrStillChanging) {
  Series s;
  s.t = uniform_times(300.0, 0.1);
  for (double t : s.t) s.eps1.push_back(0.001 * t);
  const auto clean = analyze_segregation(s.t, s.eps1, segregation_settings_for(2400.0));
  EXPECT_EQ(clean.verdict, SegregationVerdict::not_resolved);
  EXPECT_FALSE(clean.correlation_time_resolved);
  EXPECT_NEAR(clean.eps_raw, 0.2625, 1e-9);  // mean of 0.001 t over [225, 300]

  Gaussian g(11);
  for (auto& e : s.eps1) e += g(0.1);
  const auto noisy = analyze_segregation(s.t, s.eps1, segregation_settings_for(2400.0));
  ASSERT_EQ(noisy.verdict, SegregationVerdict::segregated);
  EXPECT_NEAR(*noisy.eps, 0.2625, 0.01);
  EXPECT_NEAR(noisy.steady_drift, 0.075, 0.02);
  EXPECT_TRUE(noisy.still_changing);
}

TEST(Segregation, MirroredRiseGivesSameEpsAndTau) {
  const Series up = noisy_rise(+1.0);
  const Series down = noisy_rise(-1.0);
  const auto ru = analyze_segregation(up.t, up.eps1);
  const auto rd = analyze_segregation(down.t, down.eps1);
  ASSERT_TRUE(rd.segregated);
  ASSERT_TRUE(ru.segregated);
  EXPECT_NEAR(*rd.eps, 0.4, 0.005);
  EXPECT_NEAR(*rd.eps, *ru.eps, 1e-12);
  EXPECT_NEAR(rd.eps1_mean, -ru.eps1_mean, 1e-12);
  EXPECT_NEAR(rd.eps_fluctuation, ru.eps_fluctuation, 1e-12);
  ASSERT_TRUE(rd.tau.has_value());
  ASSERT_TRUE(ru.tau.has_value());
  EXPECT_NEAR(*rd.tau, *ru.tau, 1e-9);
  EXPECT_NEAR(*rd.tau, analytic_tau(), 0.5);
}

TEST(Segregation, WhiteNoiseIsNotSegregatedAndStillReportsEpsRaw) {
  Series s;
  s.t = uniform_times(300.0, 0.01);
  Gaussian g(99);
  const double sd = 0.02;
  for (std::size_t i = 0; i < s.t.size(); ++i) s.eps1.push_back(g(sd));
  const auto r = analyze_segregation(s.t, s.eps1);
  EXPECT_EQ(r.verdict, SegregationVerdict::not_segregated);
  ASSERT_TRUE(r.eps.has_value());
  EXPECT_EQ(*r.eps, 0.0);
  EXPECT_FALSE(r.tau.has_value());
  EXPECT_FALSE(r.tau_censored);
  // Still reported: mean |N(0, sd)| = sd sqrt(2/pi), and the fluctuation sd.
  EXPECT_NEAR(r.eps_raw, sd * std::sqrt(2.0 / std::numbers::pi), 0.1 * sd * std::sqrt(2.0 / std::numbers::pi));
  EXPECT_NEAR(r.eps_fluctuation, sd, 0.05 * sd);
  EXPECT_NEAR(r.eps1_mean_stderr, sd / std::sqrt(7500.0), 0.3 * sd / std::sqrt(7500.0));
}

TEST(Segregation, ConstantSeriesNeedNoCorrelationTime) {
  // Constant off-centre by more than 3 binomial fluctuations (N = 100: 0.15): segregated. Within
  // them (0.1, or exactly even): a deterministic series (the flux model) is not segregated; a
  // DEM count that never moved cannot tell: not resolved.
  const std::vector<double> t = {0.0, 1.0, 2.0, 3.0, 4.0};
  SegregationSettings model = segregation_settings_for(100.0);
  model.deterministic = true;
  for (const auto& settings : {model, segregation_settings_for(100.0)}) {
    EXPECT_EQ(analyze_segregation(t, std::vector<double>(5, 0.2), settings).verdict, SegregationVerdict::segregated);
    const auto zero = analyze_segregation(t, std::vector<double>(5, 0.0), settings);
    EXPECT_EQ(zero.eps_raw, 0.0);
    EXPECT_EQ(zero.correlation_time, 0.0);
    const auto expected = settings.deterministic ? SegregationVerdict::not_segregated : SegregationVerdict::not_resolved;
    EXPECT_EQ(zero.verdict, expected);
    EXPECT_EQ(analyze_segregation(t, std::vector<double>(5, -0.1), settings).verdict, expected);
  }
  // Without N there is no floor: any constant offset is segregation.
  EXPECT_EQ(analyze_segregation(t, std::vector<double>(5, 0.01)).verdict, SegregationVerdict::segregated);
}

// A DEM count frozen at the even state (the bed with gravity below lift-off: no particle
// reaches the window): over a steady window of 5 s or more (a 20 s run) no exchange, not
// segregated, eps 0; over 4 s (a 16 s run) not resolved. Frozen beyond the threshold
// (3 binomial spreads at N = 2400: 0.031; here 1/24): segregated by the constant rule.
TEST(Segregation, ACountFrozenAtEvenOverFiveSecondsIsNoExchange) {
  const auto frozen = [](double t_end, double eps1) {
    Series s;
    s.t = uniform_times(t_end, 0.1);
    s.eps1.assign(s.t.size(), eps1);
    return analyze_segregation(s.t, s.eps1, segregation_settings_for(2400.0));
  };
  const auto long_run = frozen(20.0, 0.0);
  EXPECT_EQ(long_run.verdict, SegregationVerdict::not_segregated);
  EXPECT_EQ(long_run.test, SegregationTest::no_exchange);
  ASSERT_TRUE(long_run.eps.has_value());
  EXPECT_EQ(*long_run.eps, 0.0);
  const auto off_by_ten = frozen(20.0, 10.0 / 2400.0);  // within 0.031
  EXPECT_EQ(off_by_ten.verdict, SegregationVerdict::not_segregated);
  const auto short_run = frozen(16.0, 0.0);
  EXPECT_EQ(short_run.verdict, SegregationVerdict::not_resolved);
  EXPECT_NE(short_run.reason.find("no exchange"), std::string::npos) << short_run.reason;
  const auto beyond = frozen(20.0, 100.0 / 2400.0);
  EXPECT_EQ(beyond.verdict, SegregationVerdict::segregated);
  EXPECT_EQ(beyond.test, SegregationTest::constant);

  // A DEM run's rows fall on whole steps: with the SJ-10 dt a 20 s run ends at 19.99999953 s
  // and its last quarter's samples span 4.95 s; the nominal window (a quarter of the run) is
  // what counts, with half a sample of slack.
  const double dt = 3.41848135926682e-06;
  const auto steps = static_cast<std::uint64_t>(std::llround(20.0 / dt));
  const auto row = static_cast<std::uint64_t>(std::llround(0.1 / dt));
  Series s;
  for (std::uint64_t k = 0; k <= steps; k += row) s.t.push_back(static_cast<double>(k) * dt);
  if (s.t.back() < static_cast<double>(steps) * dt) s.t.push_back(static_cast<double>(steps) * dt);
  s.eps1.assign(s.t.size(), 0.0);
  const auto on_steps = analyze_segregation(s.t, s.eps1, segregation_settings_for(2400.0));
  EXPECT_LT(on_steps.run_end - on_steps.steady_start, 5.0);
  EXPECT_EQ(on_steps.test, SegregationTest::no_exchange) << on_steps.reason;
  // One particle that crossed and came back within the window is exchange: not resolved.
  s.eps1[s.eps1.size() - 10] = 1.0 / 2400.0;
  EXPECT_EQ(analyze_segregation(s.t, s.eps1, segregation_settings_for(2400.0)).verdict,
            SegregationVerdict::not_resolved);
}

// A DEM count that moves by a particle now and then (the window far above the bed with
// gravity: about one crossing a minute). Rules 7: with fewer crossings over the whole run than
// the floor's count, 3 binomial spreads x N = 1.5 sqrt(2400) = 73.5 particles, the count cannot
// have left that band by transfers: over a last quarter of 5 s or more, not segregated (slow
// exchange, eps 0). With 80 crossings the bound says nothing (not resolved, as before); over a
// 4 s window neither (not resolved); the series without crossings neither.
TEST(Segregation, ACountWithFewerCrossingsThanTheFloorsCountIsSlowExchange) {
  const double n = 2400.0;
  Series s;
  s.t = uniform_times(120.0, 0.05);
  s.eps1.assign(s.t.size(), -3.0 / n);
  // Steps of one particle at 95, 101, 108 and 116 s: the count wanders by 1-2 within the window.
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    const double t = s.t[i];
    s.eps1[i] += (t >= 95.0 ? 1.0 : 0.0) / n + (t >= 101.0 ? 1.0 : 0.0) / n - (t >= 108.0 ? 1.0 : 0.0) / n +
                 (t >= 116.0 ? 1.0 : 0.0) / n;
  }
  const auto with_crossings = [&](double c, const Series& series) {
    SegregationSettings settings = segregation_settings_for(n);
    settings.crossings = c;
    return analyze_segregation(series.t, series.eps1, settings);
  };
  const auto slow = with_crossings(22.0, s);
  EXPECT_EQ(slow.verdict, SegregationVerdict::not_segregated) << slow.reason;
  EXPECT_EQ(slow.test, SegregationTest::slow_exchange);
  ASSERT_TRUE(slow.eps.has_value());
  EXPECT_EQ(*slow.eps, 0.0);
  EXPECT_EQ(with_crossings(80.0, s).verdict, SegregationVerdict::not_resolved);
  EXPECT_EQ(analyze_segregation(s.t, s.eps1, segregation_settings_for(n)).verdict, SegregationVerdict::not_resolved);
  Series short_run;
  for (std::size_t i = 0; i < s.t.size() && s.t[i] <= 16.0; ++i) {
    short_run.t.push_back(s.t[i]);
    short_run.eps1.push_back(s.eps1[i] + (s.t[i] >= 13.0 ? 1.0 / n : 0.0));  // a step in its 4 s window
  }
  EXPECT_EQ(with_crossings(5.0, short_run).verdict, SegregationVerdict::not_resolved);
}

TEST(Segregation, StepReachesNinetyPercentWhenTheCentredWindowHoldsNinetyPercentOfIt) {
  const Series s = step_uniform();
  const auto r = analyze_segregation(s.t, s.eps1);
  ASSERT_TRUE(r.segregated);
  EXPECT_NEAR(*r.eps, 0.3, 1e-12);
  EXPECT_NEAR(r.eps_fluctuation, 0.0, 1e-12);
  EXPECT_NEAR(r.steady_start, 150.0, 1e-9);
  ASSERT_TRUE(r.tau.has_value());
  // The window [t - 2.5, t + 2.5] holds 0.3 over t + 2.5 - 50 of its 5 s: 90 % at t = 52.
  EXPECT_NEAR(*r.tau, 50.0 + (0.9 - 0.5) * 5.0, 0.1);
}

// The development times on the step 0 -> 0.3 at t = 50 s: the centred 5 s window holds 0.3 over
// t + 2.5 - 50 of its 5 s, so it reaches L at 50 + (L / 0.3 - 1/2) x 5: 49.17 s for 0.1,
// 50.83 s for 0.2, 52.5 s for 0.3 (the whole window on the plateau). A level above the plateau
// is never reached.
TEST(Segregation, DevelopmentTimesAreTheTauRuleAtFixedLevels) {
  const Series s = step_uniform();
  const auto r = analyze_segregation(s.t, s.eps1);
  ASSERT_EQ(r.development.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(r.development[k].has_value()) << k;
    EXPECT_NEAR(*r.development[k], 50.0 + (kDevelopmentLevels[k] / 0.3 - 0.5) * 5.0, 0.1) << kDevelopmentLevels[k];
  }
  Series low = s;
  for (auto& e : low.eps1) e *= 0.5;  // plateau 0.15: 0.2 and 0.3 never
  const auto q = analyze_segregation(low.t, low.eps1);
  EXPECT_TRUE(q.development[0].has_value());
  EXPECT_FALSE(q.development[1].has_value());
  EXPECT_FALSE(q.development[2].has_value());
}

TEST(Segregation, SettingsChangeWindowAndLevel) {
  const Series s = step_uniform();
  SegregationSettings st;
  st.tau_window = 10.0;
  st.tau_level = 0.7;
  const auto r = analyze_segregation(s.t, s.eps1, st);
  ASSERT_TRUE(r.tau.has_value());
  EXPECT_NEAR(*r.tau, 50.0 + (0.7 - 0.5) * 10.0, 0.1);

  st = {};
  st.steady_fraction = 0.5;
  EXPECT_NEAR(analyze_segregation(s.t, s.eps1, st).steady_start, 100.0, 1e-9);
}

TEST(Segregation, EarlyWindowAveragesOverWhatIsThere) {
  // Segregated from the first interval on: eps_1 = 0 at t_0 = 0, -0.25 from t = 0.1 s. Within
  // 2.5 s of the start the window shrinks to [0, 2t], which averages 0.25 (2t - 0.05) / (2t):
  // 90 % at t = 0.25 s. A window padded with zeros to its full 5 s would give 2.05 s.
  std::vector<double> t = uniform_times(100.0, 0.1);
  std::vector<double> e(t.size(), -0.25);
  e[0] = 0.0;
  const auto r = analyze_segregation(t, e);
  ASSERT_TRUE(r.segregated);
  EXPECT_NEAR(*r.eps, 0.25, 1e-12);
  ASSERT_TRUE(r.tau.has_value());
  EXPECT_NEAR(*r.tau, 0.25, 0.02);  // the crossing is placed linearly between samples 0.1 s apart
}

TEST(Segregation, NonUniformSamplingMatchesUniformForStep) {
  const Series u = step_uniform();
  const Series n = step_nonuniform();
  ASSERT_GT(n.t.size(), 1000u);
  const auto ru = analyze_segregation(u.t, u.eps1);
  const auto rn = analyze_segregation(n.t, n.eps1);
  ASSERT_TRUE(rn.segregated);
  EXPECT_NEAR(*rn.eps, 0.3, 1e-12);
  EXPECT_NEAR(*rn.eps, *ru.eps, 1e-12);
  ASSERT_TRUE(rn.tau.has_value());
  ASSERT_TRUE(ru.tau.has_value());
  EXPECT_NEAR(*rn.tau, *ru.tau, 0.1);
  EXPECT_NEAR(*rn.tau, 52.0, 0.1);
}

TEST(Segregation, SteadyMeansAreTimeWeighted) {
  // Steady part [150, 200]: 0.1 on [150, 175) sampled every 0.01 s, 0.3 on [175, 200] every
  // 1 s. Over time the mean is 0.2; a plain sample mean would give about 0.102, dominated by the
  // dense stretch.
  Series s;
  for (int i = 0; i < 150; ++i) s.t.push_back(i);
  for (int i = 0; i < 2500; ++i) s.t.push_back(150.0 + 0.01 * i);
  for (int i = 175; i <= 200; ++i) s.t.push_back(i);
  for (double ti : s.t) s.eps1.push_back(ti < 175.0 ? 0.1 : 0.3);
  const auto r = analyze_segregation(s.t, s.eps1);
  EXPECT_NEAR(r.steady_start, 150.0, 1e-9);
  EXPECT_NEAR(r.eps_raw, 0.2, 1e-3);
  // The test runs on the uniformly resampled window: mean 0.2, standard deviation 0.1.
  EXPECT_NEAR(r.eps1_mean, 0.2, 2e-3);
  EXPECT_NEAR(r.eps_fluctuation, 0.1, 2e-3);
  // One jump in the window: its autocorrelation never decays, so the test cannot tell.
  EXPECT_EQ(r.verdict, SegregationVerdict::not_resolved);
  EXPECT_FALSE(r.eps.has_value());
  EXPECT_FALSE(r.tau.has_value());
}

TEST(Segregation, InvalidInputThrows) {
  const std::vector<double> t3 = {0.0, 1.0, 2.0};
  const std::vector<double> e3 = {0.1, 0.2, 0.3};
  const std::vector<double> e2 = {0.1, 0.2};
  const std::vector<double> one = {0.0};
  const std::vector<double> none;
  const std::vector<double> repeated = {0.0, 1.0, 1.0};
  const std::vector<double> decreasing = {0.0, 2.0, 1.0};
  const std::vector<double> with_nan = {0.1, std::numeric_limits<double>::quiet_NaN(), 0.3};

  EXPECT_THROW(analyze_segregation(t3, e2), std::invalid_argument);
  EXPECT_THROW(analyze_segregation(one, one), std::invalid_argument);
  EXPECT_THROW(analyze_segregation(none, none), std::invalid_argument);
  EXPECT_THROW(analyze_segregation(repeated, e3), std::invalid_argument);
  EXPECT_THROW(analyze_segregation(decreasing, e3), std::invalid_argument);
  EXPECT_THROW(analyze_segregation(t3, with_nan), std::invalid_argument);

  SegregationSettings bad;
  bad.steady_fraction = 0.0;
  EXPECT_THROW(analyze_segregation(t3, e3, bad), std::invalid_argument);
  bad = {};
  bad.tau_window = -1.0;
  EXPECT_THROW(analyze_segregation(t3, e3, bad), std::invalid_argument);
  bad = {};
  bad.tau_level = 1.5;
  EXPECT_THROW(analyze_segregation(t3, e3, bad), std::invalid_argument);

  // Two samples are enough.
  EXPECT_NO_THROW(analyze_segregation(std::vector<double>{0.0, 1.0}, std::vector<double>{0.2, 0.2}));
}
