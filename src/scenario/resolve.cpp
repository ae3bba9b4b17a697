#include <cmath>

#include <fmt/format.h>

#include "contact/spring_dashpot.hpp"
#include "core/particles.hpp"
#include "scenario/scenario_parts.hpp"

namespace granseg {

std::vector<Observer*> Scenario::observer_list() const {
  std::vector<Observer*> out;
  for (const auto& o : observers) out.push_back(o.get());
  return out;
}

std::uint64_t steps_in(double interval, double dt) {
  const double ratio = interval / dt;
  if (!(ratio < 4.0e18)) return std::uint64_t{1} << 62;  // "never" for any run (at most 2^53 steps)
  const long long n = std::llround(ratio);
  return n < 1 ? 1 : static_cast<std::uint64_t>(n);
}

Config resolve_config(const Config& in) {
  Config c = in;
  // Values derived by an earlier resolve are derived again: the keys they came from may have
  // changed since (a resolved config.toml rerun with --set contact.particle.restitution=0.6).
  forget_derived_values(c);
  const auto derived = [&c](const char* key) { c.derived.insert(key); };

  const ParticleStore spheres = ParticleStore::spheres(c.particles.radius, c.particles.density);
  const SpringDashpot pair = SpringDashpot::from(material_of(c.contact.particle), 0.5 * spheres.mass);
  const SpringDashpot wall = SpringDashpot::from(material_of(c.contact.wall), spheres.mass);
  if (!c.contact.particle.tangential_damping) derived("contact.particle.tangential_damping");
  if (!c.contact.wall.tangential_damping) derived("contact.wall.tangential_damping");
  c.contact.particle.tangential_damping = pair.gamma_t;
  c.contact.wall.tangential_damping = wall.gamma_t;

  // dt is set by the shortest contact duration: the pair contact (smaller reduced mass).
  // Given run.dt, run.dt_fraction is what it amounts to; else run.dt comes from the fraction.
  const double tc = std::min(pair.duration(), wall.duration());
  if (c.run.dt) {
    if (*c.run.dt > tc / 5.0)
      throw ConfigError("run.dt", fmt::format("{:g} s is above t_c/5 = {:g} s (contact duration t_c = {:g} s): "
                                              "contacts would not be resolved",
                                              *c.run.dt, tc / 5.0, tc));
    c.run.dt_fraction = *c.run.dt / tc;
    derived("run.dt_fraction");
  } else {
    c.run.dt = c.run.dt_fraction * tc;
    derived("run.dt");
  }
  // run.until_steady: the run's length is decided while it runs (measure/steady_stop.hpp),
  // between run.min_duration and run.max_duration; run.duration is then the most it may last.
  const auto& min = c.run.min_duration;
  const auto& max = c.run.max_duration;
  if (c.run.until_steady) {
    if (c.cell.kind != "double")
      throw ConfigError("run.until_steady", fmt::format("only the double cell (cell.kind = \"double\") can tell when it is "
                                                        "steady: its compartment counter's eps_1 decides; the {} cell "
                                                        "runs for run.duration",
                                                        c.cell.kind));
    if (!min) throw ConfigError("run.min_duration", "run.until_steady needs it: the simulated time of the first check [s]");
    if (!max) throw ConfigError("run.max_duration", "run.until_steady needs it: the most simulated time the run may last [s]");
    if (*min > *max)
      throw ConfigError("run.min_duration", fmt::format("{:g} s is beyond run.max_duration = {:g} s", *min, *max));
    // The steady interval of such a run is the second half of the run made: a start fixed in
    // advance could lie beyond an early stop.
    if (c.measure.steady_start)
      throw ConfigError("measure.steady_start", "with run.until_steady the steady interval is the second half of the "
                                                "run made, whose end is not known in advance: remove this key");
    c.run.duration = *max;
    derived("run.duration");
  } else if (min || max) {
    throw ConfigError(min ? "run.min_duration" : "run.max_duration",
                      "is read only with run.until_steady = true (a run of fixed length lasts run.duration)");
  }
  // Time is step * dt with an integer step count: beyond 2^53 steps it is no longer exact.
  if (c.run.duration / *c.run.dt > 9.0e15) {
    throw ConfigError("run.duration", fmt::format("{:g} s is {:.3g} steps of dt = {:g} s, more than a run can count "
                                                  "exactly (2^53)",
                                                  c.run.duration, c.run.duration / *c.run.dt, *c.run.dt));
  }
  const double dt = *c.run.dt;

  if (c.run.output_interval < dt)
    throw ConfigError("run.output_interval",
                      fmt::format("{:g} s is shorter than the time step dt = {:g} s", c.run.output_interval, dt));
  if (c.measure.sample_interval < dt)
    throw ConfigError("measure.sample_interval",
                      fmt::format("{:g} s is shorter than the time step dt = {:g} s", c.measure.sample_interval, dt));
  if (!c.measure.steady_start && !c.run.until_steady) {
    c.measure.steady_start = 0.5 * c.run.duration;
    derived("measure.steady_start");
  }
  if (c.measure.steady_start && !(*c.measure.steady_start < c.run.duration))
    throw ConfigError("measure.steady_start", fmt::format("{:g} s is not before the end of the run (run.duration = {:g} s)",
                                                          *c.measure.steady_start, c.run.duration));

  // A checkpoint (the whole state, to disk) at every step would make the run crawl.
  if (c.run.checkpoint_interval > 0.0 && c.run.checkpoint_interval < dt)
    throw ConfigError("run.checkpoint_interval",
                      fmt::format("{:g} s is shorter than the time step dt = {:g} s", c.run.checkpoint_interval, dt));
  if (c.run.snapshot_interval > 0.0 && c.run.snapshot_interval < dt)
    throw ConfigError("run.snapshot_interval",
                      fmt::format("{:g} s is shorter than the time step dt = {:g} s", c.run.snapshot_interval, dt));
  if (c.cell.kind == "single") check_single_cell(c);
  if (c.cell.kind == "double") resolve_double_cell(c);
  return c;
}

Scenario build_scenario(const Config& config, const std::filesystem::path& out_dir) {
  const Config resolved = resolve_config(config);
  if (resolved.cell.kind == "single") return build_single_cell(resolved, out_dir);
  if (resolved.cell.kind == "double") return build_double_cell(resolved, out_dir);
  throw ConfigError("cell.kind", fmt::format("\"{}\" is not a known cell", resolved.cell.kind));
}

}  // namespace granseg
