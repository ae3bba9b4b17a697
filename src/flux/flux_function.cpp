#include "flux/flux_function.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

// Boost 1.74's pchip.hpp calls isnan unqualified (fixed in later releases); make std::isnan
// visible where the template is defined.
namespace boost::math::interpolators {
using std::isnan;
}
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/interpolators/makima.hpp>
#include <boost/math/interpolators/pchip.hpp>
#include <boost/math/tools/minima.hpp>
#include <fmt/format.h>

namespace granseg {

FluxSmoothing flux_smoothing_from(const std::string& name) {
  if (name == "makima") return FluxSmoothing::makima;
  if (name == "log-cubic") return FluxSmoothing::log_cubic;
  if (name == "pchip") return FluxSmoothing::pchip;
  throw FluxTableError("unknown smoothing '" + name + "' (choose makima, pchip or log-cubic)");
}

const char* to_string(FluxSmoothing s) {
  switch (s) {
    case FluxSmoothing::makima: return "makima";
    case FluxSmoothing::pchip: return "pchip";
    case FluxSmoothing::log_cubic: return "log-cubic";
  }
  return "?";
}

namespace {

// Weighted least squares of y against 1, u, u^2, u^3 via the 4x4 normal equations, solved by
// Gaussian elimination with partial pivoting (Boost 1.74's uBLAS does not build as C++20).
// u is centred and scaled to [-1, 1] inside, which keeps the system well conditioned; the
// returned coefficients are in u.
std::array<double, 4> fit_cubic(const std::vector<double>& u, const std::vector<double>& y,
                                const std::vector<double>& w) {
  double mean = 0.0, sw = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) mean += w[i] * u[i], sw += w[i];
  mean /= sw;
  double scale = 0.0;
  for (double v : u) scale = std::max(scale, std::abs(v - mean));
  if (!(scale > 0.0)) throw FluxTableError("log-cubic fit: all N are equal");
  double a[4][4] = {}, b[4] = {};
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double s = (u[i] - mean) / scale;
    const double p[4] = {1.0, s, s * s, s * s * s};
    for (int r = 0; r < 4; ++r) {
      b[r] += w[i] * p[r] * y[i];
      for (int c = 0; c < 4; ++c) a[r][c] += w[i] * p[r] * p[c];
    }
  }
  for (int col = 0; col < 4; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 4; ++r)
      if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
    if (!(std::abs(a[pivot][col]) > 1e-12 * std::abs(a[0][0]))) {
      throw FluxTableError("log-cubic fit: the table does not determine 4 coefficients");
    }
    std::swap(a[col], a[pivot]);
    std::swap(b[col], b[pivot]);
    for (int r = col + 1; r < 4; ++r) {
      const double factor = a[r][col] / a[col][col];
      for (int c = col; c < 4; ++c) a[r][c] -= factor * a[col][c];
      b[r] -= factor * b[col];
    }
  }
  for (int r = 3; r >= 0; --r) {
    for (int c = r + 1; c < 4; ++c) b[r] -= a[r][c] * b[c];
    b[r] /= a[r][r];
  }
  // b holds d0..d3 in s = (u - mean)/scale; expand to powers of u.
  const double k = 1.0 / scale, m = mean;
  std::array<double, 4> c{};
  c[0] = b[0] - b[1] * m * k + b[2] * m * m * k * k - b[3] * m * m * m * k * k * k;
  c[1] = b[1] * k - 2.0 * b[2] * m * k * k + 3.0 * b[3] * m * m * k * k * k;
  c[2] = b[2] * k * k - 3.0 * b[3] * m * k * k * k;
  c[3] = b[3] * k * k * k;
  return c;
}

}  // namespace

FluxFunction::FluxFunction(const std::vector<FluxPoint>& points, FluxSmoothing smoothing) : smoothing_(smoothing) {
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
  n_min_ = n[1];
  chi2_per_dof_ = chi2_p_value_ = std::numeric_limits<double>::quiet_NaN();  // an interpolant has no chi^2
  if (smoothing_ == FluxSmoothing::pchip) {
    pchip_ = std::make_shared<const boost::math::interpolators::pchip<std::vector<double>>>(std::move(n), std::move(f));
    return;
  }
  if (smoothing_ == FluxSmoothing::makima) {
    makima_ = std::make_shared<const boost::math::interpolators::makima<std::vector<double>>>(std::move(n), std::move(f));
    return;
  }
  if (points.size() < 5) {
    throw FluxTableError(fmt::format("a log-cubic fit needs 5 or more particle counts (4 coefficients and one degree "
                                     "of freedom), the table has {}; use --smooth pchip",
                                     points.size()));
  }
  const bool have_errors = std::all_of(points.begin(), points.end(), [](const FluxPoint& p) { return p.rate_stderr > 0; });
  std::vector<double> u, y, w;
  for (const auto& p : points) {
    if (!(p.rate > 0.0)) {
      throw FluxTableError(fmt::format("a log-cubic fit needs positive rates; F({}) = {} (use --smooth pchip)", p.n,
                                       p.rate));
    }
    u.push_back(std::log(static_cast<double>(p.n)));
    y.push_back(std::log(p.rate));
    w.push_back(have_errors ? (p.rate / p.rate_stderr) * (p.rate / p.rate_stderr) : 1.0);
  }
  c_ = fit_cubic(u, y, w);
  if (!(log_fit_slope(std::log(n_min_)) > 0.0)) {
    throw FluxTableError("the log-cubic fit falls toward the smallest N, so it cannot go to F(0) = 0; measure smaller "
                         "counts or use --smooth pchip");
  }
  if (have_errors && points.size() > 4) {
    double chi2 = 0.0;
    for (const auto& p : points) {
      const double r = (p.rate - (*this)(static_cast<double>(p.n))) / p.rate_stderr;
      chi2 += r * r;
    }
    const auto dof = static_cast<double>(points.size() - 4);
    chi2_per_dof_ = chi2 / dof;
    chi2_p_value_ = boost::math::cdf(boost::math::complement(boost::math::chi_squared(dof), chi2));
  } else {
    chi2_per_dof_ = chi2_p_value_ = std::numeric_limits<double>::quiet_NaN();
  }
}

FluxFunction::~FluxFunction() = default;
FluxFunction::FluxFunction(const FluxFunction&) = default;
FluxFunction& FluxFunction::operator=(const FluxFunction&) = default;

double FluxFunction::log_fit(double u) const { return c_[0] + u * (c_[1] + u * (c_[2] + u * c_[3])); }
double FluxFunction::log_fit_slope(double u) const { return c_[1] + u * (2.0 * c_[2] + u * 3.0 * c_[3]); }

std::string FluxFunction::description() const {
  if (smoothing_ == FluxSmoothing::pchip) {
    return "PCHIP (monotone-preserving piecewise cubic Hermite, Boost.Math) through (0, 0) and the table; no "
           "extrapolation beyond the largest N";
  }
  if (smoothing_ == FluxSmoothing::makima) {
    return "makima (modified Akima piecewise cubic Hermite, Boost.Math) through (0, 0) and the table; no "
           "extrapolation beyond the largest N";
  }
  return "log-cubic: weighted least-squares fit ln F = c0 + c1 u + c2 u^2 + c3 u^3, u = ln N (weights (F/sigma)^2); "
         "below the smallest N, F(N_min) (N/N_min)^s with the fit's log-slope s; no extrapolation beyond the largest N";
}

double FluxFunction::operator()(double n) const {
  if (!(n >= 0.0 && n <= n_max_)) {
    throw std::domain_error(fmt::format("F({}) asked for outside the flux table's range [0, {}]", n, n_max_));
  }
  if (smoothing_ == FluxSmoothing::pchip) return (*pchip_)(n);
  if (smoothing_ == FluxSmoothing::makima) return (*makima_)(n);
  if (n >= n_min_) return std::exp(log_fit(std::log(n)));
  const double u0 = std::log(n_min_);
  return std::exp(log_fit(u0)) * std::pow(n / n_min_, log_fit_slope(u0));
}

double FluxFunction::derivative(double n) const {
  if (!(n >= 0.0 && n <= n_max_)) {
    throw std::domain_error(fmt::format("F'({}) asked for outside the flux table's range [0, {}]", n, n_max_));
  }
  if (smoothing_ == FluxSmoothing::pchip) return pchip_->prime(n);
  if (smoothing_ == FluxSmoothing::makima) return makima_->prime(n);
  if (n == 0.0) {
    const double s = log_fit_slope(std::log(n_min_));
    return s > 1.0 ? 0.0 : s == 1.0 ? std::exp(log_fit(std::log(n_min_))) / n_min_
                                    : std::numeric_limits<double>::infinity();
  }
  // dF/dN = F(N) * (d ln F / d ln N) / N
  const double slope = n >= n_min_ ? log_fit_slope(std::log(n)) : log_fit_slope(std::log(n_min_));
  return (*this)(n)*slope / n;
}

std::optional<FluxFunction::Peak> FluxFunction::first_maximum() const {
  const int cells = 4000;
  const double h = n_max_ / cells;
  for (int i = 1; i < cells; ++i) {
    const double prev = (*this)((i - 1) * h), here = (*this)(i * h), next = (*this)((i + 1) * h);
    if (!(here >= prev && here > next)) continue;
    return refine_maximum((i - 1) * h, (i + 1) * h, i * h);
  }
  return std::nullopt;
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
  return refine_maximum(std::max(0.0, (best - 1) * h), std::min(n_max_, (best + 1) * h), best * h);
}

FluxFunction::Peak FluxFunction::refine_maximum(double lo, double hi, double grid_n) const {
  // Brent's method within the scan cells around the grid's best node; the node itself if Brent
  // does no better (a maximum at the edge of the range).
  const auto r = boost::math::tools::brent_find_minima([this](double x) { return -(*this)(x); }, lo, hi, 40);
  if (-r.second >= (*this)(grid_n)) return {r.first, -r.second};
  return {grid_n, (*this)(grid_n)};
}

bool table_shows_peak(const std::vector<FluxPoint>& points, const FluxFunction::Peak& peak) {
  const auto below_peak_on = [&](bool before) {
    return std::any_of(points.begin(), points.end(), [&](const FluxPoint& p) {
      const auto n = static_cast<double>(p.n);
      return (before ? n < peak.n : n > peak.n) && p.rate + kPeakSignificance * p.rate_stderr < peak.rate;
    });
  };
  return below_peak_on(true) && below_peak_on(false);
}

std::optional<FluxFunction::Peak> supported_first_maximum(const FluxFunction& f, const std::vector<FluxPoint>& points) {
  const auto peak = f.first_maximum();
  if (!peak || !table_shows_peak(points, *peak)) return std::nullopt;
  return peak;
}

std::string no_maximum_meaning(double n_max) {
  return fmt::format("F(N) has no maximum up to N = {:g}, so the flux model predicts no segregation there. {}", n_max,
                     kNoMaximumReasons);
}

}  // namespace granseg
