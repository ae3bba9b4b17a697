#pragma once
// A smooth F(N) from a measured table, for the flux model. Two ways, chosen by the user:
//
// * log_cubic (default): a weighted least-squares fit of ln F as a cubic polynomial in ln N,
//       F(N) = exp(c0 + c1 u + c2 u^2 + c3 u^3),  u = ln N,
//   weights (F_i / sigma_i)^2 (the variance of ln F_i is (sigma_i / F_i)^2; equal weights when
//   a table has no errors). Smooth, and it averages the measurement noise out instead of
//   turning every bump of the data into extra fixed points of the model. Below the smallest
//   tabulated N it continues as F(N_min) (N / N_min)^s with s the fit's log-slope at N_min
//   (about 1: a dilute gas hits a window at a rate proportional to N), so F(0) = 0 with F and
//   F' continuous. The summary reports chi^2 per degree of freedom, to judge the fit.
// * pchip: the monotone-preserving piecewise cubic Hermite interpolant (Fritsch-Carlson;
//   Boost.Math) through (0, 0) and the tabulated points. Between two neighbouring points F
//   stays between their values: no maximum or minimum the data lack, but every one they have.
//
// Either way F is defined on [0, N_max] (the largest tabulated N), not extrapolated beyond.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flux/flux_table.hpp"

namespace boost::math::interpolators {
template <class RandomAccessContainer>
class pchip;
}

namespace granseg {

enum class FluxSmoothing { log_cubic, pchip };
FluxSmoothing flux_smoothing_from(const std::string& name);  // "log-cubic" or "pchip"; throws FluxTableError
const char* to_string(FluxSmoothing s);

class FluxFunction {
 public:
  // Needs at least 3 points with distinct N >= 1 (5 for log_cubic, positive rates). Throws
  // FluxTableError otherwise.
  explicit FluxFunction(const std::vector<FluxPoint>& points, FluxSmoothing smoothing = FluxSmoothing::pchip);
  ~FluxFunction();
  FluxFunction(const FluxFunction&);
  FluxFunction& operator=(const FluxFunction&);

  double operator()(double n) const;  // collisions per second; n in [0, n_max()]
  double derivative(double n) const;
  double n_max() const { return n_max_; }
  FluxSmoothing smoothing() const { return smoothing_; }
  std::string description() const;

  struct Peak {
    double n;     // argmax F
    double rate;  // max F
  };
  // Global maximum of F on [0, n_max].
  Peak peak() const;
  // The first local maximum from N = 0 on: where F' first turns from + to -. The symmetric
  // state of Eq. 10 loses stability there (F'(N/2) < 0 beyond it), so N_c = 2 n of this peak;
  // with a single maximum it is the global one. Empty when F rises up to n_max.
  std::optional<Peak> first_maximum() const;

  // log_cubic only: coefficients c0..c3 of ln F in powers of u = ln N, and the fit's chi^2 per
  // degree of freedom against the table (with its errors; 0 dof or no errors: NaN).
  const std::array<double, 4>& coefficients() const { return c_; }
  double chi2_per_dof() const { return chi2_per_dof_; }

 private:
  Peak refine_maximum(double lo, double hi, double grid_n) const;  // the maximum in [lo, hi] near grid_n
  double log_fit(double u) const;        // c0 + c1 u + c2 u^2 + c3 u^3
  double log_fit_slope(double u) const;  // d/du of it

  FluxSmoothing smoothing_;
  double n_max_ = 0.0, n_min_ = 0.0;
  std::shared_ptr<const boost::math::interpolators::pchip<std::vector<double>>> f_;
  std::array<double, 4> c_{};
  double chi2_per_dof_ = 0.0;
};

}  // namespace granseg
