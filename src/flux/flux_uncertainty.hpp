#pragma once
// The flux model's critical N and fixed points with an uncertainty propagated from the flux
// table's errors, by a parametric bootstrap: each replicate draws every rate from a normal
// distribution about the measured value with its standard error, smooths it the same way and
// finds N_c (twice the N of F's first maximum) and, for a total N, the largest stable eps of
// the fixed points (0 when only the even state is stable). The spread of the replicates is the
// uncertainty; a replicate whose F has no maximum, or that the smoothing refuses (a log-cubic
// fit of a negative rate), is counted, not used.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "flux/flux_function.hpp"

namespace granseg {

struct ReplicateSpread {
  std::size_t replicates = 0;  // replicates that gave a value
  double mean = 0.0;
  double standard_deviation = 0.0;  // the uncertainty of the value from the table
  double p16 = 0.0, p84 = 0.0;      // the central 68 % of the replicates
};

struct FluxModelUncertainty {
  std::size_t replicates = 0;
  std::size_t failed = 0;           // replicates the smoothing refused
  std::size_t without_maximum = 0;  // replicates whose F rises over the whole table
  std::optional<ReplicateSpread> critical_total_n;
  std::vector<std::optional<ReplicateSpread>> stable_eps;  // one per total asked for
};

// The spread of values from the replicates (empty when there are none).
std::optional<ReplicateSpread> replicate_spread(std::vector<double> values);

// The bootstrap's replicates one by one: calls `use` with each replicate's smoothed F (the
// table's rates redrawn as above) and returns how many the smoothing refused. The same seed
// gives the same replicates, so every quantity computed from them shares the draws.
std::size_t for_each_flux_replicate(const std::vector<FluxPoint>& points, FluxSmoothing smoothing,
                                    std::size_t replicates, std::uint64_t seed,
                                    const std::function<void(const FluxFunction&)>& use);

// The largest eps among the stable fixed points at total N (0 when only N/2 is stable); grid:
// the root bracketing of fixed_points.
double largest_stable_eps(const FluxFunction& f, double total, int grid = 4000);

// totals: where to give the stable eps (each <= the table's largest N). The replicates' fixed
// points are bracketed on 1000 cells (a particle or finer for N <= 2000), enough for a spread.
FluxModelUncertainty bootstrap_flux_model(const std::vector<FluxPoint>& points, FluxSmoothing smoothing,
                                          const std::vector<double>& totals, std::size_t replicates = 200,
                                          std::uint64_t seed = 1);

}  // namespace granseg
