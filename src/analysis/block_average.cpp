#include "analysis/block_average.hpp"

#include <cmath>

namespace granseg {

MeanWithError block_mean(std::span<const double> v) {
  MeanWithError r;
  const std::size_t n = v.size();
  if (n == 0) return r;
  double sum = 0.0;
  for (double x : v) sum += x;
  r.mean = sum / static_cast<double>(n);
  if (n < 2) return r;
  double ss = 0.0;
  for (double x : v) ss += (x - r.mean) * (x - r.mean);
  r.standard_error = std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n));
  return r;
}

}  // namespace granseg
