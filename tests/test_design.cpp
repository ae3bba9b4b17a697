// granseg design's model stage on analytic flux tables, where the answer follows from the
// model's equations without the code: F(N) = a N exp(-N / N0) peaks at N0, so the even state of
// dN_1/dt = -F(N_1) + F(N - N_1) is unstable for N > 2 N0 and the system settles at the root of
// F(x) = F(N - x), i.e. ln(x / (N - x)) = (2x - N) / N0 (bisection below, independent of the
// interpolant, root finder and integrator under test). A linear F(N) = a N never segregates:
// eps_1 decays as exp(-2 a t) from its one-particle seed. Then feasibility and ranking on
// predictions built by hand, where each verdict follows from the limits.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "core/constants.hpp"
#include "design/design_model.hpp"
#include "design/design_report.hpp"
#include "design/design_spec.hpp"

using namespace granseg;

namespace {

constexpr double kA = 1.0;     // 1/s
constexpr double kN0 = 500.0;  // particles

std::vector<FluxPoint> peaked_table() {
  std::vector<FluxPoint> t;
  for (int n = 25; n <= 2000; n += 25) t.push_back({n, kA * n * std::exp(-n / kN0), 0.0});
  return t;
}

std::vector<FluxPoint> linear_table() {
  std::vector<FluxPoint> t;
  for (int n = 100; n <= 2000; n += 100) t.push_back({n, 0.05 * n, 0.0});
  return t;
}

// The stable asymmetric state's eps for the peaked F at total N > 2 N0.
double peaked_eps(double total) {
  const auto g = [&](double x) { return std::log(x / (total - x)) - (2.0 * x - total) / kN0; };
  double lo = 1e-6 * total, hi = 0.5 * total * (1.0 - 1e-9);  // g(lo) < 0 < g(hi) beyond the peak
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) < 0.0 ? lo : hi) = mid;
  }
  return 0.5 - lo / total;
}

ModelPredictionSettings settings(double T) {
  ModelPredictionSettings s;
  s.time_limit = T;
  s.bootstrap = 0;
  return s;
}

}  // namespace

TEST(DesignModel, PeakedFluxSegregatesToTheAnalyticFixedPoint) {
  // N = 1400: F'(N/2) = a e^{-1.4} (1 - 1.4) < 0, growth rate -2 F'(N/2) = 0.197 /s, so from
  // eps_1 = 1/N the plateau is reached within about 50 s; T = 200 s is well past it.
  const auto p = predict_candidate(peaked_table(), 1400, settings(200.0));
  const double expected = peaked_eps(1400.0);
  EXPECT_GT(expected, 0.2);
  EXPECT_TRUE(p.value.segregated);
  EXPECT_NEAR(p.value.eps, expected, 1e-3);
  EXPECT_NEAR(p.value.eps_at_time, expected, 1e-3);
  ASSERT_TRUE(p.value.tau.has_value());
  EXPECT_GT(*p.value.tau, 10.0);
  EXPECT_LT(*p.value.tau, 100.0);
}

TEST(DesignModel, TimeToEpsIsTheTauRuleAtTheTargetLevel) {
  ModelPredictionSettings s = settings(200.0);
  s.target_eps = 0.1;
  const auto p = predict_candidate(peaked_table(), 1400, s);
  ASSERT_TRUE(p.value.time_to_eps && p.value.tau);
  // 0.1 is below the plateau's 90 % level: reached earlier than tau.
  EXPECT_LT(*p.value.time_to_eps, *p.value.tau);
  // A target above the plateau is never reached.
  s.target_eps = peaked_eps(1400.0) + 0.05;
  EXPECT_FALSE(predict_candidate(peaked_table(), 1400, s).value.time_to_eps.has_value());
}

TEST(DesignModel, BelowTheCriticalNumberAndForAMonotonicFluxNothingSegregates) {
  // N = 800 < 2 N0: the even state is stable; eps_1 decays from 1/N.
  const auto below = predict_candidate(peaked_table(), 800, settings(100.0));
  EXPECT_FALSE(below.value.segregated);
  EXPECT_EQ(below.value.eps, 0.0);
  EXPECT_LT(below.value.eps_at_time, 1e-4);
  // Linear F = 0.05 N: eps_1(t) = eps_1(0) exp(-0.1 t), at T = 100 s 1/N x e^{-10}.
  const auto linear = predict_candidate(linear_table(), 1000, settings(100.0));
  EXPECT_FALSE(linear.value.segregated);
  EXPECT_NEAR(linear.value.eps_at_time, 0.0, 1e-6);
}

TEST(DesignModel, FluctuationStartScalesTheDecayingAsymmetry) {
  // Linear F = 0.05 N: eps_1(t) = (delta / N) exp(-0.1 t) from N_1(0) = N/2 + delta, so eps(T)
  // scales with delta: 1 particle (seed) against round(sqrt(1400)/2) = 19 (fluctuation).
  ModelPredictionSettings s = settings(50.0);
  const double seed = predict_candidate(linear_table(), 1400, s).value.eps_at_time;
  s.start_at_fluctuation = true;
  const double fluct = predict_candidate(linear_table(), 1400, s).value.eps_at_time;
  const double expected = 1.0 / 1400.0 * (std::exp(-0.1 * 45.0) - std::exp(-0.1 * 50.0)) / (0.1 * 5.0);
  EXPECT_NEAR(seed, expected, 1e-4 * expected);
  EXPECT_NEAR(fluct / seed, 19.0, 1e-3);
}

TEST(DesignModel, ATableThatDoesNotReachNIsRefused) {
  EXPECT_THROW(predict_candidate(peaked_table(), 2400, settings(100.0)), FluxTableError);
}

TEST(DesignModel, BootstrapErrorIsZeroForAnExactTableAndLinearInSmallErrors) {
  // Small table errors propagate linearly into the fixed point: three times the errors, three
  // times the spread (same draws, scaled). Larger ones (~1 % every 25 particles) let the
  // interpolant's noise bumps trap the deterministic model near N/2 in some replicates: the
  // spread is then bimodal, not linear, which is why the design reports it.
  ModelPredictionSettings s = settings(200.0);
  s.bootstrap = 40;
  const auto spread = [&](double rel) {
    auto noisy = peaked_table();
    for (auto& p : noisy) p.rate_stderr = rel * p.rate;
    const auto p = predict_candidate(noisy, 1400, s);
    EXPECT_EQ(p.replicates, 40u);
    EXPECT_NEAR(p.value.eps_at_time, peaked_eps(1400.0), 1e-3);  // the table's own value, not the replicates'
    return *p.eps_at_time_stderr;
  };
  EXPECT_LT(spread(0.0), 1e-12);
  const double e1 = spread(0.001), e3 = spread(0.003);
  EXPECT_GT(e1, 0.0);
  EXPECT_NEAR(e3 / e1, 3.0, 0.3);
}

TEST(DesignModel, ObservedEpsAddsTheEvenStateFluctuation) {
  // E|xi| of a normal of deviation s = 1/(2 sqrt N) is s sqrt(2/pi); far above s, eps itself.
  const double s = 0.5 / std::sqrt(400.0);
  EXPECT_NEAR(observed_abs_eps(0.0, 400), s * std::sqrt(2.0 / kPi), 1e-15);
  EXPECT_NEAR(observed_abs_eps(0.3, 400), 0.3, 1e-12);
  EXPECT_GT(observed_abs_eps(0.02, 400), 0.02);
}

namespace {

DesignCandidate candidate(std::string id, double gamma) {
  DesignCandidate c;
  c.id = std::move(id);
  c.n = 1000;
  c.gamma = gamma;
  return c;
}

ModelPrediction prediction(double eps_at_time, std::optional<double> time_to_eps = std::nullopt) {
  ModelPrediction p;
  p.value.eps_at_time = eps_at_time;
  p.value.time_to_eps = time_to_eps;
  return p;
}

}  // namespace

TEST(DesignRanking, GammaAndMinEpsDecideFeasibilityAndEpsAtTOrders) {
  const std::vector<DesignCandidate> c = {candidate("c0", 0.5), candidate("c1", 1.5), candidate("c2", 0.9),
                                          candidate("c3", 0.7)};
  const std::vector<std::optional<ModelPrediction>> p = {prediction(0.20), std::nullopt, prediction(0.30),
                                                          prediction(0.05)};
  DesignLimits limits;
  limits.max_gamma = 1.0;
  limits.time_limit = 600.0;
  limits.min_eps = 0.1;
  const auto v = rank_candidates(c, p, limits, DesignObjective::eps_at_time, std::nullopt);
  EXPECT_TRUE(v[0].feasible);
  EXPECT_EQ(v[0].rank, 2u);
  EXPECT_FALSE(v[1].feasible);
  EXPECT_NE(v[1].reason.find("Gamma = 1.5 > max_gamma = 1"), std::string::npos) << v[1].reason;
  EXPECT_NEAR(v[1].violation, 0.5, 1e-12);
  EXPECT_EQ(v[2].rank, 1u);
  EXPECT_FALSE(v[3].feasible);
  EXPECT_NE(v[3].reason.find("min_eps"), std::string::npos) << v[3].reason;
  EXPECT_NEAR(v[3].violation, 0.5, 1e-12);  // 1 - 0.05 / 0.1
  EXPECT_EQ(v[3].rank, 0u);
}

TEST(DesignRanking, TimeToEpsOrdersShortestFirstAndNeedsTheTargetWithinT) {
  const std::vector<DesignCandidate> c = {candidate("c0", 0.5), candidate("c1", 0.5), candidate("c2", 0.5)};
  const std::vector<std::optional<ModelPrediction>> p = {prediction(0.3, 120.0), prediction(0.3, 80.0),
                                                          prediction(0.15)};
  DesignLimits limits;
  limits.max_gamma = 1.0;
  limits.time_limit = 600.0;
  const auto v = rank_candidates(c, p, limits, DesignObjective::time_to_eps, 0.2);
  EXPECT_EQ(v[1].rank, 1u);
  EXPECT_EQ(v[0].rank, 2u);
  EXPECT_FALSE(v[2].feasible);
  EXPECT_NEAR(v[2].violation, 0.25, 1e-12);  // 1 - 0.15 / 0.2
}

TEST(DesignRanking, AgreementRuleIsStudentTTimesTheCombinedError) {
  // Tabulated two-sided 95 % quantiles of Student's t: 12.706 (1 dof), 4.303 (2), 2.776 (4).
  EXPECT_NEAR(agreement_tolerance_factor(2), 12.706, 1e-3);
  EXPECT_NEAR(agreement_tolerance_factor(3), 4.303, 1e-3);
  EXPECT_NEAR(agreement_tolerance_factor(5), 2.776, 1e-3);
  // Combined error sqrt(0.01^2 + 0.01^2) = 0.01414: with 5 seeds the tolerance is 0.0393.
  EXPECT_EQ(design_agreement(0.20, 0.01, 0.235, 0.01, 5), "agrees");
  EXPECT_EQ(design_agreement(0.20, 0.01, 0.245, 0.01, 5), "differs");
  EXPECT_EQ(design_agreement(0.20, 0.01, 0.245, 0.01, 3), "agrees");  // 0.045 <= 4.303 x 0.01414 = 0.0609
  EXPECT_EQ(design_agreement(0.20, 0.01, 0.20, std::nullopt, 1), "not resolved");
  EXPECT_EQ(design_agreement(0.20, std::nullopt, std::nullopt, std::nullopt, 3), "not resolved");
}

// The DEM's best against the base's own choice: d = 0.39 - 0.29 = 0.10 against SE(d) =
// sqrt(0.01^2 + 0.01^2) = 0.01414 and t = 4.303 (2 seeds each: 2 degrees of freedom), tolerance
// 0.0609: better; d = 0.04: not distinguishable; the other way round: worse; one seed on
// either side: not resolved.
TEST(DesignRanking, BestAgainstBaseIsAStudentTTestOfTheSeedMeans) {
  const auto confirmation = [](double eps, std::size_t runs) {
    DesignConfirmation k;
    k.runs = k.seeds = runs;
    k.eps_at_time = eps;
    if (runs >= 2) k.eps_at_time_stderr = 0.01;
    return k;
  };
  const auto better = compare_dem(confirmation(0.39, 2), confirmation(0.29, 2));
  EXPECT_EQ(better.verdict, "better");
  EXPECT_NEAR(better.difference, 0.10, 1e-12);
  EXPECT_NEAR(better.standard_error, std::sqrt(2.0) * 0.01, 1e-12);
  EXPECT_EQ(better.degrees, 2u);
  EXPECT_NEAR(better.t, 4.303, 1e-3);
  EXPECT_EQ(compare_dem(confirmation(0.33, 2), confirmation(0.29, 2)).verdict, "not distinguishable");
  EXPECT_EQ(compare_dem(confirmation(0.29, 2), confirmation(0.39, 2)).verdict, "worse");
  EXPECT_EQ(compare_dem(confirmation(0.39, 1), confirmation(0.29, 2)).verdict, "not resolved");
  EXPECT_EQ(compare_dem(confirmation(0.39, 3), confirmation(0.29, 3)).degrees, 4u);
}

namespace {
std::filesystem::path write_design(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg_test_design";
  std::filesystem::create_directories(dir);
  const auto file = dir / name;
  std::ofstream(file) << "base = \"" << GRANSEG_TEST_SOURCE_DIR << "/scenarios/sj10.toml\"\n" << text;
  return file;
}
}  // namespace

TEST(DesignSpec, ReadsCandidatesRangesAndDefaults) {
  const auto spec = read_design(write_design("ok.toml", R"(
[candidates]
"particles.count" = { first = 1000, last = 2000, step = 500 }
"window.center" = [0.01, 0.02]
drives = [{ frequency = 7.0, amplitude = 2.0e-3 }, { frequency = 10.0, amplitude = 3.0e-3 }]
[limits]
max_gamma = 1.0
max_time = 600.0
)"));
  EXPECT_EQ(spec.counts, (std::vector<std::int64_t>{1000, 1500, 2000}));
  ASSERT_EQ(spec.drives.size(), 2u);
  EXPECT_EQ(spec.flux_counts.back(), 2000);  // the default scan reaches the largest N
  EXPECT_EQ(spec.confirm_count, 3u);
  const auto candidates = design_candidates(spec, 0.0);
  EXPECT_EQ(candidates.size(), 12u);
  EXPECT_NEAR(candidates[0].gamma, 2.0e-3 * std::pow(2.0 * kPi * 7.0, 2) / 9.81, 1e-12);
  EXPECT_EQ(window_name(0.0125), "x12.5mm");
  EXPECT_EQ(drive_label(spec.drives[1], false), "f10Hz_A3mm_g0");
}

TEST(DesignSpec, BadDesignsNameTheKey) {
  const auto key_of = [](const std::string& text) {
    try {
      read_design(write_design("bad.toml", text));
    } catch (const ConfigError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  const std::string limits = "[limits]\nmax_gamma = 1.0\nmax_time = 600.0\n";
  EXPECT_EQ(key_of("[candidates]\n\"particles.count\" = []\n" + limits), "candidates.particles.count");
  EXPECT_EQ(key_of("[candidates]\n\"cell.length\" = [0.1]\n" + limits), "candidates.cell.length");
  EXPECT_EQ(key_of("[candidates]\n"), "limits");
  EXPECT_EQ(key_of("[candidates]\n[limits]\nmax_gamma = -1.0\nmax_time = 600.0\n"), "limits.max_gamma");
  EXPECT_EQ(key_of("[candidates]\ngravity = [\"on\"]\n" + limits), "candidates.gravity");  // the base has zero g
  EXPECT_EQ(key_of("[candidates]\n" + limits + "[objective]\nkind = \"time_to_eps\"\n"), "objective.eps");
  EXPECT_EQ(key_of("[candidates]\n\"particles.count\" = [5000]\n" + limits + "[flux]\ncounts = [100, 200, 300]\n"),
            "flux.counts");
  EXPECT_EQ(key_of("[set]\n\"particles.count\" = 10\n[candidates]\n" + limits), "set.particles.count");
  EXPECT_EQ(key_of("[candidates]\n" + limits + "[confirm]\nbase = 1\n"), "confirm.base");
  EXPECT_EQ(key_of("[candidates]\n" + limits + "[confirm]\ncount = 0\nbase = true\nseeds = 0\n"), "confirm.seeds");
}
