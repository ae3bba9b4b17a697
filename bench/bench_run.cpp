// Whole-run benchmark: a shipped scenario stepped for a fixed number of steps with all its
// observers, as `granseg run` does, but without writing files.
//
//   granseg_bench_run CASE [STEPS] [WARMUP_SECONDS] [THREADS]
//   CASE: single1000 | single2000 | double2400 | gravity2400[@F] | bed<N> | floor<N> (free flight of N particles)
//   gravity2400@F: the same with the piston at F Hz instead of 9.12 (A = 3 mm: Gamma = 0.0362 F^2),
//   the drives of Fig. 10b/12 (12.9, 20.3, 28.8 Hz: Gamma 2, 5, 10), where the bed lifts off.
//   bed<N>: the single cell with N particles and g = 9.81 m/s^2 along +x, towards the piston
//   (f = 10 Hz, A = 3 mm, Gamma 1.2): a dense bed bouncing on the piston once it has settled
//   (warm up about 1 s), the contact-heavy case of bench/vs_lammps --gravity.
//
// Prints one line: case, N, steps, wall s, ns per particle-step, steps/s, peak RSS and its
// increase per particle, and what the step had to do: list pairs and contacts at the end, list
// rebuilds while timed. WARMUP_SECONDS of simulated time run first (untimed) so the timing
// can be taken in a steady state instead of the initial dilute gas.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/rng.hpp"
#include "scenario/scenario.hpp"

using namespace granseg;

namespace {

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

Config case_config(const std::string& name) {
  const bool double_cell = name.rfind("double", 0) == 0 || name.rfind("gravity", 0) == 0;
  const bool bed = name.rfind("bed", 0) == 0;
  Config c = load_config(std::string(GRANSEG_SOURCE_DIR) +
                         (double_cell ? "/scenarios/sj10.toml" : "/scenarios/single_cell.toml"));
  c.run.progress_interval = 0;
  c.run.snapshot_interval = 0;
  if (name == "single1000") c.particles.count = 1000;
  else if (name == "single2000") c.particles.count = 2000;
  else if (name == "double2400") c.particles.count = 2400;
  else if (const std::string at = "gravity2400@"; name == "gravity2400" || name.rfind(at, 0) == 0) {
    // Fig. 10b/12's kind of run, by default at Gamma = 1: a dense bed bouncing on the piston,
    // the most contact-heavy state of the studies.
    c.particles.count = 2400;
    c.gravity.vector = {9.81, 0.0, 0.0};
    c.drive.amplitude = 3.0e-3;
    c.drive.frequency = name == "gravity2400" ? 9.12 : std::atof(name.c_str() + at.size());
    if (!(c.drive.frequency > 0.0)) {
      std::fprintf(stderr, "case '%s': the drive frequency after @ must be a positive number\n", name.c_str());
      std::exit(2);
    }
  } else if (bed && std::strtoul(name.c_str() + 3, nullptr, 10) > 0) {
    c.particles.count = static_cast<std::int64_t>(std::strtoul(name.c_str() + 3, nullptr, 10));
    c.gravity.vector = {9.81, 0.0, 0.0};
  } else {
    std::fprintf(stderr, "unknown case '%s' (single1000, single2000, double2400, gravity2400[@F], bed<N>, floor<N>)\n",
                 name.c_str());
    std::exit(2);
  }
  return c;
}

// The practical limit of a step: the same particles, no walls, far apart and nearly at rest,
// so a step is integration plus the (empty) force pass, and the list is never rebuilt.
System free_flight(std::size_t n, int threads) {
  SystemSetup s;
  s.particles = ParticleStore::spheres(0.5e-3, 4500.0);
  Rng rng(1);
  const double spacing = 2e-3;
  const auto side = static_cast<std::size_t>(std::ceil(std::cbrt(static_cast<double>(n))));
  for (std::size_t i = 0; i < n; ++i)
    s.particles.add({spacing * static_cast<double>(i % side), spacing * static_cast<double>((i / side) % side),
                     spacing * static_cast<double>(i / (side * side))},
                    rng.unit_vector() * 1e-6, {});
  s.dt = 3.4e-6;
  s.skin = 0.2e-3;
  s.threads = threads;
  const double extent = spacing * static_cast<double>(side);
  s.domain = {{-1e-3, -1e-3, -1e-3}, {extent, extent, extent}};
  return System(std::move(s));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CASE [STEPS] [WARMUP_SECONDS] [THREADS]\n", argv[0]);
    return 2;
  }
  const std::string name = argv[1];
  const std::uint64_t steps = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 100000;
  const double warmup = argc > 3 ? std::atof(argv[3]) : 0.0;
  const int threads = argc > 4 ? std::atoi(argv[4]) : 1;
  const long rss0 = peak_rss_kib();

  double wall = 0.0;
  std::size_t n = 0, pairs = 0;
  std::uint64_t contacts = 0, builds = 0, builds0 = 0;  // list size and contacts at the end, rebuilds while timed
  if (name.rfind("floor", 0) == 0) {  // floor2000, or floor<N> for another count
    const unsigned long count = std::strtoul(name.c_str() + 5, nullptr, 10);
    if (count == 0) {
      std::fprintf(stderr, "floor<N> needs a particle count, e.g. floor20000\n");
      return 2;
    }
    System s = free_flight(count, threads);
    n = s.size();
    const auto t0 = std::chrono::steady_clock::now();
    for (std::uint64_t k = 0; k < steps; ++k) s.step();
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } else {
    Config c = case_config(name);
    c.run.duration = 1e9;  // stepped by hand below
    c.run.threads = threads;
    Scenario sc = build_scenario(c);
    n = sc.system->size();
    auto obs = sc.observer_list();
    for (auto* o : obs) o->start(*sc.system);
    sc.system->advance(steps_in(warmup, sc.system->dt()) * (warmup > 0.0), obs);
    builds0 = sc.system->neighbor_list().builds();
    const auto t0 = std::chrono::steady_clock::now();
    sc.system->advance(steps, obs);
    wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    pairs = sc.system->neighbor_list().pairs();
    contacts = sc.system->ledger().contacts;
    builds = sc.system->neighbor_list().builds() - builds0;
  }
  const double ps = static_cast<double>(n) * static_cast<double>(steps);
  const long rss = peak_rss_kib();
  std::printf("%-11s threads=%d N=%-5zu steps=%-8llu wall=%8.3f s  %6.2f ns/particle-step  %9.0f steps/s  peak RSS %ld KiB "
              "(+%.0f B/particle)  pairs=%zu contacts=%llu rebuilds=%llu\n",
              name.c_str(), threads, n, static_cast<unsigned long long>(steps), wall, 1e9 * wall / ps,
              static_cast<double>(steps) / wall, rss, 1024.0 * static_cast<double>(rss - rss0) / static_cast<double>(n),
              pairs, static_cast<unsigned long long>(contacts), static_cast<unsigned long long>(builds));
  return 0;
}
