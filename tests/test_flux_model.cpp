// The flux model (paper Eq. 10) on an analytic flux function F(N) = N^2 exp(-(N/N0)^2), whose
// maximum is at N = N0 (dF/dN = 2N(1 - N^2/N0^2) e^{...} = 0), so N_c = 2 N0. Asymmetric fixed
// points solve F(a) = F(N - a); the reference roots below come from bisection on the analytic F,
// independent of the interpolant, the root finder and the ODE integrator under test.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include <boost/math/tools/minima.hpp>
#include <string>
#include <vector>

#include "analysis/segregation.hpp"
#include "flux/flux_function.hpp"
#include "flux/flux_model.hpp"
#include "flux/flux_table.hpp"
#include "flux/flux_uncertainty.hpp"

using namespace granseg;

namespace {
constexpr double kN0 = 600.0;
double analytic_f(double n) { return n * n * std::exp(-(n / kN0) * (n / kN0)); }

// The segregation settings of `granseg model`: N particles, a deterministic series.
SegregationSettings model_settings(double total) {
  SegregationSettings s = segregation_settings_for(total);
  s.deterministic = true;
  return s;
}

std::vector<FluxPoint> fine_table(double step = 10.0, double n_max = 3000.0) {
  std::vector<FluxPoint> t;
  for (double n = step; n <= n_max + 1e-9; n += step) t.push_back({static_cast<std::int64_t>(n), analytic_f(n), 0.0});
  return t;
}

// The asymmetric root a < N/2 of F(a) = F(N - a), by bisection on the analytic F. At a -> 0,
// F(N - a) - F(a) > 0; just below N/2 (past N_c) it is < 0.
double reference_root(double total) {
  const auto g = [&](double a) { return analytic_f(total - a) - analytic_f(a); };
  double lo = 1e-9, hi = 0.5 * total - 1e-6;
  EXPECT_GT(g(lo), 0.0);
  EXPECT_LT(g(hi), 0.0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}
}  // namespace

TEST(FluxFunction, PeakOfTabulatedAnalyticFluxGivesCriticalN) {
  const FluxFunction f(fine_table());
  const auto peak = f.peak();
  EXPECT_NEAR(2.0 * peak.n, 2.0 * kN0, 0.01 * 2.0 * kN0);
  EXPECT_NEAR(peak.rate, analytic_f(kN0), 1e-3 * analytic_f(kN0));
}

TEST(FluxFunction, PchipPassesThroughTheDataAndZeroWithoutOvershoot) {
  // Coarse, deliberately rough data: between neighbours the interpolant stays within their values.
  const std::vector<FluxPoint> pts{{100, 10.0, 0}, {200, 40.0, 0}, {300, 38.0, 0}, {400, 45.0, 0}, {500, 5.0, 0}};
  const FluxFunction f(pts, FluxSmoothing::pchip);
  EXPECT_EQ(f(0.0), 0.0);
  for (const auto& p : pts) EXPECT_DOUBLE_EQ(f(static_cast<double>(p.n)), p.rate);
  double prev_n = 0.0, prev_f = 0.0;
  for (const auto& p : pts) {
    const double lo = std::min(prev_f, p.rate), hi = std::max(prev_f, p.rate);
    for (int k = 1; k < 50; ++k) {
      const double v = f(prev_n + (static_cast<double>(p.n) - prev_n) * k / 50.0);
      EXPECT_GE(v, lo - 1e-12);
      EXPECT_LE(v, hi + 1e-12);
    }
    prev_n = static_cast<double>(p.n);
    prev_f = p.rate;
  }
  EXPECT_THROW(f(501.0), std::domain_error);
  EXPECT_THROW(f(-1.0), std::domain_error);
}

TEST(FluxModel, AboveCriticalTheSymmetricStateIsUnstableAndEpsSolvesTheFixedPointEquation) {
  const FluxFunction f(fine_table());
  const double total = 1.5 * 2.0 * kN0;  // 1.5 N_c
  const double a = reference_root(total);
  const double eps_ref = (0.5 * total - a) / total;

  const auto fps = fixed_points(f, total);
  ASSERT_EQ(fps.size(), 3u);
  EXPECT_EQ(fps[1].stability, Stability::unstable);
  EXPECT_DOUBLE_EQ(fps[1].n1, 0.5 * total);
  for (int i : {0, 2}) {
    EXPECT_EQ(fps[static_cast<std::size_t>(i)].stability, Stability::stable);
    EXPECT_NEAR(fps[static_cast<std::size_t>(i)].eps, eps_ref, 1e-3 * eps_ref);
  }
  EXPECT_NEAR(fps[0].n1 + fps[2].n1, total, 1e-9 * total);

  ModelOptions o;
  o.total = total;
  o.n1_initial = 0.5 * total + 1.0;
  o.duration = 10.0;  // F ~ 1e5 /s here: the escape from N/2 takes well under a second
  o.sample_interval = 1e-3;
  const auto sol = solve_flux_model(f, o);
  const auto seg = analyze_segregation(sol.t, [&] {
    std::vector<double> e;
    for (double n1 : sol.n1) e.push_back(eps1_of(n1, total));
    return e;
  }(), model_settings(total));
  EXPECT_TRUE(seg.segregated);
  ASSERT_TRUE(seg.eps.has_value());
  EXPECT_NEAR(*seg.eps, eps_ref, 2e-3 * eps_ref);
  EXPECT_NEAR(sol.n1.back(), total - a, 1e-3 * total);  // seeded towards compartment 1: it fills up
  ASSERT_TRUE(seg.tau.has_value());
  EXPECT_GT(*seg.tau, 0.0);
}

TEST(FluxModel, BelowCriticalTheEvenStateIsStableAndEpsIsZero) {
  const FluxFunction f(fine_table());
  const double total = 0.8 * 2.0 * kN0;
  const auto fps = fixed_points(f, total);
  ASSERT_EQ(fps.size(), 1u);
  EXPECT_DOUBLE_EQ(fps[0].n1, 0.5 * total);
  EXPECT_EQ(fps[0].stability, Stability::stable);
  // Slope of dN_1/dt at N/2 is -2 F'(N/2), F' from the analytic derivative.
  const double x = 0.5 * total, fprime = 2.0 * x * (1.0 - x * x / (kN0 * kN0)) * std::exp(-(x / kN0) * (x / kN0));
  // makima's node slopes are weighted secant averages: F' to a few parts in a thousand.
  EXPECT_NEAR(fps[0].slope, -2.0 * fprime, 5e-3 * 2.0 * fprime);

  ModelOptions o;
  o.total = total;
  o.n1_initial = 0.5 * total + 1.0;
  o.duration = 1.0;
  o.sample_interval = 1e-3;
  const auto sol = solve_flux_model(f, o);
  std::vector<double> e;
  for (double n1 : sol.n1) e.push_back(eps1_of(n1, total));
  const auto seg = analyze_segregation(sol.t, e, model_settings(total));
  EXPECT_FALSE(seg.segregated);
  EXPECT_EQ(seg.verdict, SegregationVerdict::not_segregated);
  EXPECT_EQ(seg.eps, 0.0);
  EXPECT_FALSE(seg.tau.has_value());
  EXPECT_NEAR(sol.n1.back(), 0.5 * total, 1e-3);
}

TEST(FluxModel, ConservesTheTotalAndConvergesAsTheToleranceTightens) {
  const FluxFunction f(fine_table());
  ModelOptions o;
  o.total = 1.5 * 2.0 * kN0;
  o.n1_initial = 0.5 * o.total + 1.0;
  o.duration = 0.3;  // ends mid-escape, where the solution is most sensitive
  o.sample_interval = 1e-3;
  o.abs_tolerance = o.rel_tolerance = 1e-13;
  const auto ref = solve_flux_model(f, o);
  ASSERT_GT(std::abs(ref.n1.back() - 0.5 * o.total), 20.0) << "test should end inside the transient";
  double prev_error = 1e300;
  for (double tol : {1e-4, 1e-6, 1e-8, 1e-10}) {
    o.abs_tolerance = o.rel_tolerance = tol;
    const auto sol = solve_flux_model(f, o);
    ASSERT_EQ(sol.t.size(), ref.t.size());
    double err = 0.0;
    for (std::size_t i = 0; i < sol.t.size(); ++i) {
      EXPECT_NEAR(sol.n1[i] + sol.n2[i], o.total, 1e-12 * o.total) << "t = " << sol.t[i];
      err = std::max(err, std::abs(sol.n1[i] - ref.n1[i]));
    }
    EXPECT_LT(err, prev_error) << "tol " << tol;
    prev_error = err;
  }
  EXPECT_LT(prev_error, 1e-4);
}

TEST(FluxModel, RejectsTotalsBeyondTheTable) {
  const FluxFunction f(fine_table(10.0, 1000.0));
  EXPECT_THROW(fixed_points(f, 1500.0), std::invalid_argument);
  ModelOptions o;
  o.total = 1500.0;
  o.n1_initial = 750.0;
  o.duration = 1.0;
  EXPECT_THROW(solve_flux_model(f, o), std::invalid_argument);
}

TEST(FluxTable, RoundTripsAndRejectsMalformedRowsNamingTheLine) {
  const std::string good = "N,window,rate,rate_stderr\n200,a,4.5,0.5\n100,a,2,0.25\n100,b,1,0.1\n";
  const auto t = parse_flux_csv(good, "flux.csv");
  ASSERT_EQ(t.windows.size(), 2u);
  EXPECT_EQ(t.of("a").front().n, 100);  // sorted by N
  EXPECT_EQ(t.of("a").back().rate, 4.5);
  EXPECT_EQ(parse_flux_csv(flux_csv_text(t), "again").of("b").front().rate_stderr, 0.1);
  EXPECT_THROW(t.of("c"), FluxTableError);

  const std::vector<std::pair<std::string, std::string>> bad{
      {"N,window,rate,rate_stderr\n100,a,2,0.1\n200,a,3\n", "line 3"},
      {"N,window,rate,rate_stderr\n100,a,abc,0.1\n", "line 2"},
      {"N,window,rate,rate_stderr\n100,a,2,0.1\n\n200,a,-3,0.1\n", "line 4"},
      {"N,window,rate,rate_stderr\n100,a,2,0.1\n100,a,3,0.1\n", "line 3"},
      {"N,window,rate,rate_stderr\n12.5,a,2,0.1\n", "line 2"},
      {"N,window,rate,rate_stderr\n100,a,nan,0.1\n", "line 2"},
      {"N,window,rate,rate_stderr\n100,,2,0.1\n", "line 2"},
      {"N,window,rate\n100,a,2\n", "line 1"},
      {"", "empty"},
      {"N,window,rate,rate_stderr\n", "no data rows"},
  };
  for (const auto& [text, expect] : bad) {
    try {
      parse_flux_csv(text, "flux.csv");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const FluxTableError& e) {
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  }
}

TEST(FluxFunction, LogCubicFitRecoversAnExactLogCubicAndGoesToZeroBelowTheTable) {
  // ln F = c0 + c1 u + c2 u^2 + c3 u^3 exactly, tabulated with errors proportional to F.
  const double c[4] = {-1.5, 2.2, -0.12, -0.004};
  const auto exact = [&](double n) {
    const double u = std::log(n);
    return std::exp(c[0] + u * (c[1] + u * (c[2] + u * c[3])));
  };
  std::vector<FluxPoint> pts;
  for (int n = 100; n <= 3000; n += 100) pts.push_back({n, exact(n), 0.05 * exact(n)});
  const FluxFunction f(pts, FluxSmoothing::log_cubic);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(f.coefficients()[static_cast<std::size_t>(k)], c[k], 1e-8) << k;
  EXPECT_LT(f.chi2_per_dof(), 1e-12);
  // The peak: d ln F / du = c1 + 2 c2 u + 3 c3 u^2 = 0, the root with the negative second derivative.
  const double a = 3 * c[3], b = 2 * c[2], cc = c[1];
  const double u1 = (-b - std::sqrt(b * b - 4 * a * cc)) / (2 * a), u2 = (-b + std::sqrt(b * b - 4 * a * cc)) / (2 * a);
  const double u_peak = (2 * c[2] + 6 * c[3] * u1 < 0) ? u1 : u2;
  ASSERT_GT(std::exp(u_peak), 100.0);
  ASSERT_LT(std::exp(u_peak), 3000.0);
  EXPECT_NEAR(f.peak().n, std::exp(u_peak), 1e-4 * std::exp(u_peak));
  // Below N = 100: continuous, with the fit's log-slope, down to F(0) = 0.
  EXPECT_NEAR(f(100.0 - 1e-9), exact(100.0), 1e-9 * exact(100.0));
  EXPECT_NEAR(f.derivative(99.999999), f.derivative(100.0), 1e-5 * f.derivative(100.0));
  EXPECT_EQ(f(0.0), 0.0);
  EXPECT_GT(f(1.0), 0.0);
  EXPECT_LT(f(1.0), f(50.0));
  // Derivative against a central difference of the function itself.
  for (double n : {50.0, 700.0, 2500.0}) {
    EXPECT_NEAR(f.derivative(n), (f(n + 1e-3) - f(n - 1e-3)) / 2e-3, 1e-6 * std::abs(f.derivative(n)) + 1e-9) << n;
  }
}

TEST(FluxFunction, LogCubicFitAveragesNoiseThatPchipKeeps) {
  // A unimodal F shaped like the measured ones (linear rise, slow fall), F = 0.2 N / (1 +
  // (N/400)^1.5), peaking where (N/400)^1.5 = 2, with +-4 % alternating "noise": the
  // interpolant has a bump at every point, the fit a single maximum within 5 % of the true one.
  const auto smooth_f = [](double n) { return 0.2 * n / (1.0 + std::pow(n / 400.0, 1.5)); };
  const double true_peak = 400.0 * std::pow(2.0, 2.0 / 3.0);
  std::vector<FluxPoint> pts;
  for (int k = 1; k <= 30; ++k) {
    const double n = 100.0 * k, noise = (k % 2 ? 1.04 : 0.96);
    pts.push_back({static_cast<std::int64_t>(n), smooth_f(n) * noise, 0.04 * smooth_f(n)});
  }
  const FluxFunction fit(pts, FluxSmoothing::log_cubic), interp(pts, FluxSmoothing::pchip);
  const auto count_maxima = [](const FluxFunction& f) {
    int maxima = 0;
    for (double n = 20.0; n < f.n_max() - 20.0; n += 10.0)
      if (f(n) > f(n - 10.0) && f(n) > f(n + 10.0)) ++maxima;
    return maxima;
  };
  EXPECT_EQ(count_maxima(fit), 1);
  EXPECT_GT(count_maxima(interp), 5);
  EXPECT_NEAR(fit.peak().n, true_peak, 0.05 * true_peak);
}

TEST(FluxFunction, CriticalNComesFromTheFirstMaximumNotTheHighest) {
  // A first maximum at N = 300 and a higher one at 700: the symmetric state is already unstable
  // just past N = 600 (F'(N/2) < 0 for N/2 beyond 300), which the fixed points confirm.
  const std::vector<FluxPoint> pts{{100, 10, 0}, {200, 20, 0}, {300, 30, 0}, {400, 25, 0}, {500, 28, 0},
                                   {600, 35, 0}, {700, 40, 0}, {800, 30, 0}, {900, 20, 0}};
  const FluxFunction f(pts, FluxSmoothing::pchip);
  ASSERT_TRUE(f.first_maximum().has_value());
  EXPECT_NEAR(f.first_maximum()->n, 300.0, 1e-3);
  EXPECT_NEAR(f.peak().n, 700.0, 1e-3);
  EXPECT_EQ(fixed_points(f, 650.0)[fixed_points(f, 650.0).size() / 2].stability, Stability::unstable);
  EXPECT_EQ(fixed_points(f, 550.0)[0].stability, Stability::stable);
  // N/2 = 400 sits on a data point where PCHIP's slope is 0 (a local minimum of the data):
  // the flow moves away on both sides, so unstable, not "marginal".
  const auto at_min = fixed_points(f, 800.0);
  EXPECT_EQ(at_min[at_min.size() / 2].n1, 400.0);
  EXPECT_EQ(at_min[at_min.size() / 2].stability, Stability::unstable);
  // A flux that only rises has no critical N.
  const FluxFunction rising({{100, 1, 0}, {200, 2, 0}, {300, 3, 0}, {400, 4, 0}}, FluxSmoothing::pchip);
  EXPECT_FALSE(rising.first_maximum().has_value());
}

// A maximum counts for N_c only where the table shows F rising to it and falling after it.
// The interpolant of a table that starts past the peak (what a sweep interrupted with its
// largest N done first holds) rises from F(0) = 0 to the first count and peaks there: that is
// where the data stop. Likewise a peak that the points around it match within their errors.
TEST(FluxFunction, AMaximumWhereTheDataStopIsNotSupportedByTheTable) {
  // Rising 100-300, falling after: supported, at the pchip maximum (300, a data point).
  const std::vector<FluxPoint> full{{100, 10, 1}, {200, 20, 1}, {300, 30, 1}, {400, 25, 1}, {500, 20, 1}};
  const FluxFunction f(full, FluxSmoothing::pchip);
  const auto peak = supported_first_maximum(f, full);
  ASSERT_TRUE(peak.has_value());
  EXPECT_NEAR(peak->n, 300.0, 1e-3);
  // Only the falling half (counts 300-500): the interpolant's first maximum is at the first
  // count, and no count below it lies under the peak.
  const std::vector<FluxPoint> falling{{300, 30, 1}, {400, 25, 1}, {500, 20, 1}};
  const FluxFunction g(falling, FluxSmoothing::pchip);
  ASSERT_TRUE(g.first_maximum().has_value());
  EXPECT_FALSE(supported_first_maximum(g, falling).has_value());
  // A rise within the errors: 29 +- 2 before a peak of 30 is not below it by more than its error.
  const std::vector<FluxPoint> flat{{200, 29, 2}, {300, 30, 2}, {400, 25, 1}, {500, 20, 1}};
  const FluxFunction h(flat, FluxSmoothing::pchip);
  ASSERT_TRUE(h.first_maximum().has_value());
  EXPECT_FALSE(supported_first_maximum(h, flat).has_value());
  // A bump on a plateau: the count after the peak lies below it by 1.5 of its standard errors
  // (28.5 +- 1 after 30), less than the two the rule asks, and F rises again after it.
  const std::vector<FluxPoint> bump{{100, 10, 1}, {200, 20, 1}, {300, 30, 1}, {400, 28.5, 1}, {500, 31, 1}};
  const FluxFunction b(bump, FluxSmoothing::pchip);
  ASSERT_TRUE(b.first_maximum().has_value());
  EXPECT_NEAR(b.first_maximum()->n, 300.0, 1e-3);
  EXPECT_FALSE(supported_first_maximum(b, bump).has_value());
  // The same with the count after it 2.5 errors down: supported.
  const std::vector<FluxPoint> drop{{100, 10, 1}, {200, 20, 1}, {300, 30, 1}, {400, 27.5, 1}, {500, 31, 1}};
  EXPECT_TRUE(supported_first_maximum(FluxFunction(drop, FluxSmoothing::pchip), drop).has_value());
  // Rising to the last count: no maximum at all.
  const std::vector<FluxPoint> rising{{100, 1, 0}, {200, 2, 0}, {300, 3, 0}};
  EXPECT_FALSE(supported_first_maximum(FluxFunction(rising, FluxSmoothing::pchip), rising).has_value());
}

// Seeds of one count together: the mean rate, and as its error the larger of the scatter
// between seeds and the combined block errors (computed here by hand).
TEST(FluxTable, FromRunsAveragesSeedsWithTheLargerOfScatterAndBlockErrors) {
  const auto summary = [](double a, double ea, double b, double eb) {
    return nlohmann::json{{"virtual_windows",
                           {{{"name", "w1"}, {"rate", a}, {"rate_stderr", ea}}, {{"name", "w2"}, {"rate", b}, {"rate_stderr", eb}}}}};
  };
  // N = 100: two seeds far apart (scatter wins); N = 200: equal rates (block errors win);
  // N = 50: one seed (its own block error).
  const FluxTable t = flux_table_from_runs({{100, {summary(10.0, 0.1, 5.0, 0.3), summary(14.0, 0.1, 5.0, 0.4)}},
                                            {200, {summary(20.0, 0.3, 8.0, 0.6), summary(20.0, 0.4, 8.0, 0.8)}},
                                            {50, {summary(3.0, 0.2, 1.0, 0.1)}}});
  ASSERT_EQ(t.windows, (std::vector<std::string>{"w1", "w2"}));
  const auto& w1 = t.of("w1");
  ASSERT_EQ(w1.size(), 3u);
  EXPECT_EQ(w1[0].n, 50);  // sorted by N
  EXPECT_DOUBLE_EQ(w1[0].rate, 3.0);
  EXPECT_DOUBLE_EQ(w1[0].rate_stderr, 0.2);
  EXPECT_DOUBLE_EQ(w1[1].rate, 12.0);
  EXPECT_NEAR(w1[1].rate_stderr, 2.0, 1e-12);  // sd 2 sqrt(2), / sqrt(2)
  EXPECT_DOUBLE_EQ(w1[2].rate, 20.0);
  EXPECT_NEAR(w1[2].rate_stderr, 0.25, 1e-12);  // sqrt(0.09 + 0.16) / 2
  EXPECT_NEAR(t.of("w2")[1].rate_stderr, 0.25, 1e-12);  // sqrt(0.09 + 0.16) / 2, no scatter
}

namespace {

// Three analytic shapes of F (1/s), each with one maximum inside [0, 3000] that lies between
// the 50-particle nodes of the table: peaked (a rational function), flat-topped (a sigmoid
// rise times a slow decay) and skewed (a gamma-like hump with a long tail).
struct Family {
  const char* name;
  std::function<double(double)> f;
};
const std::vector<Family>& families() {
  static const std::vector<Family> all = {
      {"peaked", [](double n) { return 100.0 * n / (1.0 + (n / 725.0) * (n / 725.0)); }},
      {"flat-topped",
       [](double n) {
         const double x4 = std::pow(n / 450.0, 4.0);
         return 50.0 * x4 / (1.0 + x4) * std::exp(-n / 2500.0);
       }},
      {"skewed", [](double n) { return 1e-3 * n * n * std::exp(-n / 360.0); }},
  };
  return all;
}

// The table a user checking the tool would make: every 50 particles to 3000, 1 % errors.
std::vector<FluxPoint> table_of(const std::function<double(double)>& f, double relative_error = 0.01, int step = 50) {
  std::vector<FluxPoint> t;
  for (int n = step; n <= 3000; n += step) t.push_back({n, f(n), relative_error * f(n)});
  return t;
}

// The analytic maximum (Brent on a bracket found by scanning) and the largest stable eps at a
// total: the asymmetric root a < N/2 of F(a) = F(N - a), by bisection, independent of the code
// under test.
double analytic_critical_n(const std::function<double(double)>& f) {
  double best = 1.0;
  for (double n = 1.0; n <= 3000.0; n += 1.0)
    if (f(n) > f(best)) best = n;
  return 2.0 * boost::math::tools::brent_find_minima([&](double n) { return -f(n); }, best - 2.0, best + 2.0, 50).first;
}
double analytic_eps(const std::function<double(double)>& f, double total) {
  const auto g = [&](double a) { return f(total - a) - f(a); };
  double lo = 1e-6, hi = 0.5 * total - 1e-6;
  if (!(g(lo) > 0.0 && g(hi) < 0.0)) return 0.0;  // only the even state
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0.0 ? lo : hi) = mid;
  }
  return (0.5 * total - lo) / total;
}

}  // namespace

// The default smoothing's bias on the three families: N_c within 2 % and the stable eps within
// 0.005 at 1.1 N_c and at N = 2000. PCHIP, which pins the maximum to the best node, and the
// log-cubic fit, which imposes its shape, fail the same bound on some family, so the bound is
// not loose; and the log-cubic fit then says so (chi^2 p-value below 0.01).
TEST(FluxFunction, DefaultSmoothingFindsCriticalNAndEpsOfPeakedFlatAndSkewedFamilies) {
  int pchip_outside = 0, log_cubic_outside = 0, log_cubic_poor_and_outside = 0;
  for (const auto& fam : families()) {
    const auto table = table_of(fam.f);
    const double nc = analytic_critical_n(fam.f);
    ASSERT_GT(nc, 1000.0) << fam.name;
    ASSERT_LT(nc, 2000.0) << fam.name;
    ASSERT_NE(std::fmod(0.5 * nc, 50.0), 0.0) << fam.name << ": the maximum should lie between nodes";
    const FluxFunction f(table);
    ASSERT_EQ(f.smoothing(), FluxSmoothing::makima);
    ASSERT_TRUE(f.first_maximum().has_value()) << fam.name;
    EXPECT_NEAR(2.0 * f.first_maximum()->n, nc, 0.02 * nc) << fam.name;
    for (const double total : {1.1 * nc, 2000.0}) {
      const double eps = analytic_eps(fam.f, total);
      ASSERT_GT(eps, 0.05) << fam.name << " at " << total;
      EXPECT_NEAR(largest_stable_eps(f, total), eps, 0.005) << fam.name << " at " << total;
    }
    const FluxFunction pchip(table, FluxSmoothing::pchip), fit(table, FluxSmoothing::log_cubic);
    pchip_outside += std::abs(2.0 * pchip.first_maximum()->n - nc) > 0.02 * nc ? 1 : 0;
    const bool fit_outside = !fit.first_maximum() || std::abs(2.0 * fit.first_maximum()->n - nc) > 0.02 * nc ||
                             std::abs(largest_stable_eps(fit, 2000.0) - analytic_eps(fam.f, 2000.0)) > 0.005;
    log_cubic_outside += fit_outside ? 1 : 0;
    log_cubic_poor_and_outside += fit_outside && fit.chi2_p_value() < 0.01 ? 1 : 0;
  }
  EXPECT_GE(pchip_outside, 1);
  EXPECT_GE(log_cubic_outside, 1);
  EXPECT_EQ(log_cubic_poor_and_outside, log_cubic_outside) << "a biased fit must show in its chi^2";
}

// The bootstrap's N_c uncertainty covers the truth: tables of the peaked family every 100
// particles (as the measured ones) with 2 % noise drawn at their stated errors; the true N_c
// lies within 2 bootstrap standard deviations of the measured one in about 95 % of them (at
// least 24 of 30 asked: a binomial 2.5 sd margin), and the spread is not vacuous (it is about
// 12 % of N_c for a 2 % table, where F changes by 1 % between nodes near the peak; asked: below
// 20 %). With errors 0 the spread is 0. (Where the noise is large against F's change between
// nodes, e.g. 2 % every 50 particles, noise bumps before the peak pull the first maximum early
// beyond this spread: `granseg model` warns when F has more than one maximum.)
TEST(FluxUncertainty, BootstrapSpreadOfCriticalNCoversTheTrueValue) {
  const auto& fam = families().front();
  const double nc = analytic_critical_n(fam.f);
  std::mt19937_64 gen(2026);
  std::normal_distribution<double> normal;
  int covered = 0;
  double spread_sum = 0.0;
  for (int k = 0; k < 30; ++k) {
    auto table = table_of(fam.f, 0.02, 100);
    for (auto& p : table) p.rate += p.rate_stderr * normal(gen);
    const FluxFunction f(table);
    ASSERT_TRUE(f.first_maximum().has_value());
    const auto u = bootstrap_flux_model(table, FluxSmoothing::makima, {2000.0}, 100, static_cast<std::uint64_t>(k + 1));
    ASSERT_TRUE(u.critical_total_n.has_value());
    const double sd = u.critical_total_n->standard_deviation;
    covered += std::abs(2.0 * f.first_maximum()->n - nc) <= 2.0 * sd ? 1 : 0;
    spread_sum += sd;
    ASSERT_TRUE(u.stable_eps.front().has_value());
    EXPECT_NEAR(u.stable_eps.front()->mean, analytic_eps(fam.f, 2000.0), 4.0 * u.stable_eps.front()->standard_deviation);
  }
  RecordProperty("covered_of_30", covered);
  EXPECT_GE(covered, 24);
  EXPECT_LT(spread_sum / 30.0, 0.2 * nc);
  EXPECT_GT(spread_sum / 30.0, 0.0);

  const auto exact = bootstrap_flux_model(table_of(fam.f, 0.0), FluxSmoothing::makima, {}, 20);
  ASSERT_TRUE(exact.critical_total_n.has_value());
  EXPECT_NEAR(exact.critical_total_n->standard_deviation, 0.0, 1e-9 * nc);
}
