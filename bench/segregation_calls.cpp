// What the segregation test calls on series whose answer is known, under its rule (at least
// 10 blocks of 5 correlation times in the steady window before any verdict) and three variants
// it was measured against and did not take: 4 blocks for every verdict, "few blocks" (rules
// version 5, withdrawn): 4-9 blocks deciding "segregated" when the mean exceeds three times the
// threshold, "not resolved" otherwise, and blocks of 10 correlation times (still at least 10):
// whether the rule's excess of false calls over its nominal 0.27 % comes from blocks too short
// for the correlation time the window lets one estimate. The measurement behind
// docs/statistics.md's "Why 10 blocks"; never run by the tests.
//
//   granseg_segregation_calls [TRIALS]
//
// Every series is analysed under all four rules (the columns are paired). Three kinds:
//   even:     300 s runs sampled every 0.1 s (the SJ-10 runs: a 75 s steady window), AR(1)
//             about 0 with sd 0.03 and correlation time tau_c, no particle floor (the block
//             test alone); the answer is "not segregated";
//   plateau:  the same runs, a step to eps_1 = 0.32 at 100 s plus AR(1) noise of sd 0.01 at
//             N = 2400 (the SJ-10 plateau with e_wall = 0.95); the answer is "segregated";
//   critical: 600 s runs of a critical even state at N = 2400, sd 0.1 (ten binomial spreads) and
//             correlation times of 100-3000 s, with the window crossings that
//             fluctuation-dissipation ties to them, C = 2 sd^2 N^2 T / tau_c (the series of
//             tests/test_segregation.cpp's critical test); the answer is "not segregated".
// Prints, per rule, the percent called segregated / not segregated / not resolved.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iterator>
#include <vector>

#include "analysis/segregation.hpp"
#include "core/constants.hpp"
#include "core/rng.hpp"

using namespace granseg;

namespace {

// Box-Muller on granseg's generator: the same numbers on every platform.
struct Gaussian {
  Rng rng;
  double spare = 0.0;
  bool have = false;
  explicit Gaussian(std::uint64_t seed) : rng(seed) {}
  double operator()() {
    if (have) {
      have = false;
      return spare;
    }
    const double u = 1.0 - rng.uniform(), v = rng.uniform();
    const double r = std::sqrt(-2.0 * std::log(u));
    spare = r * std::sin(2.0 * kPi * v);
    have = true;
    return r * std::cos(2.0 * kPi * v);
  }
};

enum Verdict { kSegregated, kNotSegregated, kNotResolved };

Verdict verdict_of(const SegregationResult& r) {
  return r.verdict == SegregationVerdict::segregated       ? kSegregated
         : r.verdict == SegregationVerdict::not_segregated ? kNotSegregated
                                                           : kNotResolved;
}

// The four rules on one series: granseg's; 4 blocks for every verdict; few blocks (granseg's
// verdict, except that a not-resolved window of 4-9 resolved blocks whose mean exceeds three
// times the threshold is segregated); blocks of 10 correlation times.
void classify(const std::vector<double>& t, const std::vector<double>& e, SegregationSettings s, int counts[4][3]) {
  SegregationSettings longer = s;
  longer.block_correlation_times = 2.0 * s.block_correlation_times;
  ++counts[3][verdict_of(analyze_segregation(t, e, longer))];
  const SegregationResult ten = analyze_segregation(t, e, s);
  s.min_blocks = 4;
  const SegregationResult four = analyze_segregation(t, e, s);
  ++counts[0][verdict_of(ten)];
  ++counts[1][verdict_of(four)];
  const bool few = ten.verdict == SegregationVerdict::not_resolved && four.test == SegregationTest::blocks &&
                   four.reason.empty() && four.blocks >= 4 && four.blocks < 10 &&
                   std::abs(four.eps1_mean) > 3.0 * four.threshold;
  ++counts[2][few ? kSegregated : verdict_of(ten)];
}

struct Kind {
  const char* name;
  double run, sd, offset;  // run length [s], noise sd, plateau (0: even)
  double particles;        // 0: no floor
  bool crossings;          // the critical state's crossings (far-from-even bound)
};

}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 2000;
  if (trials < 1) {
    std::fprintf(stderr, "usage: granseg_segregation_calls [TRIALS >= 1]\n");
    return 2;
  }
  const Kind kinds[] = {{"even", 300.0, 0.03, 0.0, 0.0, false},
                        {"plateau 0.32", 300.0, 0.01, 0.32, 2400.0, false},
                        {"critical", 600.0, 0.1, 0.0, 2400.0, true}};
  std::printf("%d series per row, each analysed under every rule; %% segregated / not segregated / not resolved\n\n",
              trials);
  std::printf("| series | tau_c [s] | 10 blocks (granseg) | 4 blocks for every verdict | few blocks at 3x (v5, withdrawn) | "
              "10 blocks of 10 tau_c |\n");
  std::printf("|---|---|---|---|---|---|\n");
  Gaussian g(20261218);
  const double dt = 0.1;
  for (const Kind& k : kinds) {
    const std::vector<double> taus = k.crossings ? std::vector<double>{100.0, 300.0, 1000.0, 3000.0}
                                                 : std::vector<double>{0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 15.0, 30.0};
    for (const double tau_c : taus) {
      int counts[4][3] = {};
      const double phi = std::exp(-dt / tau_c), kick = k.sd * std::sqrt(1.0 - phi * phi);
      const auto samples = static_cast<std::size_t>(std::llround(k.run / dt)) + 1;
      std::vector<double> t(samples), e(samples);
      SegregationSettings s = k.particles > 0.0 ? segregation_settings_for(k.particles) : SegregationSettings{};
      if (k.crossings) s.crossings = 2.0 * k.sd * k.sd * k.particles * k.particles * k.run / tau_c;
      for (int n = 0; n < trials; ++n) {
        double x = k.sd * g();
        for (std::size_t i = 0; i < samples; ++i) {
          t[i] = static_cast<double>(i) * dt;
          e[i] = x + (k.offset > 0.0 && t[i] >= 100.0 ? k.offset : 0.0);
          x = phi * x + kick * g();
        }
        classify(t, e, s, counts);
      }
      std::printf("| %s | %g |", k.name, tau_c);
      for (auto& c : counts)
        std::printf(" %.2f / %.1f / %.1f |", 100.0 * c[0] / trials, 100.0 * c[1] / trials, 100.0 * c[2] / trials);
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  return 0;
}
