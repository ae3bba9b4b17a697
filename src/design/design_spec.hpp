#pragma once
// `granseg design`: the design file, which names a flight experiment's choices and limits.
//
//   base = "../scenarios/sj10.toml"        # a double-cell scenario, relative to this file
//   [set]                                  # optional: overrides for every run (scans, confirmations)
//   "run.dt_fraction" = 0.1
//   [candidates]
//   "particles.count" = [1600, 2000, 2400]  # or { first = 1600, last = 3200, step = 400 }
//   "window.center" = [0.010, 0.020, 0.030] # x_l [m]: or { first, last, step } likewise
//   "drive.frequency" = [5.0, 7.0, 9.0]     # at the base's drive.amplitude; or instead
//   drives = [{ frequency = 7.0, amplitude = 2.0e-3 }, ...]   # (frequency, amplitude) pairs
//   gravity = ["off"]                      # "off" (zero g), "on" (the base's gravity.vector), or both
//   [limits]
//   max_gamma = 1.0                        # Gamma = A (2 pi f)^2 / g
//   max_time = 600.0                       # T, the experiment's time [s]
//   min_eps = 0.1                          # optional: the smallest acceptable eps(T)
//   [objective]
//   kind = "eps_at_T"                      # largest eps(T) (default), or "time_to_eps": shortest
//   eps = 0.2                              #   time to this eps (needed by time_to_eps)
//   [flux]                                 # the single-cell scans that measure F(N)
//   counts = [100, 200, ...]               # default: 16 counts from N_max/16 to N_max
//   duration = 40.0                        # per run [s]; the rate is the second half's
//   seeds = 1                              # a count or a list, as in sweeps
//   [confirm]
//   count = 3                              # K best feasible candidates run as double-cell DEM
//   seeds = 2                              # S seeds each, T long
//   base = true                            # also confirm the base's own choice (e.g. what was
//                                          #   flown), which must be a candidate (default false)
//   [model]
//   bootstrap = 100                        # replicates for the model's uncertainty (0: none)
//   smooth = "makima"                      # as granseg model --smooth
//   start = "seed"                         # N_1(0) = N/2 + 1 (default), or "fluctuation": N/2 + sqrt(N)/2
//
// Candidates are every combination of gravity x drive x N x x_l. The command line's
// --confirm and --seeds replace [confirm].
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "flux/flux_function.hpp"

namespace granseg {

struct DesignDrive {
  double frequency = 0.0;  // [Hz]
  double amplitude = 0.0;  // [m]
};

enum class DesignObjective { eps_at_time, time_to_eps };
const char* to_string(DesignObjective o);  // "eps_at_T", "time_to_eps"

struct DesignLimits {
  double max_gamma = 0.0;
  double time_limit = 0.0;  // T [s]
  std::optional<double> min_eps;
};

struct DesignSpec {
  std::filesystem::path file, base;
  std::vector<std::string> fixed;  // [set] as "key=value"
  std::vector<std::int64_t> counts;
  std::vector<double> window_centers;
  std::vector<DesignDrive> drives;
  std::vector<bool> gravity;  // false: zero gravity; true: the base's gravity.vector
  DesignLimits limits;
  DesignObjective objective = DesignObjective::eps_at_time;
  std::optional<double> target_eps;  // time_to_eps
  std::vector<std::int64_t> flux_counts;
  double flux_duration = 40.0;
  std::vector<std::int64_t> flux_seeds{1};
  std::size_t confirm_count = 3, confirm_seeds = 2;
  bool confirm_base = false;
  std::size_t bootstrap = 100;
  FluxSmoothing smoothing = FluxSmoothing::makima;
  bool start_at_fluctuation = false;
};

// Reads and checks a design file. Throws ConfigError naming the key (an empty list, a value out
// of range, an unknown key, a base that is not a double cell).
DesignSpec read_design(const std::filesystem::path& file);

// A file-system-safe label of a drive: "f7Hz_A2mm_g0" (g0: zero gravity, g1: the base's).
std::string drive_label(const DesignDrive& d, bool gravity);

// The name of the virtual window of a scan at x = center: "x20mm", "x12.5mm".
std::string window_name(double center);

}  // namespace granseg
