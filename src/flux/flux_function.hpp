#pragma once
// A smooth F(N) from a measured table, for the flux model.
//
// Interpolant: monotone-preserving piecewise cubic Hermite (PCHIP, Fritsch-Carlson; Boost.Math)
// through (0, 0) and the tabulated points. Between two neighbouring points F stays between their
// values, so the model adds no maximum or minimum the measurement does not have, and a local
// extremum of the data is one of F. F(0) = 0: no particles, no collisions. F is defined on
// [0, N_max] (the largest tabulated N); it is not extrapolated beyond.
#include <memory>
#include <vector>

#include "flux/flux_table.hpp"

namespace boost::math::interpolators {
template <class RandomAccessContainer>
class pchip;
}

namespace granseg {

class FluxFunction {
 public:
  // Needs at least 3 points with distinct N >= 1. Throws FluxTableError otherwise.
  explicit FluxFunction(const std::vector<FluxPoint>& points);
  ~FluxFunction();
  FluxFunction(const FluxFunction&);
  FluxFunction& operator=(const FluxFunction&);

  double operator()(double n) const;  // collisions per second; n in [0, n_max()]
  double derivative(double n) const;
  double n_max() const { return n_max_; }

  struct Peak {
    double n;     // argmax F
    double rate;  // max F
  };
  // Global maximum of F on [0, n_max].
  Peak peak() const;

 private:
  double n_max_ = 0.0;
  std::shared_ptr<const boost::math::interpolators::pchip<std::vector<double>>> f_;
};

}  // namespace granseg
