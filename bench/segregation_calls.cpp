// What the segregation test calls on series whose answer is known, as a function of the
// correlation time and of how few blocks of 5 correlation times the steady window may hold
// before the block test decides: min_blocks 10 for any verdict (rules version 4); 4 for any
// verdict; and granseg's rule since version 5, 10 blocks for "not segregated" but 4 for
// "segregated" when the mean exceeds the threshold by strong_margin (1, 2 or 3; granseg uses 3). The
// measurement behind those choices in docs/statistics.md; never run by the tests.
//
//   granseg_segregation_calls [TRIALS] [RUN_SECONDS]
//
// Two kinds of series, sampled every 0.1 s over RUN_SECONDS (default 300, the SJ-10 runs):
//   even:    AR(1) about 0, sd 0.03, correlation time tau_c (the even state; the answer is
//            "not segregated"); no particle floor, so the block test alone decides;
//   plateau: a step to 0.32 at 100 s plus the same noise at sd 0.01 (a segregated run's
//            plateau; the answer is "segregated"), with N = 2400's floor.
// For each tau_c and min_blocks: the fraction called segregated, not segregated and not
// resolved. The nominal false-call rate of the even series is 0.27 % (3 sigma two-sided).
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

struct Counts {
  int segregated = 0, not_segregated = 0, not_resolved = 0;
};

struct Rule {
  const char* name;
  std::size_t min_blocks, min_blocks_strong;
  double strong_margin;
};

constexpr Rule kRules[] = {{"10 (v4)", 10, 10, 1.0}, {"4", 4, 4, 1.0}, {"10, strong 4 x1", 10, 4, 1.0},
                           {"10, strong 4 x2", 10, 4, 2.0}, {"10, strong 4 x3", 10, 4, 3.0}};

Counts classify(bool plateau, double tau_c, const Rule& rule, int trials, double run, Gaussian& g) {
  const double dt = 0.1, sd = plateau ? 0.01 : 0.03;
  const double phi = std::exp(-dt / tau_c), kick = sd * std::sqrt(1.0 - phi * phi);
  const auto samples = static_cast<std::size_t>(std::llround(run / dt)) + 1;
  std::vector<double> t(samples), e(samples);
  SegregationSettings s = plateau ? segregation_settings_for(2400.0) : SegregationSettings{};
  s.min_blocks = rule.min_blocks;
  s.min_blocks_strong = rule.min_blocks_strong;
  s.strong_margin = rule.strong_margin;
  Counts c;
  for (int k = 0; k < trials; ++k) {
    double x = sd * g();
    for (std::size_t i = 0; i < samples; ++i) {
      t[i] = static_cast<double>(i) * dt;
      e[i] = x + (plateau && t[i] >= 100.0 ? 0.32 : 0.0);
      x = phi * x + kick * g();
    }
    const SegregationResult r = analyze_segregation(t, e, s);
    c.segregated += r.verdict == SegregationVerdict::segregated;
    c.not_segregated += r.verdict == SegregationVerdict::not_segregated;
    c.not_resolved += r.verdict == SegregationVerdict::not_resolved;
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 2000;
  const double run = argc > 2 ? std::atof(argv[2]) : 300.0;
  if (trials < 1 || !(run > 120.0)) {
    std::fprintf(stderr, "usage: granseg_segregation_calls [TRIALS >= 1] [RUN_SECONDS > 120]\n");
    return 2;
  }
  std::printf("%d series of %.0f s per row (steady window %.0f s); %% segregated / not segregated / not resolved\n\n",
              trials, run, 0.25 * run);
  std::printf("| series | tau_c [s] |");
  for (const Rule& rule : kRules) std::printf(" %s |", rule.name);
  std::printf("\n|---|---|");
  for (std::size_t k = 0; k < std::size(kRules); ++k) std::printf("---|");
  std::printf("\n");
  Gaussian g(20261218);
  for (const bool plateau : {false, true}) {
    for (const double tau_c : {0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 15.0, 30.0}) {
      std::printf("| %s | %.1f |", plateau ? "plateau 0.32" : "even", tau_c);
      for (const Rule& rule : kRules) {
        const Counts c = classify(plateau, tau_c, rule, trials, run, g);
        const double f = 100.0 / trials;
        std::printf(" %.2f / %.1f / %.1f |", f * c.segregated, f * c.not_segregated, f * c.not_resolved);
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  return 0;
}
