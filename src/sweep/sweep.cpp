#include "sweep/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "analysis/seed_statistics.hpp"
#include "flux/flux_function.hpp"
#include "flux/flux_table.hpp"
#include "flux/flux_uncertainty.hpp"
#include "io/atomic_file.hpp"
#include "io/csv_text.hpp"

namespace granseg {
namespace {

std::vector<std::string> axis_values(const toml::node& node, const std::string& where) {
  const toml::array* a = node.as_array();
  if (!a || a->empty()) throw ConfigError(where, "expected a non-empty list of values");
  std::vector<std::string> out;
  for (const auto& v : *a) out.push_back(toml_value_text(v));
  return out;
}

// A point listed twice would run twice into two directories and count twice in its averages.
void refuse_repeated_points(const std::vector<std::vector<std::string>>& axis, const std::string& where) {
  for (std::size_t i = 0; i < axis.size(); ++i)
    for (std::size_t j = i + 1; j < axis.size(); ++j)
      if (axis[i] == axis[j])
        throw ConfigError(where, fmt::format("the point ({}) is listed twice (entries {} and {})",
                                             fmt::join(axis[i], ", "), i + 1, j + 1));
}


// Applies the [quick] table to the file's own tables: seeds replaced, set entries added or
// replaced, grid and zip lists replaced (only for keys the file sweeps).
void apply_quick(toml::table& t) {
  const toml::node* q = t.get("quick");
  if (!q) return;
  if (!q->is_table()) throw ConfigError("quick", "expected a table (seeds, set, grid, zip)");
  for (const auto& [k, v] : *q->as_table()) {
    const std::string key(k.str());
    if (key == "seeds") {
      t.insert_or_assign("seeds", v);
      continue;
    }
    if (key != "set" && key != "grid" && key != "zip") {
      throw ConfigError("quick." + key, "unknown key (expected seeds, set, grid, zip)");
    }
    if (!v.is_table()) throw ConfigError("quick." + key, "expected a table of \"key\" = value");
    if (key == "set" && !t.contains("set")) t.insert("set", toml::table{});
    toml::table* target = t.get(key) ? t.get(key)->as_table() : nullptr;
    if (!target) throw ConfigError("quick." + key, "the sweep has no [" + key + "] to change");
    for (const auto& [kk, vv] : *v.as_table()) {
      const std::string name(kk.str());
      if (key != "set" && !target->contains(name)) {
        throw ConfigError("quick." + key + "." + name, "not a key of the sweep's [" + key + "]");
      }
      target->insert_or_assign(name, vv);
    }
  }
}

}  // namespace

SweepSpec read_sweep(const std::filesystem::path& file, SweepMode mode) {
  toml::table t = read_toml_file(file);
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (key != "base" && key != "seeds" && key != "set" && key != "grid" && key != "zip" && key != "quick" &&
        key != "analysis") {
      throw ConfigError(key, "unknown sweep key (expected base, seeds, [set], [grid], [zip], [quick], [analysis])");
    }
  }
  if (mode == SweepMode::kQuick) apply_quick(t);
  SweepSpec spec;
  spec.mode = mode;
  if (const toml::node* a = t.get("analysis")) {
    if (!a->is_table()) throw ConfigError("analysis", "expected a table (flux_table, model_window, model_totals)");
    for (const auto& [k, v] : *a->as_table()) {
      const std::string key(k.str());
      if (key == "flux_table" && v.is_boolean()) {
        spec.analysis.flux_table = v.value<bool>().value_or(false);
      } else if (key == "model_window" && v.is_string()) {
        spec.analysis.model_window = v.value<std::string>().value_or("");
      } else if (key == "model_totals" && v.is_array()) {
        for (const auto& e : *v.as_array()) {
          const auto n = e.value<double>();
          if (!n || !(*n > 0.0)) throw ConfigError("analysis.model_totals", "expected a list of positive totals N");
          spec.analysis.model_totals.push_back(*n);
        }
      } else {
        throw ConfigError("analysis." + key,
                          "expected flux_table = true/false, model_window = \"name\" or model_totals = [N, ...]");
      }
    }
  }
  const auto base = t["base"].value<std::string>();
  if (!base) throw ConfigError("base", "the sweep needs base = \"scenario.toml\"");
  spec.base = std::filesystem::path(*base).is_absolute() ? std::filesystem::path(*base) : file.parent_path() / *base;
  if (!std::filesystem::exists(spec.base)) throw ConfigError("base", spec.base.string() + " does not exist");

  if (const auto n = t["seeds"].value<std::int64_t>(); n && !t["seeds"].is_floating_point()) {
    if (*n < 1 || *n > 100000) throw ConfigError("seeds", fmt::format("{} is not between 1 and 100000", *n));
    for (std::int64_t s = 1; s <= *n; ++s) spec.seeds.push_back(s);
  } else if (const toml::array* a = t["seeds"].as_array()) {
    for (const auto& v : *a) {
      const auto s = v.value<std::int64_t>();
      if (!s || !v.is_integer() || *s < 0) throw ConfigError("seeds", "a list of seeds must hold whole numbers >= 0");
      if (std::find(spec.seeds.begin(), spec.seeds.end(), *s) != spec.seeds.end())
        throw ConfigError("seeds", fmt::format("seed {} appears twice", *s));
      spec.seeds.push_back(*s);
    }
    if (spec.seeds.empty()) throw ConfigError("seeds", "the list of seeds is empty");
  } else if (t.contains("seeds")) {
    throw ConfigError("seeds", "expected a count (seeds = 3) or a list (seeds = [1, 2])");
  } else {
    spec.seeds.push_back(1);
  }

  if (const toml::node* set = t.get("set")) {
    if (!set->is_table()) throw ConfigError("set", "expected a table of \"key\" = value");
    for (const auto& [k, v] : *set->as_table()) spec.fixed.push_back(std::string(k.str()) + "=" + toml_value_text(v));
  }
  // Axes: each grid key its own, the zip keys together as one.
  std::vector<std::vector<std::vector<std::string>>> axes;  // axis -> choice -> values of its keys
  if (const toml::node* grid = t.get("grid")) {
    if (!grid->is_table()) throw ConfigError("grid", "expected a table of \"key\" = [values]");
    for (const auto& [k, v] : *grid->as_table()) {
      const std::string key(k.str());
      spec.keys.push_back(key);
      std::vector<std::vector<std::string>> axis;
      for (auto& value : axis_values(v, "grid." + key)) axis.push_back({value});
      refuse_repeated_points(axis, "grid." + key);
      axes.push_back(std::move(axis));
    }
  }
  if (const toml::node* zip = t.get("zip")) {
    if (!zip->is_table()) throw ConfigError("zip", "expected a table of \"key\" = [values] of equal length");
    std::vector<std::vector<std::string>> columns;
    for (const auto& [k, v] : *zip->as_table()) {
      spec.keys.push_back(std::string(k.str()));
      columns.push_back(axis_values(v, "zip." + std::string(k.str())));
      if (columns.back().size() != columns.front().size()) {
        throw ConfigError("zip." + std::string(k.str()),
                          fmt::format("has {} values, but zip.{} has {}: every zip key needs one value per point",
                                      columns.back().size(), spec.keys[spec.keys.size() - columns.size()],
                                      columns.front().size()));
      }
    }
    if (!columns.empty()) {
      std::vector<std::vector<std::string>> axis(columns.front().size());
      for (std::size_t i = 0; i < axis.size(); ++i)
        for (const auto& c : columns) axis[i].push_back(c[i]);
      refuse_repeated_points(axis, "zip");
      axes.push_back(std::move(axis));
    }
  }
  for (const auto& key : spec.keys) {
    if (std::count(spec.keys.begin(), spec.keys.end(), key) > 1) throw ConfigError(key, "swept twice (grid and zip)");
    for (const auto& f : spec.fixed)
      if (f.rfind(key + "=", 0) == 0)
        throw ConfigError(key, "both fixed in [set] and swept: the sweep's values would silently win; keep one");
    if (key == "run.seed") throw ConfigError(key, "use seeds = ... for the seeds, not a swept run.seed");
  }
  if (spec.analysis.flux_table && std::find(spec.keys.begin(), spec.keys.end(), "particles.count") == spec.keys.end()) {
    throw ConfigError("analysis.flux_table", "needs particles.count among the swept keys (F(N) is a table over N)");
  }
  // The cartesian product, last axis fastest.
  std::vector<std::size_t> index(axes.size(), 0);
  std::size_t count = 1;
  for (const auto& a : axes) count *= a.size();
  if (count > 100000) throw ConfigError("grid", fmt::format("{} points is more than a sweep should hold (1e5)", count));
  for (std::size_t p = 0; p < count; ++p) {
    SweepPoint point;
    point.name = fmt::format("p{:03}", p);
    for (std::size_t a = 0; a < axes.size(); ++a)
      for (const auto& v : axes[a][index[a]]) point.values.push_back(v);
    spec.points.push_back(std::move(point));
    for (std::size_t a = axes.size(); a-- > 0;) {
      if (++index[a] < axes[a].size()) break;
      index[a] = 0;
    }
  }
  return spec;
}

std::vector<EnsembleRun> sweep_runs(const SweepSpec& spec, const std::filesystem::path& dir) {
  std::vector<EnsembleRun> runs;
  for (const auto& point : spec.points) {
    for (const auto seed : spec.seeds) {
      std::vector<std::string> overrides = spec.fixed;
      for (std::size_t k = 0; k < spec.keys.size(); ++k) overrides.push_back(spec.keys[k] + "=" + point.values[k]);
      overrides.push_back(fmt::format("run.seed={}", seed));
      Config c;
      try {
        c = load_config(spec.base, overrides);
      } catch (const ConfigError& e) {
        throw ConfigError(e.key(), fmt::format("{} (sweep point {}, seed {})", e.message(), point.name, seed));
      }
      if (spec.analysis.flux_table && !spec.analysis.model_window.empty() &&
          std::none_of(c.virtual_windows.begin(), c.virtual_windows.end(),
                       [&](const auto& w) { return w.name == spec.analysis.model_window; })) {
        throw ConfigError("analysis.model_window", fmt::format("no virtual window named {} in the runs (sweep point {})",
                                                               spec.analysis.model_window, point.name));
      }
      runs.push_back({fmt::format("{}/s{}", point.name, seed), c, dir / "runs" / point.name / fmt::format("s{}", seed)});
    }
  }
  return runs;
}

namespace {

// One row of flux/critical.csv: the flux model on one choice's table (the model_window's points,
// makima as granseg model's default): N_c = 2 x the N of F's first maximum, its spread over 200
// bootstrap replicates of the table (flux_uncertainty), and the largest stable eps at each of
// model_totals (0: only the even state is stable). Empty fields where F has no maximum or a
// total exceeds the table, and no N_c where the table does not show F rising to its first
// maximum and falling after it (maximum_within_table 0; empty: F has no maximum). How much of
// the choice's plan the table holds (counts with a finished run, runs finished, each against
// the plan) comes first: an interrupted sweep's row rests on part of its counts, and its N_c
// may move when the rest finish.
struct GroupProgress {
  std::size_t counts_done = 0, counts_planned = 0, runs_done = 0, runs_planned = 0;
};

std::string critical_row(const std::string& name, const std::vector<std::string>& values, const FluxTable& table,
                         const GroupProgress& progress, const SweepAnalysis& a) {
  std::string row = name;
  for (const auto& v : values) row.append(",").append(csv_field(v));
  row.append(",").append(csv_field(a.model_window));
  row += fmt::format(",{},{},{},{}", progress.counts_done, progress.counts_planned, progress.runs_done,
                     progress.runs_planned);
  const auto blank = [&](std::size_t fields) {
    for (std::size_t k = 0; k < fields; ++k) row += ",";
    return row + "\n";
  };
  const std::size_t eps_fields = 2 * a.model_totals.size();
  // (sweep_runs checked before the runs that every run has the window.)
  const std::vector<FluxPoint>& points = table.of(a.model_window);
  std::optional<FluxFunction> f;
  try {
    f.emplace(points, FluxSmoothing::makima);
  } catch (const FluxTableError&) {
    return blank(9 + eps_fields);  // fewer than 3 counts finished
  }
  std::vector<double> totals;
  for (const double n : a.model_totals)
    if (n <= f->n_max()) totals.push_back(n);
  const FluxModelUncertainty u = bootstrap_flux_model(points, FluxSmoothing::makima, totals, 200);
  const auto num = [](std::optional<double> v) { return v ? fmt::format("{:.6g}", *v) : std::string(); };
  // A maximum the table does not show (table_shows_peak) gives no N_c, nor a spread.
  const auto any_maximum = f->first_maximum();
  std::optional<FluxFunction::Peak> first;
  if (any_maximum && table_shows_peak(points, *any_maximum)) first = any_maximum;
  row += first ? ",1" : (any_maximum ? ",0" : ",");
  const auto& c = first ? u.critical_total_n : std::nullopt;
  row += fmt::format(",{},{},{},{},{},{},{},{}", num(first ? std::optional(2.0 * first->n) : std::nullopt),
                     num(c ? std::optional(c->standard_deviation) : std::nullopt), num(c ? std::optional(c->p16) : std::nullopt),
                     num(c ? std::optional(c->p84) : std::nullopt), u.replicates, u.without_maximum,
                     num(first ? std::optional(first->n) : std::nullopt),
                     num(first ? std::optional(first->rate) : std::nullopt));
  std::size_t t = 0;
  for (const double n : a.model_totals) {
    if (n > f->n_max()) {
      row += ",,";
      continue;
    }
    const auto& e = u.stable_eps[t++];
    row += fmt::format(",{},{}", num(largest_stable_eps(*f, n)), num(e ? std::optional(e->standard_deviation) : std::nullopt));
  }
  return row + "\n";
}

// flux.csv from the runs' virtual-window rates, each count's seeds together: DIR/flux.csv for
// a sweep over particles.count alone; with other swept keys, one table per combination of
// their values (the choice a calibration compares), DIR/flux/g000/flux.csv, ... in order of
// first appearance, listed in DIR/flux/index.csv (group, then each other key's value).
void write_sweep_flux_table(const SweepSpec& spec, const std::vector<EnsembleRun>& runs,
                            const std::vector<EnsembleOutcome>& outcomes, const std::filesystem::path& dir) {
  const auto count_key = static_cast<std::size_t>(
      std::find(spec.keys.begin(), spec.keys.end(), "particles.count") - spec.keys.begin());
  std::vector<std::vector<std::string>> groups;  // the other keys' values of each group
  std::vector<std::vector<std::pair<std::int64_t, std::vector<nlohmann::json>>>> by_count;
  std::vector<GroupProgress> progress;
  std::size_t k = 0;
  for (const auto& point : spec.points) {
    std::vector<std::string> others;
    for (std::size_t key = 0; key < spec.keys.size(); ++key)
      if (key != count_key) others.push_back(point.values[key]);
    auto g = static_cast<std::size_t>(std::find(groups.begin(), groups.end(), others) - groups.begin());
    if (g == groups.size()) {
      groups.push_back(others);
      by_count.emplace_back();
      progress.emplace_back();
    }
    std::vector<nlohmann::json> done;
    for (std::size_t s = 0; s < spec.seeds.size(); ++s, ++k)
      if (outcomes[k].error.empty()) done.push_back(outcomes[k].summary);
    progress[g].counts_planned += 1;
    progress[g].runs_planned += spec.seeds.size();
    progress[g].runs_done += done.size();
    progress[g].counts_done += done.empty() ? 0 : 1;
    if (!done.empty()) by_count[g].push_back({runs[k - 1].config.particles.count, std::move(done)});
  }
  if (spec.keys.size() == 1) {
    const FluxTable table = flux_table_from_runs(by_count.front());
    if (!table.windows.empty()) write_file_atomic(dir / "flux.csv", flux_csv_text(table));
    return;
  }
  std::string index = "group", critical = "group";
  for (std::size_t key = 0; key < spec.keys.size(); ++key)
    if (key != count_key) index.append(",").append(csv_field(spec.keys[key]));
  critical += index.substr(5);
  index += "\n";
  critical += ",window,counts_finished,counts_planned,runs_finished,runs_planned,maximum_within_table,"
              "critical_total_N,critical_total_N_stderr,critical_total_N_p16,critical_total_N_p84,"
              "bootstrap_replicates,replicates_without_maximum,flux_first_maximum_N,flux_first_maximum_rate";
  for (const double n : spec.analysis.model_totals) critical += fmt::format(",stable_eps_N{0:g},stable_eps_N{0:g}_stderr", n);
  critical += "\n";
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const std::string name = fmt::format("g{:03}", g);
    index += name;
    for (const auto& v : groups[g]) index.append(",").append(csv_field(v));
    index += "\n";
    const FluxTable table = flux_table_from_runs(by_count[g]);
    if (table.windows.empty()) continue;
    std::filesystem::create_directories(dir / "flux" / name);
    write_file_atomic(dir / "flux" / name / "flux.csv", flux_csv_text(table));
    if (!spec.analysis.model_window.empty()) critical += critical_row(name, groups[g], table, progress[g], spec.analysis);
  }
  std::filesystem::create_directories(dir / "flux");
  write_file_atomic(dir / "flux" / "index.csv", index);
  if (!spec.analysis.model_window.empty()) write_file_atomic(dir / "flux" / "critical.csv", critical);
}

}  // namespace

SweepResult run_sweep(const SweepSpec& spec, const std::filesystem::path& sweep_file, const std::filesystem::path& dir,
                      const EnsembleOptions& options, const SweepShare& share) {
  const auto runs = sweep_runs(spec, dir);
  if (share.size > 1) {
    const std::vector<std::size_t> order = longest_first(runs);
    std::vector<EnsembleRun> mine;
    for (std::size_t k = static_cast<std::size_t>(share.rank); k < order.size(); k += static_cast<std::size_t>(share.size))
      mine.push_back(runs[order[k]]);
    EnsembleOptions o = options;
    o.tag = fmt::format("rank {}/{}: ", share.rank, share.size);
    const auto outcomes = run_ensemble(mine, o);
    SweepResult r;
    r.runs = mine.size();
    for (const auto& out : outcomes) r.failed += out.error.empty() ? 0 : 1;
    if (share.barrier) share.barrier();
    if (share.rank != 0) return r;
  }
  std::filesystem::create_directories(dir);
  if (const auto text = read_whole_file(sweep_file)) write_file_atomic(dir / "sweep.toml", *text);
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : spec.points) {
    nlohmann::json values = nlohmann::json::object();
    for (std::size_t k = 0; k < spec.keys.size(); ++k) values[spec.keys[k]] = p.values[k];
    points.push_back({{"point", p.name}, {"values", values}});
  }
  write_file_atomic(dir / "points.json", points.dump(2) + "\n");

  EnsembleOptions gather = options;
  // The ranks have run everything (rank 0 only reads it back), or the caller ran the runs and
  // wants only the tables (reproduce, whose failed runs must not run again here).
  gather.reuse_only = options.reuse_only || share.size > 1;
  const auto outcomes = run_ensemble(runs, gather);

  std::string header = "point";
  for (const auto& k : spec.keys) {
    header += ',';  // two appends: GCC 12 warns falsely (-Wrestrict) on "," + string
    header += csv_field(k);
  }
  std::string results =
      header +
      ",seed,verdict,eps,eps_raw,eps_raw_stderr,correlation_time,tau,tau_censored,tau_lower_bound,segregated,"
      "still_changing,time_to_eps_0.1,time_to_eps_0.2,time_to_eps_0.3,simulated_time,stop_reason,wall_time_s\n";
  std::string summary =
      header +
      ",runs,segregated_runs,not_segregated_runs,not_resolved_runs,still_changing_runs,segregated_fraction,"
      "not_segregated_fraction,not_resolved_fraction,eps_runs,eps_mean,eps_stderr,eps_lower_bound,eps_raw_mean,"
      "eps_raw_stderr,tau_runs,tau_reached,tau_median,tau_lower_bound,tau_mean,tau_stderr\n";
  const auto number = [](const std::optional<double>& v) { return v ? fmt::format("{:.9g}", *v) : std::string(); };
  const auto optional_of = [](const nlohmann::json& j) {
    return j.is_number() ? std::optional<double>(j.get<double>()) : std::nullopt;
  };
  SweepResult r;
  r.runs = runs.size();
  std::size_t k = 0;
  for (const auto& point : spec.points) {
    std::string values;
    for (const auto& v : point.values) {
      values += ',';
      values += csv_field(v);
    }
    std::vector<SeedOutcome> seeds;
    std::size_t done = 0;
    for (const auto seed : spec.seeds) {
      const auto& out = outcomes[k++];
      if (!out.error.empty()) {
        ++r.failed;
        continue;
      }
      const auto& s = out.summary;
      ++done;
      std::string fields = ",,,,,,,,,,,,";
      if (s.contains("segregation")) {
        const auto& seg = s["segregation"];
        const SeedOutcome o = seed_outcome_of(seg);
        const std::string verdict = to_string(o.verdict);
        seeds.push_back(o);
        fields = fmt::format("{},{},{},{},{},{},{},{},{},{}", verdict, number(o.eps), number(o.eps_raw),
                             number(optional_of(seg.at("eps_raw_stderr"))),
                             number(optional_of(seg.at("correlation_time"))), number(o.tau),
                             seg.at("tau_censored").get<bool>() ? 1 : 0, number(o.tau_lower_bound),
                             o.verdict == SegregationVerdict::segregated ? 1 : 0, o.still_changing ? 1 : 0);
        // The development times (segregation.hpp), whatever the verdict; empty when not reached.
        const nlohmann::json development = seg.value("development", nlohmann::json::array());
        for (std::size_t d = 0; d < std::size(kDevelopmentLevels); ++d) {
          fields += ',';
          if (d < development.size()) fields += number(optional_of(development[d].at("time")));
        }
      }
      // How long the run went and why it ended there (an adaptive run: its plateau or its maximum).
      const std::string stop = s.contains("stop") ? s["stop"].value("reason", "") : "";
      results += fmt::format("{}{},{},{},{:.9g},{},{:.3f}\n", point.name, values, seed, fields,
                             s.value("simulated_time", 0.0), stop, s.value("wall_time_s", 0.0));
    }
    const SeedStatistics st = seed_statistics(seeds);
    const auto fraction = [&](std::size_t count) {
      return st.runs == 0 ? std::string()
                          : fmt::format("{:.9g}", static_cast<double>(count) / static_cast<double>(st.runs));
    };
    const auto counted = [&](std::size_t count) { return st.runs == 0 ? std::string() : std::to_string(count); };
    summary += fmt::format("{}{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", point.name, values, done,
                           counted(st.segregated), counted(st.not_segregated), counted(st.not_resolved),
                           counted(st.still_changing), fraction(st.segregated), fraction(st.not_segregated),
                           fraction(st.not_resolved), counted(st.eps_runs), number(st.eps_mean),
                           number(st.eps_stderr), number(st.eps_lower_bound), number(st.eps_raw_mean),
                           number(st.eps_raw_stderr), counted(st.tau_runs), counted(st.tau_reached),
                           number(st.tau_median), number(st.tau_lower_bound), number(st.tau_mean),
                           number(st.tau_stderr));
  }
  write_file_atomic(dir / "results.csv", results);
  write_file_atomic(dir / "points.csv", summary);
  if (spec.analysis.flux_table) write_sweep_flux_table(spec, runs, outcomes, dir);
  return r;
}

}  // namespace granseg
