#include "scenario/scenario_parts.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include <fmt/format.h>

#include "measure/containment_guard.hpp"
#include "measure/density_profile.hpp"
#include "measure/energy_budget.hpp"
#include "measure/progress_reporter.hpp"
#include "measure/snapshot_writer.hpp"

namespace granseg {

ContactMaterial material_of(const ContactMaterialConfig& c) {
  return {c.stiffness, c.restitution, c.friction, c.tangential_damping};
}

SystemSetup base_setup(const Config& c) {
  SystemSetup setup;
  setup.particles = ParticleStore::spheres(c.particles.radius, c.particles.density);
  setup.pair_material = material_of(c.contact.particle);
  setup.wall_material = material_of(c.contact.wall);
  setup.lever_arm = c.contact.lever_arm == "contact_point" ? LeverArm::kContactPoint : LeverArm::kRadius;
  setup.gravity = {c.gravity.vector[0], c.gravity.vector[1], c.gravity.vector[2]};
  setup.dt = *c.run.dt;
  setup.skin = c.neighbor.skin;
  setup.threads = static_cast<int>(c.run.threads);
  return setup;
}

std::vector<ParticleState> initial_state(const Config& c, const std::vector<Box>& regions,
                                         const std::vector<std::size_t>& counts) {
  std::vector<ParticleState> state;
  if (c.particles.initial_state.empty()) {
    Rng rng(static_cast<std::uint64_t>(c.run.seed));
    try {
      for (std::size_t k = 0; k < regions.size(); ++k)
        add_random_gas(state, counts[k], c.particles.radius, regions[k], c.particles.initial_speed, rng);
    } catch (const PlacementError& e) {
      throw ConfigError("particles.count", fmt::format("{}: more particles than fit", e.what()));
    }
    return state;
  }
  try {
    state = read_particle_csv(c.particles.initial_state);
  } catch (const InputFileError& e) {
    throw ConfigError("particles.initial_state", e.what());
  }
  if (state.size() != static_cast<std::size_t>(c.particles.count))
    throw ConfigError("particles.count", fmt::format("{} but particles.initial_state '{}' holds {} particles",
                                                     c.particles.count, c.particles.initial_state, state.size()));
  return state;
}

void check_inside(const std::vector<ParticleState>& state, const std::vector<PlaneWall>& walls,
                  const std::vector<DividerPlate>& plates) {
  for (std::size_t i = 0; i < state.size(); ++i) {
    const Vec3& r = state[i].position;
    for (const DividerPlate& d : plates)
      if (d.inside_solid(r.x, r.y, r.z))
        throw ConfigError("particles.initial_state",
                          fmt::format("particle {} at ({:g}, {:g}, {:g}) m is inside the divider '{}' (y in [{:g}, "
                                      "{:g}] m off its window)", i, r.x, r.y, r.z, d.name, d.y0 - d.half_thickness,
                                      d.y0 + d.half_thickness));
    for (const PlaneWall& w : walls) {
      const int t0 = w.tangent_axis(0), t1 = w.tangent_axis(1);
      const PlaneWallAt at_start = w.at(0.0);
      if (!at_start.covers(r[t0], r[t1])) continue;
      if (!(at_start.distance(r[w.axis]) > 0.0))
        throw ConfigError("particles.initial_state",
                          fmt::format("particle {} at ({:g}, {:g}, {:g}) m is outside the cell (beyond wall '{}')", i,
                                      r.x, r.y, r.z, w.name));
    }
  }
}

namespace {

// An initial state with an overlap the containment guard would stop at (run.max_overlap_fraction
// of R, pair or wall) is refused before the run, naming the particles: read from a file, it is
// input (a random gas is placed without overlaps: its pairs are not searched). Pairs through a
// grid of 2R cells, sorted by cell.
void check_overlaps(const std::vector<ParticleState>& state, const std::vector<PlaneWall>& walls, double radius,
                    double max_overlap_fraction, bool pairs) {
  const double limit = max_overlap_fraction * radius, d0 = 2.0 * radius;
  for (std::size_t i = 0; i < state.size(); ++i) {
    const Vec3& r = state[i].position;
    for (const PlaneWall& w : walls) {
      const PlaneWallAt at_start = w.at(0.0);
      if (!at_start.covers(r[w.tangent_axis(0)], r[w.tangent_axis(1)])) continue;
      const double overlap = radius - at_start.distance(r[w.axis]);
      if (overlap > limit)
        throw ConfigError("particles.initial_state",
                          fmt::format("particle {} at ({:g}, {:g}, {:g}) m overlaps wall '{}' by {:.3g} R, more than "
                                      "run.max_overlap_fraction = {:g}",
                                      i, r.x, r.y, r.z, w.name, overlap / radius, max_overlap_fraction));
    }
  }
  if (!pairs) return;
  using Key = std::array<std::int64_t, 3>;
  const auto key_of = [&](const Vec3& r) {
    return Key{static_cast<std::int64_t>(std::floor(r.x / d0)), static_cast<std::int64_t>(std::floor(r.y / d0)),
               static_cast<std::int64_t>(std::floor(r.z / d0))};
  };
  std::vector<std::pair<Key, std::size_t>> cells(state.size());
  for (std::size_t i = 0; i < state.size(); ++i) cells[i] = {key_of(state[i].position), i};
  std::sort(cells.begin(), cells.end());
  for (std::size_t i = 0; i < state.size(); ++i) {
    const Vec3& a = state[i].position;
    const Key k = key_of(a);
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const Key n{k[0] + dx, k[1] + dy, k[2] + dz};
          auto it = std::lower_bound(cells.begin(), cells.end(), std::pair<Key, std::size_t>{n, 0});
          for (; it != cells.end() && it->first == n; ++it) {
            const std::size_t j = it->second;
            if (j <= i) continue;
            const Vec3& b = state[j].position;
            const double ex = a.x - b.x, ey = a.y - b.y, ez = a.z - b.z;
            const double overlap = d0 - std::sqrt(ex * ex + ey * ey + ez * ez);
            if (overlap > limit)
              throw ConfigError("particles.initial_state",
                                fmt::format("particles {} and {} at ({:g}, {:g}, {:g}) and ({:g}, {:g}, {:g}) m overlap "
                                            "by {:.3g} R, more than run.max_overlap_fraction = {:g}",
                                            i, j, a.x, a.y, a.z, b.x, b.y, b.z, overlap / radius,
                                            max_overlap_fraction));
          }
        }
  }
}

}  // namespace

Scenario make_scenario(const Config& c, SystemSetup setup, const std::vector<ParticleState>& state) {
  check_inside(state, setup.walls, setup.plates);
  check_overlaps(state, setup.walls, c.particles.radius, c.run.max_overlap_fraction,
                 !c.particles.initial_state.empty());
  for (const auto& s : state) setup.particles.add(s.position, s.velocity, s.angular_velocity);
  Scenario sc;
  sc.config = c;
  sc.system = std::make_unique<System>(std::move(setup));
  sc.total_steps = steps_in(c.run.duration, *c.run.dt);
  sc.steady.blocks = static_cast<std::size_t>(c.measure.blocks);
  if (c.run.until_steady) {
    sc.steady_chunk_steps = adaptive_chunk_steps(sc.total_steps);
  } else {
    sc.steady.start = *c.measure.steady_start;
    sc.steady.end = c.run.duration;
  }
  return sc;
}

void add_standard_observers(Scenario& sc, const Config& c, const std::filesystem::path& out_dir,
                            std::vector<TimeSeriesColumns*> cell_columns) {
  const double dt = *c.run.dt;
  auto energy = std::make_unique<EnergyBudget>();
  std::vector<TimeSeriesColumns*> columns{energy.get()};
  columns.insert(columns.end(), cell_columns.begin(), cell_columns.end());
  auto timeseries = std::make_unique<TimeSeriesWriter>(
      steps_in(c.run.output_interval, dt), out_dir.empty() ? std::filesystem::path{} : out_dir / "timeseries.csv",
      std::move(columns));
  sc.timeseries = timeseries.get();
  // The energy budget tracks every step's overlap, so it goes before the writer.
  sc.observers.insert(sc.observers.begin(), std::move(energy));
  const auto slabs = static_cast<std::size_t>(c.measure.profile_slabs);
  const std::uint64_t sample_every = steps_in(c.measure.sample_interval, dt);
  sc.observers.push_back(sc.steady_chunk_steps
                             ? std::make_unique<DensityProfile>(DensityProfile::until_steady(
                                   c.cell.length, slabs, sample_every, sc.steady_chunk_steps, sc.total_steps,
                                   sc.steady.blocks))
                             : std::make_unique<DensityProfile>(c.cell.length, slabs, sample_every, sc.steady));
  sc.observers.push_back(std::make_unique<ContainmentGuard>(static_cast<std::uint64_t>(c.measure.containment_check_steps),
                                                               c.run.max_overlap_fraction));
  if (c.run.snapshot_interval > 0.0 && !out_dir.empty())
    sc.observers.push_back(std::make_unique<SnapshotWriter>(steps_in(c.run.snapshot_interval, dt), out_dir));
  sc.observers.push_back(std::move(timeseries));
  sc.observers.push_back(std::make_unique<ProgressReporter>(c.run.progress_interval, sc.total_steps));
}

}  // namespace granseg
