// The segregation measures (physics-brief section 5) on series whose answer follows from the
// definitions: a tanh rise with noise (tau from the analytic curve, computed here by brute
// force), its mirror image, pure noise, a step (tau = step + level * window), non-uniform
// sampling, time weighting, and bad input.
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

// Average of |rise| over [max(0, t - w), t] by the midpoint rule, directly.
double analytic_window_average(double t, double w) {
  const double a = std::max(0.0, t - w);
  if (t <= a) return rise(t);
  constexpr int kSteps = 2000;
  const double h = (t - a) / kSteps;
  double sum = 0.0;
  for (int k = 0; k < kSteps; ++k) sum += std::abs(rise(a + (k + 0.5) * h));
  return sum / kSteps;
}

// First t at which the analytic 5 s average reaches 0.9 * 0.4: scan, then bisect.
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
  // The 5 s average lags the curve, whose instantaneous 90 % point is 100 + 15 atanh(0.8).
  ASSERT_GT(expected_tau, 100.0 + 15.0 * std::atanh(0.8));
  ASSERT_LT(expected_tau, 100.0 + 15.0 * std::atanh(0.8) + 5.0);

  EXPECT_TRUE(r.segregated);
  EXPECT_NEAR(r.eps, 0.4, 0.005);
  EXPECT_DOUBLE_EQ(r.eps, r.eps_raw);
  EXPECT_NEAR(r.eps_fluctuation, 0.01, 0.001);  // the noise; the plateau is flat to 1e-7
  EXPECT_NEAR(r.steady_start, 225.0, 0.01);
  ASSERT_TRUE(r.tau.has_value());
  EXPECT_NEAR(*r.tau, expected_tau, 1.0);
  EXPECT_FALSE(r.still_changing);  // a plateau: the fitted drift is noise, far below 0.04
  EXPECT_LT(std::abs(r.steady_drift), 0.005);
}

// A run that ends while eps_1 still climbs: a linear ramp 0 -> 0.3 over [0, 300] s. Over the
// last quarter [225, 300] the fitted line rises by exactly 0.001 * 75 = 0.075, 29 % of eps
// (the quarter's mean, 0.2625): still changing.
TEST(Segregation, RampWithoutPlateauIsFlaggedStillChanging) {
  Series s;
  s.t = uniform_times(300.0, 0.1);
  for (double t : s.t) s.eps1.push_back(0.001 * t);
  const auto r = analyze_segregation(s.t, s.eps1);
  ASSERT_TRUE(r.segregated);
  EXPECT_NEAR(r.eps, 0.2625, 1e-9);  // mean of 0.001 t over [225, 300]
  EXPECT_NEAR(r.steady_drift, 0.075, 1e-9);
  EXPECT_TRUE(r.still_changing);
}

TEST(Segregation, MirroredRiseGivesSameEpsAndTau) {
  const Series up = noisy_rise(+1.0);
  const Series down = noisy_rise(-1.0);
  const auto ru = analyze_segregation(up.t, up.eps1);
  const auto rd = analyze_segregation(down.t, down.eps1);
  EXPECT_TRUE(rd.segregated);
  EXPECT_NEAR(rd.eps, 0.4, 0.005);
  EXPECT_NEAR(rd.eps, ru.eps, 1e-12);
  EXPECT_NEAR(rd.eps_fluctuation, ru.eps_fluctuation, 1e-12);
  ASSERT_TRUE(rd.tau.has_value());
  ASSERT_TRUE(ru.tau.has_value());
  EXPECT_NEAR(*rd.tau, *ru.tau, 1e-9);
  EXPECT_NEAR(*rd.tau, analytic_tau(), 1.0);
}

TEST(Segregation, PureNoiseIsNotSegregated) {
  Series s;
  s.t = uniform_times(300.0, 0.01);
  Gaussian g(99);
  const double sd = 0.02;
  for (std::size_t i = 0; i < s.t.size(); ++i) s.eps1.push_back(g(sd));
  const auto r = analyze_segregation(s.t, s.eps1);
  EXPECT_FALSE(r.segregated);
  EXPECT_EQ(r.eps, 0.0);
  EXPECT_FALSE(r.tau.has_value());
  // Still reported: mean |N(0, sd)| = sd sqrt(2/pi), and the fluctuation sd.
  EXPECT_NEAR(r.eps_raw, sd * std::sqrt(2.0 / std::numbers::pi), 0.1 * sd * std::sqrt(2.0 / std::numbers::pi));
  EXPECT_NEAR(r.eps_fluctuation, sd, 0.05 * sd);
}

TEST(Segregation, ZeroSeriesIsNotSegregated) {
  const std::vector<double> t = {0.0, 1.0, 2.0, 3.0};
  const std::vector<double> e = {0.0, 0.0, 0.0, 0.0};
  const auto r = analyze_segregation(t, e);
  EXPECT_FALSE(r.segregated);
  EXPECT_EQ(r.eps, 0.0);
  EXPECT_EQ(r.eps_raw, 0.0);
  EXPECT_FALSE(r.tau.has_value());
}

TEST(Segregation, StepReachesNinetyPercentAfterNinetyPercentOfTheWindow) {
  const Series s = step_uniform();
  const auto r = analyze_segregation(s.t, s.eps1);
  EXPECT_TRUE(r.segregated);
  EXPECT_NEAR(r.eps, 0.3, 1e-12);
  EXPECT_NEAR(r.eps_fluctuation, 0.0, 1e-12);
  EXPECT_NEAR(r.steady_start, 150.0, 1e-9);
  ASSERT_TRUE(r.tau.has_value());
  EXPECT_NEAR(*r.tau, 50.0 + 0.9 * 5.0, 0.1);
}

TEST(Segregation, SettingsChangeWindowAndLevel) {
  const Series s = step_uniform();
  SegregationSettings st;
  st.tau_window = 10.0;
  st.tau_level = 0.5;
  const auto r = analyze_segregation(s.t, s.eps1, st);
  ASSERT_TRUE(r.tau.has_value());
  EXPECT_NEAR(*r.tau, 50.0 + 0.5 * 10.0, 0.1);

  st = {};
  st.steady_fraction = 0.5;
  EXPECT_NEAR(analyze_segregation(s.t, s.eps1, st).steady_start, 100.0, 1e-9);
}

TEST(Segregation, EarlyWindowAveragesOverWhatIsThere) {
  // Segregated from the first interval on: eps_1 = 0 at t_0 = 0, -0.25 from t = 0.1 s. Over
  // [t_0, t] the trapezoid average of |eps_1| is 0.25 (t - 0.05) / t, which reaches 90 % at
  // t = 0.5 s; a window padded with zeros to its full 5 s would give 0.05 + 4.5 = 4.55 s.
  std::vector<double> t = uniform_times(100.0, 0.1);
  std::vector<double> e(t.size(), -0.25);
  e[0] = 0.0;
  const auto r = analyze_segregation(t, e);
  EXPECT_TRUE(r.segregated);
  EXPECT_NEAR(r.eps, 0.25, 1e-12);
  ASSERT_TRUE(r.tau.has_value());
  EXPECT_NEAR(*r.tau, 0.5, 1e-6);

  // Constant from the start: the zero-length window at t_0 is the value itself, so tau = t_0.
  std::fill(e.begin(), e.end(), 0.25);
  const auto rc = analyze_segregation(t, e);
  ASSERT_TRUE(rc.tau.has_value());
  EXPECT_NEAR(*rc.tau, 0.0, 1e-12);
}

TEST(Segregation, NonUniformSamplingMatchesUniformForStep) {
  const Series u = step_uniform();
  const Series n = step_nonuniform();
  ASSERT_GT(n.t.size(), 1000u);
  const auto ru = analyze_segregation(u.t, u.eps1);
  const auto rn = analyze_segregation(n.t, n.eps1);
  EXPECT_TRUE(rn.segregated);
  EXPECT_NEAR(rn.eps, 0.3, 1e-12);
  EXPECT_NEAR(rn.eps, ru.eps, 1e-12);
  ASSERT_TRUE(rn.tau.has_value());
  ASSERT_TRUE(ru.tau.has_value());
  EXPECT_NEAR(*rn.tau, *ru.tau, 0.1);
  EXPECT_NEAR(*rn.tau, 54.5, 0.1);
}

TEST(Segregation, SteadyMeansAreTimeWeighted) {
  // Steady part [150, 200]: 0.1 on [150, 175) sampled every 0.01 s, 0.3 on [175, 200] every
  // 1 s. Over time the mean is 0.2 and the standard deviation 0.1; a plain sample mean would
  // give about 0.102, dominated by the dense stretch.
  Series s;
  for (int i = 0; i < 150; ++i) s.t.push_back(i);
  for (int i = 0; i < 2500; ++i) s.t.push_back(150.0 + 0.01 * i);
  for (int i = 175; i <= 200; ++i) s.t.push_back(i);
  for (double ti : s.t) s.eps1.push_back(ti < 175.0 ? 0.1 : 0.3);
  const auto r = analyze_segregation(s.t, s.eps1);
  EXPECT_NEAR(r.steady_start, 150.0, 1e-9);
  EXPECT_NEAR(r.eps_raw, 0.2, 1e-3);
  EXPECT_NEAR(r.eps_fluctuation, 0.1, 1e-3);
  // |mean| 0.2 < 3 * 0.1: a bimodal steady part is not a settled segregated state.
  EXPECT_FALSE(r.segregated);
  EXPECT_EQ(r.eps, 0.0);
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
