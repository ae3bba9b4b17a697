#include "flux/flux_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include <boost/math/tools/roots.hpp>
#include <boost/numeric/odeint.hpp>
#include <fmt/format.h>

namespace granseg {

const char* to_string(Stability s) {
  switch (s) {
    case Stability::stable: return "stable";
    case Stability::unstable: return "unstable";
    case Stability::marginal: return "marginal";
  }
  return "?";
}

namespace {

Stability stability_of(double slope) {
  if (slope < 0.0) return Stability::stable;
  if (slope > 0.0) return Stability::unstable;
  return Stability::marginal;
}

FixedPoint make_fixed_point(const FluxFunction& f, double total, double n1) {
  FixedPoint p;
  p.n1 = n1;
  p.eps = std::abs(n1 - 0.5 * total) / total;
  p.slope = -f.derivative(n1) - f.derivative(total - n1);
  p.stability = stability_of(p.slope);
  if (p.stability == Stability::marginal) {
    // A zero slope (PCHIP is flat at every extremum of the data): the flow on either side
    // decides. Stable when it points back toward the point from both sides.
    const double d = 1e-6 * total;
    if (n1 - d >= 0.0 && n1 + d <= total) {
      const auto g = [&](double x) { return f(total - x) - f(x); };
      const double below = g(n1 - d), above = g(n1 + d);
      if (below > 0.0 && above < 0.0) p.stability = Stability::stable;
      else if (below < 0.0 && above > 0.0) p.stability = Stability::unstable;
    }
  }
  return p;
}

void check_total(const FluxFunction& f, double total) {
  if (!(total > 0.0) || !std::isfinite(total)) throw std::invalid_argument(fmt::format("total N = {} must be > 0", total));
  if (total > f.n_max()) {
    throw std::invalid_argument(fmt::format(
        "total N = {} exceeds the flux table's largest N ({}): N_1 can reach N, and F is not extrapolated", total,
        f.n_max()));
  }
}

}  // namespace

std::vector<FixedPoint> fixed_points(const FluxFunction& f, double total, int grid) {
  check_total(f, total);
  const double half = 0.5 * total;
  const auto g = [&](double x) { return f(total - x) - f(x); };  // dN_1/dt at N_1 = x
  std::vector<FixedPoint> out;
  // Roots in [0, N/2): sign changes of g between grid nodes; the node at N/2 itself (always a
  // root) is left out, and a node where g is exactly 0 is a root of its own.
  const double h = half / grid;
  double x_prev = 0.0, g_prev = g(0.0);
  if (g_prev == 0.0) out.push_back(make_fixed_point(f, total, 0.0));
  for (int i = 1; i < grid; ++i) {
    const double x = i * h, gx = g(x);
    if (gx == 0.0) {
      out.push_back(make_fixed_point(f, total, x));
    } else if (g_prev != 0.0 && (gx > 0.0) != (g_prev > 0.0)) {
      boost::uintmax_t iterations = 200;
      const auto bracket = boost::math::tools::toms748_solve(
          g, x_prev, x, g_prev, gx, boost::math::tools::eps_tolerance<double>(52), iterations);
      out.push_back(make_fixed_point(f, total, 0.5 * (bracket.first + bracket.second)));
    }
    x_prev = x;
    g_prev = gx;
  }
  const std::size_t lower = out.size();
  out.push_back(make_fixed_point(f, total, half));
  for (std::size_t i = lower; i-- > 0;) out.push_back(make_fixed_point(f, total, total - out[i].n1));
  return out;
}

ModelSolution solve_flux_model(const FluxFunction& f, const ModelOptions& o) {
  check_total(f, o.total);
  if (!(o.n1_initial >= 0.0 && o.n1_initial <= o.total)) {
    throw std::invalid_argument(fmt::format("initial N_1 = {} must lie in [0, N = {}]", o.n1_initial, o.total));
  }
  if (!(o.duration > 0.0) || !std::isfinite(o.duration)) {
    throw std::invalid_argument(fmt::format("duration {} must be > 0", o.duration));
  }
  if (!(o.sample_interval > 0.0) || o.sample_interval > o.duration) {
    throw std::invalid_argument(
        fmt::format("sample interval {} must be > 0 and at most the duration {}", o.sample_interval, o.duration));
  }
  if (!(o.abs_tolerance > 0.0) || !(o.rel_tolerance > 0.0)) {
    throw std::invalid_argument("ODE tolerances must be > 0");
  }
  using State = std::array<double, 2>;
  namespace odeint = boost::numeric::odeint;
  // The stages of a step may probe N_1 a rounding error outside [0, N], where F is undefined;
  // the exchange rates there are those at the boundary.
  const auto rate = [&](double n) { return f(std::clamp(n, 0.0, o.total)); };
  const auto rhs = [&](const State& x, State& dxdt, double) {
    const double exchange = rate(x[1]) - rate(x[0]);  // net flow 2 -> 1
    dxdt[0] = exchange;
    dxdt[1] = -exchange;
  };
  // Samples at k * sample_interval, computed by index so that they do not accumulate rounding.
  const auto samples = static_cast<std::size_t>(std::floor(o.duration / o.sample_interval + 1e-9)) + 1;
  std::vector<double> times(samples);
  for (std::size_t k = 0; k < samples; ++k) times[k] = static_cast<double>(k) * o.sample_interval;
  ModelSolution sol;
  sol.t.reserve(samples);
  sol.n1.reserve(samples);
  sol.n2.reserve(samples);
  State x{o.n1_initial, o.total - o.n1_initial};
  auto stepper = odeint::make_dense_output(o.abs_tolerance, o.rel_tolerance, odeint::runge_kutta_dopri5<State>());
  sol.steps = odeint::integrate_times(stepper, rhs, x, times.begin(), times.end(), o.sample_interval,
                                      [&](const State& s, double t) {
                                        sol.t.push_back(t);
                                        sol.n1.push_back(s[0]);
                                        sol.n2.push_back(s[1]);
                                      });
  return sol;
}

FluxModelRun run_flux_model(const FluxFunction& f, const ModelOptions& options) {
  FluxModelRun r;
  r.solution = solve_flux_model(f, options);
  r.eps1.resize(r.solution.t.size());
  for (std::size_t i = 0; i < r.solution.t.size(); ++i) r.eps1[i] = eps1_of(r.solution.n1[i], options.total);
  SegregationSettings settings = segregation_settings_for(options.total);
  settings.deterministic = true;  // the model's N_1(t) has no fluctuation (segregation.cpp)
  r.segregation = analyze_segregation(r.solution.t, r.eps1, settings);
  r.fixed_points = fixed_points(f, options.total);
  return r;
}

}  // namespace granseg
