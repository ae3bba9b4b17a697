// Micro-benchmarks (Google Benchmark) of the pieces of a step: the whole step on a dense gas
// (force loop dominated), the same particles in free flight (integration floor), and the
// neighbour-list rebuild.
#include <benchmark/benchmark.h>

#include <cmath>

#include "core/constants.hpp"
#include "core/rng.hpp"
#include "engine/system.hpp"
#include "scenario/initial_state.hpp"

using namespace granseg;

namespace {

constexpr double kR = 0.5e-3;

double cube_side(std::size_t n, double phi) {
  return std::cbrt(static_cast<double>(n) * 4.0 / 3.0 * kPi * kR * kR * kR / phi);
}

// N particles at volume fraction phi in a closed cube, at the given speed, e = 0.8, mu = 0.3.
System gas(std::size_t n, double phi, double speed) {
  const double R = kR;
  const double side = cube_side(n, phi);
  Rng rng(3);
  SystemSetup s;
  s.particles = ParticleStore::spheres(R, 4500.0);
  for (const auto& st : random_gas(n, R, {{R, R, R}, {side - R, side - R, side - R}}, speed, rng))
    s.particles.add(st.position, st.velocity, {});
  for (int axis = 0; axis < 3; ++axis) {
    s.walls.push_back(PlaneWall::make("lo", axis, +1, {0.0, 0.0, 0.0, 0.0}));
    s.walls.push_back(PlaneWall::make("hi", axis, -1, {side, 0.0, 0.0, 0.0}));
  }
  s.dt = 3.4e-6;
  s.skin = 0.2e-3;
  s.domain = {{0, 0, 0}, {side, side, side}};
  return System(std::move(s));
}

void BM_StepDenseGas(benchmark::State& state) {
  System s = gas(static_cast<std::size_t>(state.range(0)), 0.2, 0.1);
  for (auto _ : state) s.step();
  state.counters["ns_per_particle_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(state.range(0)),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_StepFreeFlight(benchmark::State& state) {
  // Dilute and nearly at rest: no contacts except rare wall touches, no rebuilds.
  System s = gas(static_cast<std::size_t>(state.range(0)), 0.001, 1e-7);
  for (auto _ : state) s.step();
  state.counters["ns_per_particle_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(state.range(0)),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_VerletBuild(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  System s = gas(n, 0.2, 0.1);
  const double side = cube_side(n, 0.2);
  VerletList list(2.0 * kR, 0.2e-3, {{0, 0, 0}, {side, side, side}});
  // The engine's path: the store is in cell order (the System sorted it), so cell_order is the
  // identity and build_in_cell_order may reuse its sort.
  const ParticleStore p = s.snapshot();
  std::vector<std::uint32_t> order;
  for (auto _ : state) {
    list.cell_order(p, order);
    list.build_in_cell_order(p);
  }
  state.counters["ns_per_particle"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(state.range(0)),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

}  // namespace

BENCHMARK(BM_StepDenseGas)->Arg(1000)->Arg(2000)->Arg(8000);
BENCHMARK(BM_StepFreeFlight)->Arg(1000)->Arg(2000)->Arg(8000);
BENCHMARK(BM_VerletBuild)->Arg(1000)->Arg(2000)->Arg(8000);
BENCHMARK_MAIN();
