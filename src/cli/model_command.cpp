// granseg model: the flux model (paper Eq. 10) fed by a measured F(N). Solves N_1(t) for one
// total N, finds the fixed points and their stability, the critical N, the bifurcation diagram
// eps(N), and compares with a double-cell DEM run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "analysis/segregation.hpp"
#include "cli/commands.hpp"
#include "cli/usage.hpp"
#include "core/build_info.hpp"
#include "config/config.hpp"
#include "flux/flux_function.hpp"
#include "flux/flux_model.hpp"
#include "flux/flux_table.hpp"
#include "flux/flux_uncertainty.hpp"
#include "io/atomic_file.hpp"
#include "scenario/scenario.hpp"

namespace granseg::cli {
namespace {

struct ModelCommandOptions {
  std::string flux_file, window, out_dir, dem_dir, totals, smooth = "makima";
  std::size_t bootstrap = 200;
  std::optional<double> total, n1, duration;
  double sample_interval = 0.05, abs_tol = 1e-8, rel_tol = 1e-10;
  bool bifurcation = false;
};

nlohmann::json read_json(const std::filesystem::path& file) {
  const auto text = read_whole_file(file);
  if (!text) throw std::runtime_error("cannot read " + file.string());
  return nlohmann::json::parse(*text);
}

nlohmann::json fixed_points_json(const std::vector<FixedPoint>& points) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& p : points) {
    arr.push_back({{"N_1", p.n1}, {"eps", p.eps}, {"slope", p.slope}, {"stability", to_string(p.stability)}});
  }
  return arr;
}

nlohmann::json spread_json(const std::optional<ReplicateSpread>& s) {
  if (!s) return nullptr;
  return {{"mean", s->mean}, {"stderr", s->standard_deviation}, {"p16", s->p16}, {"p84", s->p84},
          {"replicates", s->replicates}};
}

// A poor log-cubic fit: chi^2 this large would happen by chance less than once in a hundred.
constexpr double kPoorFitP = 0.01;

// The stable fixed point a trajectory ending at n1_end sits at, if any is within one particle.
std::optional<FixedPoint> reached(const std::vector<FixedPoint>& points, double n1_end) {
  std::optional<FixedPoint> best;
  for (const auto& p : points) {
    if (p.stability != Stability::stable || std::abs(p.n1 - n1_end) > 1.0) continue;
    if (!best || std::abs(p.n1 - n1_end) < std::abs(best->n1 - n1_end)) best = p;
  }
  return best;
}

void write_flux_curves(const std::filesystem::path& out, const FluxFunction& f, const std::vector<FluxPoint>& points) {
  std::string curve = "N,F,dF_dN\n";
  const int samples = 1000;
  for (int i = 0; i <= samples; ++i) {
    const double n = f.n_max() * i / samples;
    curve += fmt::format("{:.9g},{:.9g},{:.9g}\n", n, f(n), f.derivative(n));
  }
  write_file_atomic(out / "flux_function.csv", curve);
  std::string input = "N,rate,rate_stderr\n";
  for (const auto& p : points) input += fmt::format("{},{:.9g},{:.9g}\n", p.n, p.rate, p.rate_stderr);
  write_file_atomic(out / "flux_input.csv", input);
}

struct TotalsRange {
  double first = 0, last = 0, step = 0;
};

// --totals first:last:step, checked against the table (F is not extrapolated).
TotalsRange totals_range(const FluxFunction& f, const std::string& range) {
  TotalsRange r{2.0, std::floor(f.n_max()), std::max(1.0, std::round(f.n_max() / 400.0))};
  if (!range.empty()) {
    double a = 0, b = 0, c = 0;
    char x = 0, y = 0;
    std::istringstream s(range);
    if (!(s >> a >> x >> b >> y >> c) || x != ':' || y != ':' || !(s >> std::ws).eof() || !(a > 0) || !(b >= a) ||
        !(c > 0)) {
      throw ConfigError("--totals", fmt::format("'{}' must be first:last:step with 0 < first <= last, step > 0", range));
    }
    r = {a, b, c};
  }
  if (r.last > f.n_max()) {
    throw ConfigError("--totals", fmt::format("last total {} exceeds the flux table's largest N ({})", r.last, f.n_max()));
  }
  return r;
}

void write_bifurcation(const std::filesystem::path& out, const FluxFunction& f, const std::vector<FluxPoint>& points,
                       const TotalsRange& range, std::size_t bootstrap, nlohmann::json& summary) {
  const double lo = range.first, hi = range.last, step = range.step;
  std::string csv = "total_N,N_1,eps,stability,slope\n";
  std::size_t rows = 0;
  for (double n = lo; n <= hi + 1e-9; n += step) {
    for (const auto& p : fixed_points(f, n)) {
      if (p.n1 > 0.5 * n) continue;  // mirror images carry the same eps
      csv += fmt::format("{:.9g},{:.12g},{:.9g},{},{:.9g}\n", n, p.n1, p.eps, to_string(p.stability), p.slope);
      ++rows;
    }
  }
  write_file_atomic(out / "bifurcation.csv", csv);
  summary["bifurcation"] = {{"file", "bifurcation.csv"}, {"total_first", lo}, {"total_last", hi}, {"total_step", step},
                            {"rows", rows}};
  if (bootstrap == 0) return;
  // The largest stable eps with its bootstrap spread, on at most about 100 of the totals.
  std::vector<double> totals;
  const double every = step * std::max(1.0, std::ceil((hi - lo) / step / 100.0));
  for (double n = lo; n <= hi + 1e-9; n += every) totals.push_back(n);
  const auto u = bootstrap_flux_model(points, f.smoothing(), totals, bootstrap);
  std::string unc = "total_N,eps_stable,eps_stable_stderr,eps_stable_p16,eps_stable_p84\n";
  for (std::size_t i = 0; i < totals.size(); ++i) {
    const auto& e = u.stable_eps[i];
    unc += fmt::format("{:.9g},{:.9g},{},{},{}\n", totals[i], largest_stable_eps(f, totals[i]),
                       e ? fmt::format("{:.9g}", e->standard_deviation) : "", e ? fmt::format("{:.9g}", e->p16) : "",
                       e ? fmt::format("{:.9g}", e->p84) : "");
  }
  write_file_atomic(out / "bifurcation_uncertainty.csv", unc);
  summary["bifurcation"]["uncertainty_file"] = "bifurcation_uncertainty.csv";
}

// The DEM run must be of the conditions F(N) was measured in: the same drive, gravity and
// window position (the single cell's virtual window standing for the divider's window).
// Checked when the flux table has the base_config.toml that granseg flux writes beside it.
void check_dem_conditions(const std::string& flux_file, const std::string& window, const std::string& dem_dir) {
  const auto flux_config = std::filesystem::path(flux_file).parent_path() / "base_config.toml";
  const auto dem_config = std::filesystem::path(dem_dir) / "config.toml";
  if (!std::filesystem::exists(flux_config) || !std::filesystem::exists(dem_config)) return;
  // The DEM run's driven pistons as it ran them (resolved: absent values from drive.*).
  const Config f = load_config(flux_config), d = resolve_config(load_config(dem_config));
  std::vector<std::string> differ;
  const auto compare = [&](const std::string& what, double a, double b) {
    if (std::abs(a - b) > 1e-9 * std::max(std::abs(a), std::abs(b)))
      differ.push_back(fmt::format("{} {:g} (flux table) against {:g} (DEM run)", what, a, b));
  };
  for (auto [name, piston] : {std::pair{"right_1", &d.pistons.right_1}, std::pair{"right_2", &d.pistons.right_2}}) {
    compare(fmt::format("the driven piston's frequency (drive.frequency; pistons.{}.frequency)", name),
            f.drive.frequency, *piston->frequency);
    compare(fmt::format("the driven piston's amplitude (drive.amplitude; pistons.{}.amplitude)", name),
            f.drive.amplitude, *piston->amplitude);
  }
  for (int k = 0; k < 3; ++k) compare("gravity.vector", f.gravity.vector[k], d.gravity.vector[k]);
  for (const auto& w : f.virtual_windows)
    if (w.name == window) {
      compare("the window centre (virtual window x, DEM window.center)", w.center, d.window.center);
      compare("the window width (virtual window, DEM window.width)", w.width, d.window.width);
    }
  if (differ.empty()) return;
  throw ConfigError("--dem", fmt::format("{} was not run in the conditions of {}'s window {}: {}", dem_dir, flux_file,
                                         window, fmt::join(differ, "; ")));
}

void run_model(const ModelCommandOptions& o) {
  const FluxTable table = read_flux_csv(o.flux_file);
  std::string window = o.window;
  if (window.empty()) {
    if (table.windows.size() != 1) {
      std::string known;
      for (const auto& w : table.windows) known += (known.empty() ? "" : ", ") + w;
      throw ConfigError("--window", fmt::format("{} holds several windows ({}): say which with --window", o.flux_file, known));
    }
    window = table.windows.front();
  }
  // A row at N = 0 (the reader has checked that its rate is 0) is the origin, which the flux
  // function adds itself.
  std::vector<FluxPoint> points;
  for (const auto& p : table.of(window))
    if (p.n != 0) points.push_back(p);
  const FluxFunction f(points, flux_smoothing_from(o.smooth));
  const auto peak = f.peak();

  std::optional<double> total = o.total, duration = o.duration;
  nlohmann::json dem;
  if (!o.dem_dir.empty()) {
    dem = read_json(std::filesystem::path(o.dem_dir) / "summary.json");
    if (dem.value("cell", "") != "double" || !dem.contains("segregation")) {
      throw ConfigError("--dem", o.dem_dir + " is not a finished double-cell run (its summary.json has no segregation)");
    }
    check_dem_conditions(o.flux_file, window, o.dem_dir);
    const double n_dem = dem.at("N").get<double>();
    if (total && *total != n_dem) {
      throw ConfigError("--total", fmt::format("{} differs from the DEM run's N = {}", *total, n_dem));
    }
    total = n_dem;
    if (!duration) duration = dem.at("simulated_time").get<double>();
  }
  if (!total && !o.bifurcation) {
    throw ConfigError("--total", "give the total particle number (--total), a DEM run to compare with (--dem), or --bifurcation");
  }
  // Every argument is checked before the output directory is made: a refused command leaves nothing.
  if (total) {
    if (*total > f.n_max()) {
      throw ConfigError(o.dem_dir.empty() ? "--total" : "--dem",
                        fmt::format("total N = {} exceeds the flux table's largest N ({}): N_1 can reach N, and F is "
                                    "not extrapolated; measure F up to N, or choose a smaller total",
                                    *total, f.n_max()));
    }
    if (o.n1 && *o.n1 > *total) {
      throw ConfigError("--n1", fmt::format("initial N_1 = {} must lie in [0, N = {}]", *o.n1, *total));
    }
    if (!duration) throw ConfigError("--duration", "give the simulated time to solve for (seconds)");
    if (o.sample_interval > *duration) {
      throw ConfigError("--sample-interval",
                        fmt::format("{} s is longer than the duration ({} s)", o.sample_interval, *duration));
    }
  }
  const std::optional<TotalsRange> totals =
      o.bifurcation ? std::optional<TotalsRange>(totals_range(f, o.totals)) : std::nullopt;
  if (!o.totals.empty() && !o.bifurcation) throw ConfigError("--totals", "applies to --bifurcation only; add it");

  const std::filesystem::path out = o.out_dir;
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out)) {
    throw ConfigError("--out", out.string() + " is a file, not a directory");
  }
  std::filesystem::create_directories(out);
  nlohmann::json summary;
  summary["granseg_version"] = build_version();
  summary["window"] = window;
  summary["smoothing"] = to_string(f.smoothing());
  summary["smoothing_description"] = f.description();
  nlohmann::json warnings = nlohmann::json::array();
  if (f.smoothing() == FluxSmoothing::log_cubic) {
    const auto finite = [](double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); };
    summary["fit"] = {{"coefficients_of_ln_N_powers", f.coefficients()},
                      {"chi2_per_dof", finite(f.chi2_per_dof())},
                      {"chi2_p_value", finite(f.chi2_p_value())},
                      {"poor", f.chi2_p_value() < kPoorFitP}};
    if (f.chi2_p_value() < kPoorFitP) {
      warnings.push_back(fmt::format(
          "the log-cubic fit is poor (chi^2/dof = {:.3g}, p = {:.2g} < {}): F is not of that shape within the "
          "table's errors, so N_c and the fixed points are biased; use --smooth makima",
          f.chi2_per_dof(), f.chi2_p_value(), kPoorFitP));
    }
  } else {
    summary["fit"] = {{"note", "an interpolant through every point: no chi^2; the bootstrap gives the uncertainty"}};
  }
  {
    const auto top = std::max_element(points.begin(), points.end(),
                                      [](const FluxPoint& a, const FluxPoint& b) { return a.rate < b.rate; });
    summary["largest_measured_rate"] = {{"N", top->n}, {"rate", top->rate}, {"rate_stderr", top->rate_stderr}};
  }
  summary["flux_table_N_max"] = f.n_max();
  summary["flux_peak"] = {{"N", peak.n}, {"rate", peak.rate}};
  const auto any_max = f.first_maximum();
  std::optional<FluxFunction::Peak> first_max;
  if (any_max && table_shows_peak(points, *any_max)) first_max = any_max;
  summary["critical_total_N"] = first_max ? nlohmann::json(2.0 * first_max->n) : nlohmann::json(nullptr);
  summary["critical_total_N_definition"] =
      "2 x the N of the first maximum of F (the symmetric state is unstable where F'(N/2) < 0); null when F rises "
      "over the whole table, or when the table does not show F rising to that maximum and falling after it (a "
      "count on each side whose rate plus its error lies below it)";
  if (first_max) summary["flux_first_maximum"] = {{"N", first_max->n}, {"rate", first_max->rate}};
  if (!any_max) warnings.push_back(no_maximum_meaning(f.n_max()));
  if (any_max && !first_max) {
    summary["unsupported_first_maximum"] = {{"N", any_max->n}, {"rate", any_max->rate}};
    warnings.push_back(fmt::format("the smoothed F's first maximum (N = {:.4g}) is not shown by the table (no count "
                                   "on each side below it by more than its error): no critical N; measure counts "
                                   "around it",
                                   any_max->n));
  }
  {
    // Noise bumps: an interpolant keeps every maximum of the data, and N_c comes from the first.
    int maxima = 0;
    const int cells = 4000;
    for (int i = 1; i < cells; ++i) {
      const double h = f.n_max() / cells;
      if (f(i * h) >= f((i - 1) * h) && f(i * h) > f((i + 1) * h)) ++maxima;
    }
    summary["flux_local_maxima"] = maxima;
    if (maxima > 1) {
      warnings.push_back(fmt::format("the smoothed F has {} local maxima; N_c is twice the first: if the earlier ones "
                                     "are noise bumps of the table, N_c is pulled low (see the bootstrap spread; "
                                     "smaller errors or fewer, better measured counts help)",
                                     maxima));
    }
  }
  std::optional<FluxModelUncertainty> uncertainty;
  if (o.bootstrap > 0) {
    std::vector<double> at;
    if (total) at.push_back(*total);
    uncertainty = bootstrap_flux_model(points, f.smoothing(), at, o.bootstrap);
    const auto& u = *uncertainty;
    summary["uncertainty"] = {
        {"method", "parametric bootstrap: each rate drawn from a normal distribution about the table's value with "
                   "its standard error, smoothed the same way; stderr = standard deviation of the replicates, p16 "
                   "and p84 their central 68 %"},
        {"replicates", u.replicates},
        {"refused_by_the_smoothing", u.failed},
        {"without_maximum", u.without_maximum},
        {"critical_total_N", spread_json(u.critical_total_n)}};
    summary["critical_total_N_stderr"] =
        u.critical_total_n ? nlohmann::json(u.critical_total_n->standard_deviation) : nlohmann::json(nullptr);
    if (u.without_maximum > u.replicates / 10) {
      warnings.push_back(fmt::format("{} of {} bootstrap replicates of F have no maximum within the table: N_c is "
                                     "not resolved by these errors",
                                     u.without_maximum, u.replicates));
    }
  }

  nlohmann::json config = {{"flux", std::filesystem::absolute(o.flux_file).string()},
                           {"window", window},
                           {"smooth", o.smooth},
                           {"bootstrap", o.bootstrap},
                           {"sample_interval", o.sample_interval},
                           {"abs_tolerance", o.abs_tol},
                           {"rel_tolerance", o.rel_tol},
                           {"bifurcation", o.bifurcation}};
  if (!o.totals.empty()) config["totals"] = o.totals;
  if (!o.dem_dir.empty()) config["dem"] = std::filesystem::absolute(o.dem_dir).string();

  if (total) {
    ModelOptions mo;
    mo.total = *total;
    mo.n1_initial = o.n1 ? *o.n1 : seeded_initial_n1(*total);
    mo.duration = *duration;
    mo.sample_interval = o.sample_interval;
    mo.abs_tolerance = o.abs_tol;
    mo.rel_tolerance = o.rel_tol;
    config["total"] = mo.total;
    config["n1_initial"] = mo.n1_initial;
    config["duration"] = mo.duration;
    const FluxModelRun model = run_flux_model(f, mo);
    const ModelSolution& sol = model.solution;
    std::string csv = "t,N_1,N_2,eps_1\n";
    for (std::size_t i = 0; i < sol.t.size(); ++i)
      csv += fmt::format("{:.9g},{:.15g},{:.15g},{:.12g}\n", sol.t[i], sol.n1[i], sol.n2[i], model.eps1[i]);
    write_file_atomic(out / "timeseries.csv", csv);
    const SegregationResult& seg = model.segregation;
    const std::vector<FixedPoint>& fps = model.fixed_points;
    summary["N"] = mo.total;
    summary["N_1_initial"] = mo.n1_initial;
    summary["N_1_final"] = sol.n1.back();
    summary["duration"] = mo.duration;
    summary["integrator"] = {{"method", "Dormand-Prince 5(4), adaptive, dense output (Boost.Odeint)"},
                             {"abs_tolerance", mo.abs_tolerance},
                             {"rel_tolerance", mo.rel_tolerance},
                             {"steps", sol.steps}};
    summary["segregation"] = segregation_json(seg);
    summary["eps_steady"] = seg.eps ? nlohmann::json(*seg.eps) : nlohmann::json(nullptr);
    summary["tau"] = seg.tau ? nlohmann::json(*seg.tau) : nlohmann::json(nullptr);
    summary["fixed_points"] = fixed_points_json(fps);
    summary["eps_stable_fixed_point"] = largest_stable_eps(f, mo.total);
    if (uncertainty) {
      summary["uncertainty"]["eps_stable_fixed_point"] = spread_json(uncertainty->stable_eps.front());
      summary["eps_stable_fixed_point_stderr"] =
          uncertainty->stable_eps.front() ? nlohmann::json(uncertainty->stable_eps.front()->standard_deviation)
                                          : nlohmann::json(nullptr);
    }
    const auto at = reached(fps, sol.n1.back());
    summary["reached_fixed_point"] = at ? nlohmann::json{{"N_1", at->n1}, {"eps", at->eps}} : nlohmann::json(nullptr);
    if (!dem.is_null()) {
      const auto& g = dem.at("segregation");
      nlohmann::json cmp = {{"dem_dir", std::filesystem::absolute(o.dem_dir).string()},
                            {"N", mo.total},
                            {"dem", g},
                            {"model", {{"eps", summary["eps_steady"]}, {"tau", summary["tau"]},
                                       {"verdict", to_string(seg.verdict)}, {"segregated", seg.segregated},
                                       {"eps_stable_fixed_point", summary["eps_stable_fixed_point"]},
                                       {"eps_stable_fixed_point_stderr",
                                        summary.value("eps_stable_fixed_point_stderr", nlohmann::json(nullptr))}}}};
      if (dem.contains("geometry")) cmp["dem_window_center"] = dem["geometry"].value("window_center", 0.0);
      cmp["flux_window"] = window;
      write_file_atomic(out / "comparison.json", cmp.dump(2) + "\n");
      summary["comparison"] = "comparison.json";
    }
    fmt::print(stderr, "granseg: N = {}: {}, eps_raw = {:.4f}{}, fixed points:", mo.total, to_string(seg.verdict),
               seg.eps_raw,
               seg.tau ? fmt::format(", tau = {:.1f} s", *seg.tau)
                       : seg.tau_censored ? fmt::format(", tau > {:.1f} s (censored)", *seg.tau_lower_bound) : std::string());
    for (const auto& p : fps) fmt::print(stderr, " {:.1f} ({})", p.n1, to_string(p.stability));
    fmt::print(stderr, "\n");
  }
  if (totals) write_bifurcation(out, f, points, *totals, o.bootstrap, summary);
  summary["warnings"] = warnings;
  for (const auto& w : warnings) fmt::print(stderr, "granseg: warning: {}\n", w.get<std::string>());
  write_flux_curves(out, f, points);
  write_file_atomic(out / "model_config.json", config.dump(2) + "\n");
  write_file_atomic(out / "summary.json", summary.dump(2) + "\n");
  const auto nc_error = uncertainty && uncertainty->critical_total_n
                            ? fmt::format(" +- {:.0f}", uncertainty->critical_total_n->standard_deviation)
                            : std::string();
  fmt::print(stderr, "granseg: window {}: F peaks at N = {:.0f} ({:.3g} /s), critical total N_c = {}; wrote {}\n",
             window, peak.n, peak.rate,
             first_max ? fmt::format("{:.0f}{}", 2.0 * first_max->n, nc_error)
                       : std::string(any_max ? "none (the table does not show F's maximum)" : "none (F rises over the table)"),
             out.string());
}

}  // namespace

void add_model_command(CLI::App& app) {
  auto o = std::make_shared<ModelCommandOptions>();
  CLI::App* cmd = app.add_subcommand("model", "solve the flux model dN_1/dt = -F(N_1) + F(N - N_1) on a measured F(N)");
  cmd->add_option("--flux", o->flux_file, "flux.csv written by granseg flux")->required()->check(CLI::ExistingFile);
  cmd->add_option("--window", o->window, "window of the table to use (needed when it has several)");
  cmd->add_option("--smooth", o->smooth,
                  "how F(N) is made smooth: makima (modified Akima interpolation through every point), pchip "
                  "(monotone interpolation, extrema pinned to the points) or log-cubic (weighted fit of ln F, a cubic "
                  "in ln N, biased where F is not of that shape)")
      ->capture_default_str()
      ->check(CLI::IsMember({"makima", "pchip", "log-cubic"}));
  cmd->add_option("--bootstrap", o->bootstrap,
                  "replicates of the parametric bootstrap that gives N_c and the fixed points' eps their uncertainty "
                  "from the table's errors (0: none)")
      ->capture_default_str();
  cmd->add_option("--total", o->total, "total particle number N, at most the flux table's largest N")
      ->check(positive_number());
  cmd->add_option("--n1", o->n1, "initial N_1, in [0, N] (default N/2 + 1: a one-particle seed asymmetry)")
      ->check(non_negative_number());
  cmd->add_option("--duration", o->duration, "simulated time [s] (default with --dem: the DEM run's)")
      ->check(positive_number());
  cmd->add_option("--sample-interval", o->sample_interval, "output spacing [s]")->capture_default_str()->check(positive_number());
  cmd->add_option("--abs-tol", o->abs_tol, "integrator absolute tolerance [particles]")->capture_default_str()->check(positive_number());
  cmd->add_option("--rel-tol", o->rel_tol, "integrator relative tolerance")->capture_default_str()->check(positive_number());
  cmd->add_flag("--bifurcation", o->bifurcation, "also write bifurcation.csv: every fixed point's eps versus total N");
  cmd->add_option("--totals", o->totals, "totals for --bifurcation, first:last:step (default 2 to the table's N_max)");
  cmd->add_option("--dem", o->dem_dir, "double-cell run directory to compare with (sets N and the duration)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out,-o", o->out_dir, "output directory (created): summary.json, timeseries.csv, ...")->required()->check(out_directory())->check(not_a_run_directory());
  cmd->footer(
      "Examples:\n"
      "  granseg model --flux out/flux/flux.csv --window x20mm --total 2000 --duration 300 --out out/model\n"
      "  granseg model --flux out/flux/flux.csv --window x20mm --dem out/dem --bifurcation --out out/model\n"
      "(out/dem: a double-cell run, e.g. granseg run scenarios/double_cell_10hz.toml --out out/dem)");
  cmd->callback([o]() { run_model(*o); });
}

}  // namespace granseg::cli
