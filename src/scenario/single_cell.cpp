// The single cell of paper section 3.2.2: a box [0, L] x [0, W] x [0, H], static wall at
// the cool end x = 0, sinusoidal piston at mean position x = L, virtual windows on y = 0.
#include <cmath>

#include <fmt/format.h>

#include "contact/spring_dashpot.hpp"
#include "core/constants.hpp"
#include "measure/virtual_window_counter.hpp"
#include "scenario/scenario_parts.hpp"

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
  if (c.cell.divider_thickness != 0.0)
    throw ConfigError("cell.divider_thickness", "the single cell has no divider; remove the key, or use cell.kind = \"double\"");
  if (L - A <= 2.0 * R)
    throw ConfigError("drive.amplitude", fmt::format("{:g} m: the piston stroke reaches within 2R of the cool end "
                                                     "(cell.length = {:g} m)", A, L));
  for (std::size_t k = 0; k < c.virtual_windows.size(); ++k) {
    const auto& w = c.virtual_windows[k];
    const double lo = w.center - 0.5 * w.width, hi = w.center + 0.5 * w.width;
    if (lo < 0.0 || hi > L)
      throw ConfigError(fmt::format("virtual_windows[{}].center", k),
                        fmt::format("window '{}' spans x = [{:g}, {:g}] m, outside its wall [0, {:g}] m", w.name, lo, hi, L));
    const double top = w.top(c.cell.height);
    if (!(w.bottom < c.cell.height) || top > c.cell.height * (1.0 + 1e-12))  // the double cell's window tolerance
      throw ConfigError(fmt::format("virtual_windows[{}].{}", k, w.height && w.bottom < c.cell.height ? "height" : "bottom"),
                        fmt::format("window '{}' spans z = [{:g}, {:g}] m, outside its wall [0, {:g}] m", w.name,
                                    w.bottom, top, c.cell.height));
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

  SystemSetup setup = base_setup(c);
  const auto plane = PlaneWall::make;
  const SinusoidalMotion at_zero{};
  setup.walls.push_back(plane("cool_end", 0, +1, at_zero));
  setup.walls.push_back(plane("piston", 0, -1, SinusoidalMotion{L, A, c.drive.frequency, c.drive.phase}));
  setup.walls.push_back(plane("side_y0", 1, +1, at_zero));
  setup.walls.push_back(plane("side_yW", 1, -1, SinusoidalMotion{W, 0, 0, 0}));
  setup.walls.push_back(plane("bottom_z0", 2, +1, at_zero));
  setup.walls.push_back(plane("top_zH", 2, -1, SinusoidalMotion{H, 0, 0, 0}));
  setup.domain = {{0.0, 0.0, 0.0}, {L + A + R, W, H}};

  const auto state = initial_state(c, {centre_region(c)}, {static_cast<std::size_t>(c.particles.count)});
  Scenario sc = make_scenario(c, std::move(setup), state);

  std::vector<WindowRect> rects;
  for (const auto& w : c.virtual_windows)
    rects.push_back({w.name, {w.center - 0.5 * w.width, w.bottom}, {w.center + 0.5 * w.width, w.top(H)}});
  auto windows = std::make_unique<VirtualWindowCounter>("side_y0", std::move(rects), sc.steady);
  TimeSeriesColumns* window_columns = windows.get();
  sc.observers.push_back(std::move(windows));
  add_standard_observers(sc, c, out_dir, {window_columns});
  return sc;
}

}  // namespace granseg
