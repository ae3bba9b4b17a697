// granseg design: choose N, the window position and the drive for a flight experiment. Measures
// F(N) in single-cell scans (one resumable ensemble, or tables given with --flux), predicts
// eps, tau and eps(T) of every candidate with the flux model (design/design_model.hpp), ranks
// the feasible ones, and confirms the best K with double-cell DEM runs of S seeds.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/block_average.hpp"
#include "analysis/seed_statistics.hpp"
#include "analysis/segregation.hpp"
#include "cli/commands.hpp"
#include "cli/tool_paths.hpp"
#include "cli/usage.hpp"
#include "config/config.hpp"
#include "design/design_model.hpp"
#include "design/design_report.hpp"
#include "design/design_spec.hpp"
#include "ensemble/ensemble.hpp"
#include "flux/flux_function.hpp"
#include "flux/flux_table.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_text.hpp"
#include "io/timeseries_csv.hpp"
#include "run/run.hpp"
#include "run/stop_signal.hpp"
#include "scenario/scenario.hpp"

namespace granseg::cli {
namespace {

struct DesignOptions {
  std::string design_file, out_dir;
  std::vector<std::string> flux;
  std::optional<std::size_t> confirm, seeds;
  int jobs = 0;
};

// One F(N) table per (drive, gravity): the window centres it holds, by name.
struct DriveTable {
  DesignDrive drive;
  bool gravity = false;
  FluxTable table;
  std::map<std::string, double> centers;  // window name -> centre [m]
  std::string source;                     // where it came from, for the report
};

bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)); }
bool same_drive(const DesignDrive& a, const DesignDrive& b) {
  return same(a.frequency, b.frequency) && same(a.amplitude, b.amplitude);
}
bool is_zero(const std::array<double, 3>& g) { return g == std::array<double, 3>{0.0, 0.0, 0.0}; }
double magnitude(const std::array<double, 3>& g) { return std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]); }

// The base as every run of the design takes it: the candidate's values set, the length fixed
// (a design's runs measure over their second half; an adaptive length is not theirs to use).
Config run_config(const Config& base, std::int64_t n, const DesignDrive& d, bool gravity, double duration,
                  std::int64_t seed) {
  Config c = base;
  c.particles.count = n;
  c.drive.frequency = d.frequency;
  c.drive.amplitude = d.amplitude;
  if (!gravity) c.gravity.vector = {0.0, 0.0, 0.0};
  c.run.until_steady = false;
  c.run.min_duration.reset();
  c.run.max_duration.reset();
  c.run.duration = duration;
  c.run.seed = seed;
  c.measure.steady_start.reset();
  return c;
}

std::string candidate_dir_name(const DesignCandidate& c) {
  return fmt::format("N{}_{}_{}", c.n, window_name(c.window_center), drive_label(c.drive, c.gravity));
}

// --flux FILE[,frequency=F,amplitude=A,gravity=on|off]: the drive from FILE's base_config.toml
// (granseg flux and granseg design write one beside flux.csv) or from the qualifiers; the window
// centres from its [[virtual_windows]], or from names of the form x<mm>mm.
DriveTable read_given_table(const std::string& arg, const Config& base) {
  const std::vector<std::string> parts = split_at_commas(arg);
  const std::filesystem::path file = parts.front();
  if (!std::filesystem::is_regular_file(file)) throw ConfigError("--flux", file.string() + " is not a file");
  DriveTable t;
  t.source = std::filesystem::absolute(file).string();
  t.table = read_flux_csv(file);
  const auto config_file = file.parent_path() / "base_config.toml";
  if (std::filesystem::exists(config_file)) {
    if (parts.size() > 1) {
      throw ConfigError("--flux", fmt::format("{} has {} beside it, which names the drive: no qualifiers", file.string(),
                                              config_file.string()));
    }
    const Config c = load_config(config_file);
    t.drive = {c.drive.frequency, c.drive.amplitude};
    t.gravity = !is_zero(c.gravity.vector);
    if (t.gravity && c.gravity.vector != base.gravity.vector) {
      throw ConfigError("--flux", fmt::format("{} was measured with another gravity.vector than the design's base",
                                              file.string()));
    }
    // Only windows as wide as the base's, and of the full height as its window is (the design
    // refuses others), stand for it; others of the table are not this design's.
    for (const auto& w : c.virtual_windows)
      if (same(w.width, base.window.width) && w.bottom == 0.0 && same(w.top(c.cell.height), c.cell.height))
        t.centers[w.name] = w.center;
    // F(N) of another cell or material is not this design's.
    const std::vector<std::tuple<const char*, double, double>> keys = {
        {"cell.length", c.cell.length, base.cell.length},
        {"cell.width", c.cell.width, base.cell.width},
        {"cell.height", c.cell.height, base.cell.height},
        {"particles.radius", c.particles.radius, base.particles.radius},
        {"particles.density", c.particles.density, base.particles.density},
        {"contact.particle.stiffness", c.contact.particle.stiffness, base.contact.particle.stiffness},
        {"contact.particle.restitution", c.contact.particle.restitution, base.contact.particle.restitution},
        {"contact.particle.friction", c.contact.particle.friction, base.contact.particle.friction},
        {"contact.wall.stiffness", c.contact.wall.stiffness, base.contact.wall.stiffness},
        {"contact.wall.restitution", c.contact.wall.restitution, base.contact.wall.restitution},
        {"contact.wall.friction", c.contact.wall.friction, base.contact.wall.friction}};
    for (const auto& [key, theirs, ours] : keys) {
      if (!same(theirs, ours)) {
        throw ConfigError("--flux", fmt::format("{} was measured with {} = {:g}, the design's base has {:g}",
                                                file.string(), key, theirs, ours));
      }
    }
  } else {
    std::optional<double> f, a;
    for (std::size_t i = 1; i < parts.size(); ++i) {
      const auto eq = parts[i].find('=');
      const std::string key = parts[i].substr(0, eq), value = eq == std::string::npos ? "" : parts[i].substr(eq + 1);
      try {
        if (key == "frequency") {
          f = std::stod(value);
        } else if (key == "amplitude") {
          a = std::stod(value);
        } else if (key == "gravity" && (value == "on" || value == "off")) {
          t.gravity = value == "on";
        } else {
          throw std::invalid_argument(key);
        }
      } catch (const std::exception&) {
        throw ConfigError("--flux", fmt::format("'{}': expected frequency=F, amplitude=A or gravity=on|off", parts[i]));
      }
    }
    if (!f || !a) {
      throw ConfigError("--flux", fmt::format("{} has no base_config.toml beside it: name its drive, as in --flux "
                                              "{},frequency=7,amplitude=0.002",
                                              file.string(), file.string()));
    }
    t.drive = {*f, *a};
    for (const auto& name : t.table.windows) {
      // Exactly "x<number>mm" (as granseg names a full-height window); "x10mm_h12" is another window.
      double mm = 0.0;
      int end = 0;
      if (std::sscanf(name.c_str(), "x%lfmm%n", &mm, &end) == 1 && end == static_cast<int>(name.size()))
        t.centers[name] = mm * 1e-3;
    }
  }
  return t;
}

// The table's points of the window at x = center (without the N = 0 origin), or empty.
std::vector<FluxPoint> window_points(const DriveTable& t, double center) {
  for (const auto& [name, x] : t.centers) {
    if (!same(x, center) || !t.table.points.count(name)) continue;
    std::vector<FluxPoint> out;
    for (const auto& p : t.table.of(name))
      if (p.n != 0) out.push_back(p);
    return out;
  }
  return {};
}

// What a confirmation shows of a finished DEM run, from its timeseries.csv: eps(T), |eps_1|
// averaged over the last tau window (as the model's); and the first time the centred tau-window
// mean of |eps_1| reaches 90 % of the run's eps_raw (the tau rule, whatever the verdict: the
// brief's tau needs a "segregated" verdict, which a run whose eps_1 is nearly frozen in the
// segregated state may not get within T; the model's tau within T is the same rule).
struct DemRunView {
  std::optional<double> eps_at_time, time_to_level;
};
DemRunView dem_run_view(const std::filesystem::path& dir, double T, double eps_raw) {
  const auto columns = read_timeseries_columns(dir / "timeseries.csv", {"t", "eps_1"});
  if (!columns) return {};
  const std::vector<double>& t = (*columns)[0];
  std::vector<double> e = (*columns)[1];
  for (double& v : e) v = std::abs(v);
  if (t.size() < 2) return {};
  const SegregationSettings rules = segregation_settings_for(1.0);
  return {time_average(t, e, T - rules.tau_window, T),
          first_time_window_mean_reaches(t, e, rules.tau_level * eps_raw, rules.tau_window)};
}

void run_design(const DesignOptions& o) {
  install_stop_handlers();
  DesignSpec spec = read_design(o.design_file);
  if (o.confirm) spec.confirm_count = *o.confirm;
  if (o.seeds) {
    if (*o.seeds < 1) throw ConfigError("--seeds", "at least one seed");
    spec.confirm_seeds = *o.seeds;
  }
  const Config base = load_config(spec.base, spec.fixed);
  // The single cell's virtual windows stand for the divider's window: full height, driven by drive.*.
  if ((base.window.height && !same(*base.window.height, base.cell.height)) || base.window.bottom != 0.0) {
    throw ConfigError("window.height", "granseg design measures F(N) on virtual windows over the full cell height; "
                                       "the base's window is lower (window.height / window.bottom)");
  }
  for (const auto* p : {&base.pistons.left_1, &base.pistons.left_2, &base.pistons.right_1, &base.pistons.right_2}) {
    if (p->amplitude || p->frequency || p->phase) {
      throw ConfigError("pistons", "granseg design drives the pistons by drive.* (the single cell's piston); the base "
                                   "sets pistons.* of its own");
    }
  }
  const std::vector<DesignCandidate> candidates = design_candidates(spec, magnitude(base.gravity.vector));
  const double T = spec.limits.time_limit;

  // The base's own choice (e.g. what was flown), when it is a candidate.
  std::optional<std::size_t> base_candidate;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const auto& c = candidates[i];
    if (c.n == base.particles.count && same(c.window_center, base.window.center) &&
        same_drive(c.drive, {base.drive.frequency, base.drive.amplitude}) && c.gravity == !is_zero(base.gravity.vector))
      base_candidate = i;
  }
  if (spec.confirm_base && !base_candidate) {
    throw ConfigError("confirm.base", fmt::format("the base's own choice (N = {}, window.center = {:g} m, {:g} Hz at "
                                                  "{:g} m) is not one of the candidates",
                                                  base.particles.count, base.window.center, base.drive.frequency,
                                                  base.drive.amplitude));
  }

  // Every run this design may make is checked before anything is written.
  std::vector<Config> confirm_configs;
  for (const auto& c : candidates) {
    Config cc = run_config(base, c.n, c.drive, c.gravity, T, 1);
    cc.window.center = c.window_center;
    try {
      confirm_configs.push_back(resolve_config(cc));
    } catch (const ConfigError& e) {
      throw ConfigError(e.key(), fmt::format("{} (candidate N = {}, x_l = {:g} m, {:g} Hz, {:g} m)", e.message(), c.n,
                                             c.window_center, c.drive.frequency, c.drive.amplitude));
    }
  }
  std::vector<DriveTable> tables;
  for (const auto& arg : o.flux) tables.push_back(read_given_table(arg, base));

  // What the model needs: F at each window for each drive within the Gamma limit.
  struct Scan {
    DesignDrive drive;
    bool gravity;
  };
  std::vector<Scan> scans;
  const std::int64_t n_max = *std::max_element(spec.counts.begin(), spec.counts.end());
  for (const bool g : spec.gravity) {
    for (const auto& d : spec.drives) {
      if (vibration_gamma(d.amplitude, d.frequency) > spec.limits.max_gamma) continue;
      bool covered = true;
      for (const double x : spec.window_centers) {
        bool found = false;
        for (const auto& t : tables) {
          if (!same_drive(t.drive, d) || t.gravity != g) continue;
          const auto pts = window_points(t, x);
          if (pts.empty()) continue;
          if (pts.back().n < n_max) {
            throw ConfigError("--flux", fmt::format("{}: window {} reaches N = {}, below the largest candidate N = {}",
                                                    t.source, window_name(x), pts.back().n, n_max));
          }
          found = true;
        }
        covered = covered && found;
      }
      if (!covered) scans.push_back({d, g});
    }
  }
  // Every given table is used for some candidate, and smooths (before anything is written).
  for (const auto& t : tables) {
    bool used = false;
    for (const bool g : spec.gravity) {
      for (const auto& d : spec.drives) {
        if (!same_drive(t.drive, d) || t.gravity != g) continue;
        for (const double x : spec.window_centers) {
          const auto pts = window_points(t, x);
          if (pts.empty()) continue;
          used = true;
          try {
            const FluxFunction check(pts, spec.smoothing);
          } catch (const FluxTableError& e) {
            throw ConfigError("--flux", fmt::format("{}, window {}: {}", t.source, window_name(x), e.what()));
          }
        }
      }
    }
    if (!used) {
      std::string windows;
      for (const auto& [name, x] : t.centers) windows += fmt::format(" {} ({:g} m)", name, x);
      throw ConfigError("--flux", fmt::format("{} ({:g} Hz, {:g} m, gravity {}; windows{}) matches no candidate's "
                                              "drive, gravity and window: check the drive's units (Hz, m)",
                                              t.source, t.drive.frequency, t.drive.amplitude, t.gravity ? "on" : "off",
                                              windows.empty() ? " none" : windows));
    }
  }
  const std::filesystem::path out = o.out_dir;
  if (base.cell.divider_thickness > 0.0)
    fmt::print(stderr,
               "granseg: design: warning: cell.divider_thickness = {:g} m: the flux model's F(N) comes from virtual "
               "windows of no thickness in the single cell, so its predictions ignore the tunnel; the DEM "
               "confirmations run with it\n", base.cell.divider_thickness);
  std::vector<EnsembleRun> scan_runs;
  std::vector<VirtualWindowConfig> windows;
  // The double cell's window as a virtual window of the same extent, the full height (the design
  // refuses a window of less, above).
  for (const double x : spec.window_centers) windows.push_back({window_name(x), x, base.window.width, 0.0, std::nullopt});
  for (const auto& s : scans) {
    for (const auto n : spec.flux_counts) {
      for (const auto seed : spec.flux_seeds) {
        Config c = run_config(base, n, s.drive, s.gravity, spec.flux_duration, seed);
        c.cell.kind = "single";
        c.cell.divider_thickness = 0.0;  // the single cell has no divider, window or left pistons
        c.window = Config{}.window;
        c.pistons = Config{}.pistons;
        c.virtual_windows = windows;
        c.run.snapshot_interval = 0.0;
        try {
          c = resolve_config(c);
        } catch (const ConfigError& e) {
          throw ConfigError(e.key(), fmt::format("{} (flux scan of {} at N = {})", e.message(),
                                                 drive_label(s.drive, s.gravity), n));
        }
        const std::string label = drive_label(s.drive, s.gravity);
        scan_runs.push_back({fmt::format("flux {} N={} s{}", label, n, seed), c,
                             out / "flux" / label / "runs" / fmt::format("N{:05}", n) / fmt::format("s{}", seed)});
      }
    }
  }

  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out)) {
    throw ConfigError("--out", out.string() + " is a file, not a directory");
  }
  std::filesystem::create_directories(out);
  if (const auto text = read_whole_file(spec.file)) write_file_atomic(out / "design.toml", *text);
  write_file_atomic(out / "base_config.toml",
                    "# The design's base, resolved at its own values; each run's config.toml has the candidate's.\n" +
                        config_to_string(resolve_config(base)));
  EnsembleOptions eo;
  eo.workers = o.jobs;
  if (!scan_runs.empty()) {
    fmt::print(stderr, "granseg: design: {} candidates; measuring F(N) for {} drive(s): {} single-cell runs\n",
               candidates.size(), scans.size(), scan_runs.size());
    const auto outcomes = run_ensemble(scan_runs, eo);
    std::size_t k = 0, failed = 0;
    for (const auto& s : scans) {
      const std::string label = drive_label(s.drive, s.gravity);
      std::vector<std::pair<std::int64_t, std::vector<nlohmann::json>>> by_count;
      for (const auto n : spec.flux_counts) {
        std::vector<nlohmann::json> done;
        for (std::size_t seed = 0; seed < spec.flux_seeds.size(); ++seed, ++k) {
          if (outcomes[k].error.empty()) {
            done.push_back(outcomes[k].summary);
          } else if (!outcomes[k].interrupted) {
            ++failed;
            fmt::print(stderr, "granseg: {} failed: {}\n", scan_runs[k].label, outcomes[k].error);
          }
        }
        if (!done.empty()) by_count.push_back({n, std::move(done)});
      }
      const std::filesystem::path dir = out / "flux" / label;
      DriveTable t;
      t.drive = s.drive;
      t.gravity = s.gravity;
      t.table = flux_table_from_runs(by_count);
      t.source = (dir / "flux.csv").string();
      for (const auto& w : windows) t.centers[w.name] = w.center;
      std::filesystem::create_directories(dir);  // none of its runs may have started before a stop
      if (!t.table.windows.empty()) write_file_atomic(dir / "flux.csv", flux_csv_text(t.table));
      Config first = scan_runs[k - spec.flux_counts.size() * spec.flux_seeds.size()].config;
      write_file_atomic(dir / "base_config.toml",
                        "# Resolved base config of this flux scan; particles.count and run.seed are set per run.\n" +
                            config_to_string(first));
      tables.push_back(std::move(t));
    }
    if (const int sig = stop_signal()) {
      throw RunInterrupted(sig, "design interrupted during the flux scans; run the same command again to go on "
                                "(finished runs are reused, interrupted ones resume)");
    }
    if (failed) throw std::runtime_error(fmt::format("{} flux-scan runs failed (see above)", failed));
  }

  // The model for every candidate whose drive is within the limit.
  ModelPredictionSettings ms;
  ms.time_limit = T;
  ms.target_eps = spec.target_eps;
  ms.bootstrap = spec.bootstrap;
  ms.smoothing = spec.smoothing;
  ms.sample_interval = base.run.output_interval;
  ms.start_at_fluctuation = spec.start_at_fluctuation;
  std::vector<std::optional<ModelPrediction>> predictions(candidates.size());
  std::map<std::string, std::string> table_source;  // drive label -> table file
  fmt::print(stderr, "granseg: design: solving the flux model for {} candidates ({} bootstrap replicates each)\n",
             candidates.size(), spec.bootstrap);
  std::vector<std::vector<FluxPoint>> inputs(candidates.size());
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const auto& c = candidates[i];
    if (c.gamma > spec.limits.max_gamma) continue;
    for (auto it = tables.rbegin(); it != tables.rend() && inputs[i].empty(); ++it) {  // a fresh scan over a given table
      if (same_drive(it->drive, c.drive) && it->gravity == c.gravity) {
        inputs[i] = window_points(*it, c.window_center);
        if (!inputs[i].empty()) table_source[drive_label(c.drive, c.gravity)] = it->source;
      }
    }
    if (inputs[i].empty()) throw std::runtime_error("no flux table for candidate " + c.id);
  }
  // Where a window's smoothed F(N) has no maximum the model can only answer "no segregation" (as
  // `granseg model` warns): say so once per (drive, window), with what it may mean.
  std::vector<DesignResult::FluxWithoutMaximum> without_maximum;
  std::set<std::pair<std::string, std::string>> checked;  // (drive, window): one table each
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (inputs[i].empty()) continue;
    const auto& c = candidates[i];
    const std::string drive = drive_label(c.drive, c.gravity), window = window_name(c.window_center);
    if (!checked.insert({drive, window}).second) continue;
    double table_n_max = 0.0;
    try {
      const FluxFunction f(inputs[i], spec.smoothing);
      if (f.first_maximum()) continue;
      table_n_max = f.n_max();
    } catch (const FluxTableError&) {
      continue;  // the prediction below reports it, naming the candidate
    }
    without_maximum.push_back({drive, window, table_n_max});
    fmt::print(stderr, "granseg: design: warning: {}, window {}: {}\n", drive, window, no_maximum_meaning(table_n_max));
  }
  // Candidates are independent and each is deterministic (the same bootstrap seed for all): any
  // thread count gives the same predictions.
  std::vector<std::string> errors(candidates.size());
  const int threads = ensemble_workers(eo, candidates.size());
#pragma omp parallel for schedule(dynamic) num_threads(threads)
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (inputs[i].empty()) continue;
    try {
      predictions[i] = predict_candidate(inputs[i], candidates[i].n, ms);
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
  }
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (!errors[i].empty()) throw FluxTableError(fmt::format("candidate {}: {}", candidates[i].id, errors[i]));
  const auto verdicts = rank_candidates(candidates, predictions, spec.limits, spec.objective, spec.target_eps);

  // The best K feasible candidates, as double-cell DEM runs of S seeds, T long.
  std::vector<std::size_t> best;
  for (std::size_t r = 1; best.size() < spec.confirm_count; ++r) {
    const auto it = std::find_if(verdicts.begin(), verdicts.end(), [&](const auto& v) { return v.rank == r; });
    if (it == verdicts.end()) break;
    best.push_back(static_cast<std::size_t>(it - verdicts.begin()));
  }
  const bool add_base = spec.confirm_base && std::find(best.begin(), best.end(), *base_candidate) == best.end();
  if (add_base) best.push_back(*base_candidate);
  std::vector<EnsembleRun> confirm_runs;
  for (const auto i : best) {
    for (std::size_t s = 1; s <= spec.confirm_seeds; ++s) {
      Config c = confirm_configs[i];
      c.run.seed = static_cast<std::int64_t>(s);
      confirm_runs.push_back({fmt::format("confirm {} s{}", candidates[i].id, s), resolve_config(c),
                              out / "confirm" / candidate_dir_name(candidates[i]) / fmt::format("s{}", s)});
    }
  }
  DesignResult result;
  result.spec = spec;
  result.candidates = candidates;
  result.predictions = predictions;
  result.verdicts = verdicts;
  result.flux_sources = table_source;
  result.flux_without_maximum = without_maximum;
  result.base_candidate = base_candidate;
  // The model's answer is known now: written before the DEM runs, which may take hours.
  result.confirmations_pending = confirm_runs.empty() ? 0 : best.size();
  write_design_outputs(out, result);
  result.confirmations_pending = 0;
  if (!confirm_runs.empty()) {
    fmt::print(stderr, "granseg: design: model stage written to {}; confirming the best {}{} with {} double-cell runs "
                       "of {:g} s\n",
               out.string(), best.size() - (add_base ? 1 : 0), add_base ? " and the base's own choice" : "",
               confirm_runs.size(), T);
    const auto outcomes = run_ensemble(confirm_runs, eo);
    if (const int sig = stop_signal()) {
      throw RunInterrupted(sig, "design interrupted during the confirmation runs; run the same command again to go on "
                                "(finished runs are reused, interrupted ones resume)");
    }
    std::size_t k = 0;
    for (const auto i : best) {
      DesignConfirmation cr;
      cr.candidate = i;
      cr.base = add_base && i == *base_candidate;
      cr.seeds = spec.confirm_seeds;
      std::vector<SeedOutcome> seeds;
      std::vector<double> at_time, to_level;
      for (std::size_t s = 0; s < spec.confirm_seeds; ++s, ++k) {
        if (!outcomes[k].error.empty()) {
          fmt::print(stderr, "granseg: {} failed: {}\n", confirm_runs[k].label, outcomes[k].error);
          ++result.confirmation_runs_failed;
          continue;
        }
        ++cr.runs;
        seeds.push_back(seed_outcome_of(outcomes[k].summary.at("segregation")));
        const DemRunView view = dem_run_view(confirm_runs[k].dir, T, seeds.back().eps_raw);
        if (view.eps_at_time) at_time.push_back(*view.eps_at_time);
        if (view.time_to_level) to_level.push_back(*view.time_to_level);
      }
      cr.stats = seed_statistics(seeds);
      cr.time_to_level_runs = to_level.size();
      if (!to_level.empty()) cr.time_to_level_median = median(to_level);
      if (!at_time.empty()) {
        const MeanWithError m = block_mean(at_time);  // the seeds are independent samples
        cr.eps_at_time = m.mean;
        if (at_time.size() >= 2) cr.eps_at_time_stderr = m.standard_error;
      }
      result.confirmations.push_back(cr);
    }
  }
  write_design_outputs(out, result);
  if (result.confirmation_runs_failed > 0) {
    throw std::runtime_error(fmt::format("{} confirmation runs failed (see above); the outputs in {} say so",
                                         result.confirmation_runs_failed, out.string()));
  }
  const std::string plot = python_interpreter() + " " + shell_quote((python_dir() / "granseg_plot.py").string()) + " " +
                           shell_quote(out.string());
  if (std::system(plot.c_str()) != 0) fmt::print(stderr, "granseg: warning: the design figures were not drawn\n");
  if (const auto b = std::find_if(result.verdicts.begin(), result.verdicts.end(), [](const auto& v) { return v.rank == 1; });
      b != result.verdicts.end()) {
    const auto& c = candidates[static_cast<std::size_t>(b - result.verdicts.begin())];
    const auto& p = *predictions[static_cast<std::size_t>(b - result.verdicts.begin())];
    fmt::print(stderr, "granseg: design: best of {} feasible: N = {}, x_l = {:g} mm, {:g} Hz, A = {:g} mm: model eps(T) "
                       "= {:.3f}; wrote {}\n",
               std::count_if(verdicts.begin(), verdicts.end(), [](const auto& v) { return v.feasible; }), c.n,
               c.window_center * 1e3, c.drive.frequency, c.drive.amplitude * 1e3, p.value.eps_at_time,
               (out / "report.md").string());
  } else {
    fmt::print(stderr, "granseg: design: no feasible design (summary.json names the nearest); wrote {}\n",
               (out / "report.md").string());
  }
}

}  // namespace

void add_design_command(CLI::App& app) {
  auto o = std::make_shared<DesignOptions>();
  CLI::App* cmd = app.add_subcommand(
      "design", "choose N, the window position and the drive for an experiment: flux model ranking, DEM confirmation");
  cmd->add_option("design", o->design_file, "design TOML: base, [candidates], [limits], [objective] (docs/design.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out,-o", o->out_dir,
                  "output directory: design.csv, confirm.csv, summary.json, report.md, figures/, flux/ (the scans), "
                  "confirm/ (the DEM runs)")
      ->required()->check(out_directory())->check(not_a_run_directory());
  cmd->add_option("--flux", o->flux,
                  "an F(N) table to use instead of a scan: flux.csv of granseg flux or design (its base_config.toml "
                  "names the drive), or FILE,frequency=F,amplitude=A[,gravity=on] (windows named x<mm>mm); repeatable")
      ->check([](const std::string& s) {
        const auto file = s.substr(0, s.find(','));
        return std::filesystem::is_regular_file(file) ? std::string() : "no such file: " + file;
      });
  cmd->add_option("--confirm", o->confirm, "confirm the best K feasible candidates with DEM runs (0: none; default: "
                                           "the design file's [confirm] count, else 3)");
  cmd->add_option("--seeds", o->seeds, "seeds per confirmed candidate (default: [confirm] seeds, else 2)");
  cmd->add_option("--jobs,-j", o->jobs, kJobsHelp)->check(jobs_range());
  cmd->footer(
      "Example: granseg design designs/sj10.toml --out out/design_sj10\n"
      "The same command again reuses the finished scans and runs and resumes the interrupted ones.");
  cmd->callback([o]() { run_design(*o); });
}

}  // namespace granseg::cli
