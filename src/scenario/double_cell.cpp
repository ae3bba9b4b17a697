// The two-compartment cell of paper section 3.2.1 (the SJ-10 cell): compartments
// [0, L] x [0, W] x [0, H] (1) and [0, L] x [W + D, 2W + D] x [0, H] (2), between them a
// divider of thickness D (cell.divider_thickness; zero by default, the brief) with a window
// centred x_l from the left pistons, and four pistons, each closing one end of one compartment.
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "measure/compartment_counter.hpp"
#include "scenario/scenario_parts.hpp"

namespace granseg {
namespace {

constexpr double kMaxRandomPackingFraction = 0.30;
constexpr double kInf = std::numeric_limits<double>::infinity();

SinusoidalMotion motion_of(const PistonConfig& p, double mean) {
  return {mean, *p.amplitude, *p.frequency, *p.phase};
}

// Region where centres can start in compartment k (0 or 1): clear of both pistons' strokes.
Box compartment_region(const Config& c, int k) {
  const double R = c.particles.radius, W = c.cell.width;
  const PistonConfig& left = k == 0 ? c.pistons.left_1 : c.pistons.left_2;
  const PistonConfig& right = k == 0 ? c.pistons.right_1 : c.pistons.right_2;
  const double y0 = k * (W + c.cell.divider_thickness);
  return {{*left.amplitude + R, y0 + R, R}, {c.cell.length - *right.amplitude - R, y0 + W - R, c.cell.height - R}};
}

}  // namespace

void resolve_double_cell(Config& c) {
  const double R = c.particles.radius, L = c.cell.length, W = c.cell.width, H = c.cell.height;
  if (W <= 2.0 * R)
    throw ConfigError("cell.width", fmt::format("{:g} m leaves no room for a particle of radius {:g} m", W, R));
  if (H <= 2.0 * R)
    throw ConfigError("cell.height", fmt::format("{:g} m leaves no room for a particle of radius {:g} m", H, R));
  // Absent piston values follow drive.* (right pistons) or make a static wall (left ones);
  // each one filled in is a derived key.
  const auto fill = [&c](std::optional<double>& value, double from, const std::string& key) {
    if (value) return;
    value = from;
    c.derived.insert(key);
  };
  for (const auto& [name, piston] : {std::pair{"left_1", &c.pistons.left_1}, std::pair{"left_2", &c.pistons.left_2},
                                     std::pair{"right_1", &c.pistons.right_1}, std::pair{"right_2", &c.pistons.right_2}}) {
    const bool driven = name[0] == 'r';
    const std::string key = std::string("pistons.") + name;
    fill(piston->amplitude, driven ? c.drive.amplitude : 0.0, key + ".amplitude");
    fill(piston->frequency, driven ? c.drive.frequency : 0.0, key + ".frequency");
    fill(piston->phase, driven ? c.drive.phase : 0.0, key + ".phase");
  }
  if (!(c.window.bottom < H))
    throw ConfigError("window.bottom", fmt::format("{:g} m is not below the cell height {:g} m", c.window.bottom, H));
  fill(c.window.height, H - c.window.bottom, "window.height");  // up to the top, as a virtual window
  // Virtual windows are a single-cell measurement (config_from_toml refuses them for this
  // cell); the defaults are dropped so the resolved config does not list windows it ignores.
  c.virtual_windows.clear();

  const auto& w = c.window;
  if (w.center - 0.5 * w.width < 0.0 || w.center + 0.5 * w.width > L)
    throw ConfigError("window.center", fmt::format("the window spans x = [{:g}, {:g}] m, outside the divider [0, {:g}] m",
                                                   w.center - 0.5 * w.width, w.center + 0.5 * w.width, L));
  if (w.bottom + *w.height > H * (1.0 + 1e-12))
    throw ConfigError("window.height", fmt::format("the window spans z = [{:g}, {:g}] m, above the cell height {:g} m",
                                                   w.bottom, w.bottom + *w.height, H));
  for (int k = 0; k < 2; ++k) {
    const char* name = k == 0 ? "pistons.right_1.amplitude" : "pistons.right_2.amplitude";
    const Box b = compartment_region(c, k);
    if (b.hi.x - b.lo.x <= 2.0 * R)
      throw ConfigError(name, fmt::format("the strokes of the pistons of compartment {} leave no room between them "
                                          "(cell.length = {:g} m)", k + 1, L));
  }
  // A piston acts on the particles of its compartment, decided by the side of the divider the
  // centre is on. Where the window reaches into a piston's stroke, a particle in the window
  // would meet the piston of whichever side its centre happens to be on: harmless when both
  // pistons of that end move alike, wrong otherwise.
  const auto same_motion = [](const PistonConfig& a, const PistonConfig& b) {
    return *a.amplitude == *b.amplitude && *a.frequency == *b.frequency && *a.phase == *b.phase;
  };
  const double win_lo = w.center - 0.5 * w.width, win_hi = w.center + 0.5 * w.width;
  const double left_reach = std::max(std::abs(*c.pistons.left_1.amplitude), std::abs(*c.pistons.left_2.amplitude));
  const double right_reach = L - std::max(std::abs(*c.pistons.right_1.amplitude), std::abs(*c.pistons.right_2.amplitude));
  if (!same_motion(c.pistons.left_1, c.pistons.left_2) && win_lo < left_reach + 2.0 * R)
    throw ConfigError("window.center",
                      fmt::format("the window spans x = [{:g}, {:g}] m and comes within 2R of the stroke of the left "
                                  "pistons (x <= {:g} m), which move differently (pistons.left_1, pistons.left_2): a "
                                  "particle in the window would meet either; move the window or give both the same "
                                  "motion", win_lo, win_hi, left_reach));
  if (!same_motion(c.pistons.right_1, c.pistons.right_2) && win_hi > right_reach - 2.0 * R)
    throw ConfigError("window.center",
                      fmt::format("the window spans x = [{:g}, {:g}] m and comes within 2R of the stroke of the right "
                                  "pistons (x >= {:g} m), which move differently (pistons.right_1, pistons.right_2): a "
                                  "particle in the window would meet either; move the window or give both the same "
                                  "motion", win_lo, win_hi, right_reach));
  if (c.particles.initial_state.empty()) {
    for (int k = 0; k < 2; ++k) {
      const Box b = compartment_region(c, k);
      const double n = k == 0 ? std::floor(0.5 * c.particles.count) : std::ceil(0.5 * c.particles.count);
      const double v_particles = n * 4.0 / 3.0 * kPi * R * R * R;
      const double v_free = (b.hi.x - b.lo.x + 2 * R) * W * H;
      if (v_particles > kMaxRandomPackingFraction * v_free)
        throw ConfigError("particles.count",
                          fmt::format("{} particles ({:g} in compartment {}) fill {:.0f}% of its volume clear of the "
                                      "pistons; random placement is limited to {:.0f}%: more particles than fit",
                                      c.particles.count, n, k + 1, 100.0 * v_particles / v_free,
                                      100.0 * kMaxRandomPackingFraction));
    }
  }
}

Scenario build_double_cell(const Config& c, const std::filesystem::path& out_dir) {
  const double R = c.particles.radius, L = c.cell.length, W = c.cell.width, H = c.cell.height;
  const double D = c.cell.divider_thickness, mid = W + 0.5 * D;  // the compartments meet at y = mid

  SystemSetup setup = base_setup(c);
  const auto plane = PlaneWall::make;
  setup.walls.push_back(plane("side_y0", 1, +1, SinusoidalMotion{}));
  setup.walls.push_back(plane("side_y2W", 1, -1, SinusoidalMotion{2.0 * W + D, 0, 0, 0}));
  setup.walls.push_back(plane("bottom_z0", 2, +1, SinusoidalMotion{}));
  setup.walls.push_back(plane("top_zH", 2, -1, SinusoidalMotion{H, 0, 0, 0}));
  // Pistons act on the particles whose centre is in their compartment (y below or above mid).
  struct PistonSpec {
    const char* name;
    const PistonConfig* cfg;
    int side;
    double mean;
    double y_lo, y_hi;
  };
  const PistonSpec pistons[] = {{"left_1", &c.pistons.left_1, +1, 0.0, -kInf, mid},
                                {"left_2", &c.pistons.left_2, +1, 0.0, mid, kInf},
                                {"right_1", &c.pistons.right_1, -1, L, -kInf, mid},
                                {"right_2", &c.pistons.right_2, -1, L, mid, kInf}};
  double x_lo = 0.0, x_hi = L;
  for (const auto& p : pistons) {
    PlaneWall w = plane(std::string("piston_") + p.name, 0, p.side, motion_of(*p.cfg, p.mean));
    w.extent_lo[0] = p.y_lo;  // tangent axis 0 of an x-normal plane is y
    w.extent_hi[0] = p.y_hi;
    x_lo = std::min(x_lo, w.motion.lowest());
    x_hi = std::max(x_hi, w.motion.highest());
    setup.walls.push_back(w);
  }
  DividerPlate divider;
  divider.y0 = mid;
  divider.half_thickness = 0.5 * D;
  divider.plate = {x_lo - R, x_hi + R, 0.0, H};
  const auto& win = c.window;
  divider.opening = {win.center - 0.5 * win.width, win.center + 0.5 * win.width, win.bottom, win.bottom + *win.height};
  setup.plates.push_back(divider);
  setup.domain = {{x_lo - R, 0.0, 0.0}, {x_hi + R, 2.0 * W + D, H}};

  const auto n = static_cast<std::size_t>(c.particles.count);
  const auto state = initial_state(c, {compartment_region(c, 0), compartment_region(c, 1)}, {n / 2, n - n / 2});
  Scenario sc = make_scenario(c, std::move(setup), state);

  auto compartments = std::make_unique<CompartmentCounter>(divider.name);
  const CompartmentCounter& counter = *compartments;
  TimeSeriesColumns* columns = compartments.get();
  sc.observers.push_back(std::move(compartments));
  add_standard_observers(sc, c, out_dir, {columns});
  if (c.run.until_steady) {
    // After the time-series writer: a check reads the eps_1 row of its own step.
    auto stop = std::make_unique<SteadyStop>(counter, steps_in(*c.run.min_duration, *c.run.dt), sc.total_steps,
                                             steps_in(c.run.output_interval, *c.run.dt));
    sc.steady_stop = stop.get();
    sc.observers.push_back(std::move(stop));
  }
  return sc;
}

}  // namespace granseg
