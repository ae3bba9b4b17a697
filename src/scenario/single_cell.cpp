// The single cell of paper section 3.2.2: a box [0, L] x [0, W] x [0, H], static wall at
// the cool end x = 0, sinusoidal piston at mean position x = L, virtual windows on y = 0.
#include <cmath>

#include <fmt/format.h>

#include "contact/spring_dashpot.hpp"
#include "core/constants.hpp"
#include "measure/containment_guard.hpp"
#include "measure/density_profile.hpp"
#include "measure/energy_budget.hpp"
#include "measure/progress_reporter.hpp"
#include "measure/virtual_window_counter.hpp"
#include "scenario/initial_state.hpp"
#include "scenario/scenario.hpp"

namespace granseg {
namespace {

constexpr double kMaxRandomPackingFraction = 0.30;  // random sequential placement jams near 0.38

Box centre_region(const Config& c) {
  const double R = c.particles.radius;
  // Clear of the piston's whole stroke, so no particle starts inside it whatever the phase.
  return {{R, R, R}, {c.cell.length - c.drive.amplitude - R, c.cell.width - R, c.cell.height - R}};
}

}  // namespace

void check_single_cell(const Config& c) {
  const double R = c.particles.radius, L = c.cell.length, A = c.drive.amplitude;
  if (c.cell.width <= 2.0 * R)
    throw ConfigError("cell.width", fmt::format("{:g} m leaves no room for a particle of radius {:g} m", c.cell.width, R));
  if (c.cell.height <= 2.0 * R)
    throw ConfigError("cell.height", fmt::format("{:g} m leaves no room for a particle of radius {:g} m", c.cell.height, R));
  if (L - A <= 2.0 * R)
    throw ConfigError("drive.amplitude", fmt::format("{:g} m: the piston stroke reaches within 2R of the cool end "
                                                     "(cell.length = {:g} m)", A, L));
  for (std::size_t k = 0; k < c.virtual_windows.size(); ++k) {
    const auto& w = c.virtual_windows[k];
    const double lo = w.center - 0.5 * w.width, hi = w.center + 0.5 * w.width;
    if (lo < 0.0 || hi > L)
      throw ConfigError(fmt::format("virtual_windows[{}].center", k),
                        fmt::format("window '{}' spans x = [{:g}, {:g}] m, outside its wall [0, {:g}] m", w.name, lo, hi, L));
    if (w.name.empty()) throw ConfigError(fmt::format("virtual_windows[{}].name", k), "a window needs a name");
    for (std::size_t j = 0; j < k; ++j)
      if (c.virtual_windows[j].name == w.name)
        throw ConfigError(fmt::format("virtual_windows[{}].name", k), fmt::format("\"{}\" is used twice", w.name));
  }
  if (c.particles.initial_state.empty()) {
    const double v_particles = static_cast<double>(c.particles.count) * 4.0 / 3.0 * kPi * R * R * R;
    const double v_cell = (L - A) * c.cell.width * c.cell.height;
    if (v_particles > kMaxRandomPackingFraction * v_cell)
      throw ConfigError("particles.count",
                        fmt::format("{} particles of radius {:g} m fill {:.0f}% of the cell volume clear of the piston; "
                                    "random placement is limited to {:.0f}%: more particles than fit",
                                    c.particles.count, R, 100.0 * v_particles / v_cell, 100.0 * kMaxRandomPackingFraction));
  }
}

Scenario build_single_cell(const Config& c, const std::filesystem::path& out_dir) {
  const double R = c.particles.radius, L = c.cell.length, W = c.cell.width, H = c.cell.height;
  const double A = c.drive.amplitude;
  const double dt = *c.run.dt;

  SystemSetup setup;
  setup.particles = ParticleStore::spheres(R, c.particles.density);
  std::vector<ParticleState> state;
  if (c.particles.initial_state.empty()) {
    Rng rng(static_cast<std::uint64_t>(c.run.seed));
    try {
      state = random_gas(static_cast<std::size_t>(c.particles.count), R, centre_region(c), c.particles.initial_speed, rng);
    } catch (const PlacementError& e) {
      throw ConfigError("particles.count", fmt::format("{}: more particles than fit", e.what()));
    }
  } else {
    try {
      state = read_particle_csv(c.particles.initial_state);
    } catch (const InputFileError& e) {
      throw ConfigError("particles.initial_state", e.what());
    }
    if (state.size() != static_cast<std::size_t>(c.particles.count))
      throw ConfigError("particles.count", fmt::format("{} but particles.initial_state '{}' holds {} particles",
                                                       c.particles.count, c.particles.initial_state, state.size()));
  }
  for (const auto& s : state) setup.particles.add(s.position, s.velocity, s.angular_velocity);

  SinusoidalMotion still;
  SinusoidalMotion piston{L, A, c.drive.frequency, c.drive.phase};
  auto plane = [](std::string name, int axis, int side, SinusoidalMotion m) {
    PlaneWall w;
    w.name = std::move(name);
    w.axis = axis;
    w.side = side;
    w.motion = m;
    return w;
  };
  setup.walls.push_back(plane("cool_end", 0, +1, still));
  setup.walls.push_back(plane("piston", 0, -1, piston));
  setup.walls.push_back(plane("side_y0", 1, +1, still));
  const std::uint32_t window_wall = 2;
  setup.walls.push_back(plane("side_yW", 1, -1, SinusoidalMotion{W, 0, 0, 0}));
  setup.walls.push_back(plane("bottom_z0", 2, +1, still));
  setup.walls.push_back(plane("top_zH", 2, -1, SinusoidalMotion{H, 0, 0, 0}));

  // Particles that start outside the cell would be a silent disaster: refuse them here.
  for (std::size_t i = 0; i < state.size(); ++i)
    for (const PlaneWall& w : setup.walls)
      if (!(w.signed_distance(state[i].position[w.axis], 0.0) > 0.0))
        throw ConfigError("particles.initial_state",
                          fmt::format("particle {} at ({:g}, {:g}, {:g}) m is outside the cell (beyond wall '{}')", i,
                                      state[i].position.x, state[i].position.y, state[i].position.z, w.name));

  setup.pair_material = {c.contact.particle.stiffness, c.contact.particle.restitution, c.contact.particle.friction,
                         c.contact.particle.tangential_damping};
  setup.wall_material = {c.contact.wall.stiffness, c.contact.wall.restitution, c.contact.wall.friction,
                         c.contact.wall.tangential_damping};
  setup.gravity = {c.gravity.vector[0], c.gravity.vector[1], c.gravity.vector[2]};
  setup.dt = dt;
  setup.skin = c.neighbor.skin;
  setup.domain = {{0.0, 0.0, 0.0}, {L + A + R, W, H}};

  Scenario sc;
  sc.config = c;
  sc.system = std::make_unique<System>(std::move(setup));
  sc.total_steps = steps_in(c.run.duration, dt);
  sc.steady = {*c.measure.steady_start, c.run.duration, static_cast<std::size_t>(c.measure.blocks)};

  auto energy = std::make_unique<EnergyBudget>();
  std::vector<WindowRect> rects;
  for (const auto& w : c.virtual_windows) rects.push_back({w.name, {w.center - 0.5 * w.width, 0.0}, {w.center + 0.5 * w.width, H}});
  auto windows = std::make_unique<VirtualWindowCounter>(window_wall, std::move(rects), sc.steady);
  auto profile = std::make_unique<DensityProfile>(L, static_cast<std::size_t>(c.measure.profile_slabs),
                                                  steps_in(c.measure.sample_interval, dt), sc.steady);
  auto timeseries = std::make_unique<TimeSeriesWriter>(
      steps_in(c.run.output_interval, dt), out_dir.empty() ? std::filesystem::path{} : out_dir / "timeseries.csv",
      std::vector<TimeSeriesColumns*>{energy.get(), windows.get()});
  sc.timeseries = timeseries.get();
  sc.observers.push_back(std::move(energy));
  sc.observers.push_back(std::move(windows));
  sc.observers.push_back(std::move(profile));
  sc.observers.push_back(std::make_unique<ContainmentGuard>(static_cast<std::uint64_t>(c.measure.containment_check_steps)));
  sc.observers.push_back(std::move(timeseries));
  sc.observers.push_back(std::make_unique<ProgressReporter>(c.run.progress_interval, sc.total_steps));
  return sc;
}

}  // namespace granseg
