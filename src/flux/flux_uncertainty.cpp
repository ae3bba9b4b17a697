#include "flux/flux_uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "flux/flux_model.hpp"

namespace granseg {
namespace {

// Quantile by linear interpolation between order statistics (sorted input).
double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - static_cast<double>(lo));
}

}  // namespace

std::optional<ReplicateSpread> replicate_spread(std::vector<double> v) {
  if (v.empty()) return std::nullopt;
  std::sort(v.begin(), v.end());
  ReplicateSpread s;
  s.replicates = v.size();
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.standard_deviation = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  s.p16 = quantile(v, 0.16);
  s.p84 = quantile(v, 0.84);
  return s;
}

double largest_stable_eps(const FluxFunction& f, double total, int grid) {
  double eps = 0.0;
  for (const auto& p : fixed_points(f, total, grid))
    if (p.stability == Stability::stable) eps = std::max(eps, p.eps);
  return eps;
}

std::size_t for_each_flux_replicate(const std::vector<FluxPoint>& points, FluxSmoothing smoothing,
                                    std::size_t replicates, std::uint64_t seed,
                                    const std::function<void(const FluxFunction&)>& use) {
  std::mt19937_64 gen(seed);
  std::normal_distribution<double> normal;
  std::size_t refused = 0;
  for (std::size_t k = 0; k < replicates; ++k) {
    std::vector<FluxPoint> drawn = points;
    for (auto& p : drawn) p.rate += p.rate_stderr * normal(gen);
    std::optional<FluxFunction> f;
    try {
      f.emplace(drawn, smoothing);
    } catch (const FluxTableError&) {
      ++refused;
      continue;
    }
    use(*f);
  }
  return refused;
}

FluxModelUncertainty bootstrap_flux_model(const std::vector<FluxPoint>& points, FluxSmoothing smoothing,
                                          const std::vector<double>& totals, std::size_t replicates,
                                          std::uint64_t seed) {
  FluxModelUncertainty u;
  u.replicates = replicates;
  std::vector<double> nc;
  std::vector<std::vector<double>> eps(totals.size());
  u.failed = for_each_flux_replicate(points, smoothing, replicates, seed, [&](const FluxFunction& f) {
    if (const auto m = f.first_maximum()) {
      nc.push_back(2.0 * m->n);
    } else {
      ++u.without_maximum;
    }
    for (std::size_t i = 0; i < totals.size(); ++i) eps[i].push_back(largest_stable_eps(f, totals[i], 1000));
  });
  u.critical_total_n = replicate_spread(nc);
  for (auto& e : eps) u.stable_eps.push_back(replicate_spread(std::move(e)));
  return u;
}

}  // namespace granseg
