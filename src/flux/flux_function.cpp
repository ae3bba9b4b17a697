#include "flux/flux_function.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

// Boost 1.74's pchip.hpp calls isnan unqualified (fixed in later releases); make std::isnan
// visible where the template is defined.
namespace boost::math::interpolators {
using std::isnan;
}
#include <boost/math/interpolators/pchip.hpp>
#include <boost/math/tools/minima.hpp>
#include <fmt/format.h>

namespace granseg {

FluxFunction::FluxFunction(const std::vector<FluxPoint>& points) {
  if (points.size() < 3) {
    throw FluxTableError(fmt::format("the flux model needs F at 3 or more particle counts, the table has {}",
                                     points.size()));
  }
  std::vector<double> n{0.0}, f{0.0};
  for (const auto& p : points) {
    if (p.n <= n.back()) throw FluxTableError("flux table points must have increasing N >= 1");
    n.push_back(static_cast<double>(p.n));
    f.push_back(p.rate);
  }
  n_max_ = n.back();
  f_ = std::make_shared<const boost::math::interpolators::pchip<std::vector<double>>>(std::move(n), std::move(f));
}

FluxFunction::~FluxFunction() = default;
FluxFunction::FluxFunction(const FluxFunction&) = default;
FluxFunction& FluxFunction::operator=(const FluxFunction&) = default;

double FluxFunction::operator()(double n) const {
  if (!(n >= 0.0 && n <= n_max_)) {
    throw std::domain_error(fmt::format("F({}) asked for outside the flux table's range [0, {}]", n, n_max_));
  }
  return (*f_)(n);
}

double FluxFunction::derivative(double n) const {
  if (!(n >= 0.0 && n <= n_max_)) {
    throw std::domain_error(fmt::format("F'({}) asked for outside the flux table's range [0, {}]", n, n_max_));
  }
  return f_->prime(n);
}

FluxFunction::Peak FluxFunction::peak() const {
  // A dense scan finds the basin of the global maximum (F may have several local ones when the
  // data are noisy); Brent's method then places it within the scan's cell.
  const int cells = 4000;
  const double h = n_max_ / cells;
  int best = 0;
  for (int i = 1; i <= cells; ++i) {
    if ((*this)(i * h) > (*this)(best * h)) best = i;
  }
  const double lo = std::max(0.0, (best - 1) * h), hi = std::min(n_max_, (best + 1) * h);
  const auto r = boost::math::tools::brent_find_minima([this](double x) { return -(*this)(x); }, lo, hi, 40);
  const double n_brent = r.first, f_brent = -r.second;
  if (f_brent >= (*this)(best * h)) return {n_brent, f_brent};
  return {best * h, (*this)(best * h)};
}

}  // namespace granseg
