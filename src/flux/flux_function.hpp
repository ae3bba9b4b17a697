#pragma once
// A smooth F(N) from a measured table, for the flux model. Three ways, chosen by the user:
//
// * makima (default): the modified Akima interpolant (Boost.Math) through (0, 0) and the
//   tabulated points. Its node slopes are weighted averages of the neighbouring secants, so a
//   maximum of F may lie between two nodes (PCHIP pins every extremum of the data to a node) and
//   it follows a peaked, flat-topped or skewed F alike: on such analytic families sampled every
//   50 particles N_c is within 0.3 % and the fixed points' eps within 0.001 (tested), where
//   PCHIP is off by up to half a node spacing (3.5 %) and the log-cubic fit by 4-34 %. It interpolates the noise too: the uncertainty that gives N_c comes from
//   flux/flux_uncertainty.hpp.
// * log_cubic: a weighted least-squares fit of ln F as a cubic polynomial in ln N,
//       F(N) = exp(c0 + c1 u + c2 u^2 + c3 u^3),  u = ln N,
//   weights (F_i / sigma_i)^2 (the variance of ln F_i is (sigma_i / F_i)^2; equal weights when
//   a table has no errors). Smooth, and it averages the measurement noise out instead of
//   turning every bump of the data into extra fixed points of the model. Below the smallest
//   tabulated N it continues as F(N_min) (N / N_min)^s with s the fit's log-slope at N_min
//   (about 1: a dilute gas hits a window at a rate proportional to N), so F(0) = 0 with F and
//   F' continuous. Biased wherever F is not of that shape: the summary reports chi^2 per degree
//   of freedom and its p-value, and `granseg model` warns when the fit is poor.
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
template <class RandomAccessContainer>
class makima;
}

namespace granseg {

enum class FluxSmoothing { makima, pchip, log_cubic };
FluxSmoothing flux_smoothing_from(const std::string& name);  // "makima", "pchip", "log-cubic"; throws FluxTableError
const char* to_string(FluxSmoothing s);

class FluxFunction {
 public:
  // Needs at least 3 points with distinct N >= 1 (5 for log_cubic, positive rates). Throws
  // FluxTableError otherwise.
  explicit FluxFunction(const std::vector<FluxPoint>& points, FluxSmoothing smoothing = FluxSmoothing::makima);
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

  // log_cubic only: coefficients c0..c3 of ln F in powers of u = ln N, the fit's chi^2 per
  // degree of freedom against the table (with its errors; 0 dof or no errors: NaN), and the
  // probability of a chi^2 at least this large if the fit's shape were right (NaN likewise).
  // The interpolants pass through every point: no chi^2.
  const std::array<double, 4>& coefficients() const { return c_; }
  double chi2_per_dof() const { return chi2_per_dof_; }
  double chi2_p_value() const { return chi2_p_value_; }

 private:
  Peak refine_maximum(double lo, double hi, double grid_n) const;  // the maximum in [lo, hi] near grid_n
  double log_fit(double u) const;        // c0 + c1 u + c2 u^2 + c3 u^3
  double log_fit_slope(double u) const;  // d/du of it

  FluxSmoothing smoothing_;
  double n_max_ = 0.0, n_min_ = 0.0;
  std::shared_ptr<const boost::math::interpolators::pchip<std::vector<double>>> pchip_;
  std::shared_ptr<const boost::math::interpolators::makima<std::vector<double>>> makima_;
  std::array<double, 4> c_{};
  double chi2_per_dof_ = 0.0, chi2_p_value_ = 0.0;
};

// Whether the table shows `peak` (a maximum of the interpolant built from it): a count below it
// and a count above it whose rate lies below the peak by more than kPeakSignificance of its
// standard errors. Otherwise the maximum is where the data stop (a partial table that starts at
// high N peaks at its first count), or a bump within the noise of a flat or rising table.
inline constexpr double kPeakSignificance = 2.0;
bool table_shows_peak(const std::vector<FluxPoint>& points, const FluxFunction::Peak& peak);
// f's first maximum when the table f was built from shows it, else empty.
std::optional<FluxFunction::Peak> supported_first_maximum(const FluxFunction& f, const std::vector<FluxPoint>& points);
// What a smoothed F without any maximum means, in words for a user: the model predicts no
// segregation at any N up to the table's largest, either because N_c lies beyond the table or
// because the window lies in the dense cluster at the cool end, where the count of wall
// collisions grows with N and no longer stands for crossings (docs/model.md, "Where the premise
// fails": the DEM segregates there while F has no maximum). One text for `model` and `design`.
inline constexpr const char* kNoMaximumReasons =
    "Either the critical N lies beyond the table (measure larger N), or the window lies in the dense cluster at the "
    "cool end, where wall collisions grow with N and do not stand for crossings, and the double cell may segregate "
    "all the same (docs/model.md, \"Where the premise fails\"); confirm such a window with the DEM";
std::string no_maximum_meaning(double n_max);

}  // namespace granseg
