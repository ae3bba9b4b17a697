#pragma once
// The flux model (paper Eq. 10): two compartments exchange particles through the window at the
// rates the single cell measures,
//
//     dN_1/dt = -F(N_1) + F(N_2),   dN_2/dt = -F(N_2) + F(N_1),   N_1 + N_2 = N.
//
// Fixed points solve F(N_1) = F(N - N_1). The symmetric one N_1 = N/2 always exists and is
// stable when F'(N/2) > 0; F non-monotonic makes it unstable for N/2 beyond the peak of F, so
// the critical total number is twice the N of the first maximum of F (physics-brief section 5
// says "where F peaks"; with one maximum the two agree).
#include <cmath>
#include <string>
#include <vector>

#include "analysis/segregation.hpp"
#include "flux/flux_function.hpp"

namespace granseg {

enum class Stability { stable, unstable, marginal };
const char* to_string(Stability s);

struct FixedPoint {
  double n1 = 0.0;     // N_1 at the fixed point
  double eps = 0.0;    // |N_1 - N/2| / N
  double slope = 0.0;  // d(dN_1/dt)/dN_1 = -F'(N_1) - F'(N - N_1); < 0 is stable
  Stability stability = Stability::marginal;
};

// Every fixed point in [0, N], sorted by N_1 (the symmetric one and mirror pairs
// N_1, N - N_1). Asymmetric roots are bracketed on a grid of `grid` cells over [0, N/2] and
// refined to machine precision (TOMS 748).
std::vector<FixedPoint> fixed_points(const FluxFunction& f, double total, int grid = 4000);

struct ModelSolution {
  std::vector<double> t, n1, n2;
  std::size_t steps = 0;  // accepted steps of the adaptive integrator
};

struct ModelOptions {
  double total = 0.0;            // N
  double n1_initial = 0.0;       // N_1(0)
  double duration = 0.0;         // [s]
  double sample_interval = 0.05; // output spacing [s]
  double abs_tolerance = 1e-8;   // particles
  double rel_tolerance = 1e-10;
};

// The model's start: the DEM starts at exactly N/2 and its fluctuations break the symmetry;
// the deterministic model needs the asymmetry put in by hand, one particle.
inline double seeded_initial_n1(double total) { return std::floor(0.5 * total) + 1.0; }

// Solves Eq. 10 with an adaptive Dormand-Prince 5(4) integrator (Boost.Odeint, dense output) and
// samples it every sample_interval. N_1 and N_2 are integrated as two components, so N_1 + N_2 = N
// is a property of the solution, not of the bookkeeping.
ModelSolution solve_flux_model(const FluxFunction& f, const ModelOptions& options);

// The model run for one total N as `granseg model` reports it: the solution, its eps_1(t), the
// segregation analysis of that series (the DEM's definition, told the series is deterministic)
// and the fixed points. One definition for the CLI and the Python module.
struct FluxModelRun {
  ModelSolution solution;
  std::vector<double> eps1;
  SegregationResult segregation;
  std::vector<FixedPoint> fixed_points;
};
FluxModelRun run_flux_model(const FluxFunction& f, const ModelOptions& options);

}  // namespace granseg
