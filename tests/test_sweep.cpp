// Sweeps: the grid is the product of the [grid] axes and the [zip] group; the results do not
// depend on how many runs go at once; a repeated sweep reruns only what is missing; points.csv
// holds the mean and standard error of results.csv's rows.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "config/config.hpp"
#include "scenario/scenario.hpp"
#include "analysis/seed_statistics.hpp"
#include "flux/flux_function.hpp"
#include "flux/flux_table.hpp"
#include "sweep/sweep.hpp"

using namespace granseg;
namespace fs = std::filesystem;

namespace {
fs::path write_sweep(const fs::path& dir, const std::string& body) {
  fs::create_directories(dir);
  std::ofstream(dir / "sweep.toml") << "base = \"" << GRANSEG_TEST_SOURCE_DIR << "/scenarios/sj10.toml\"\n" << body;
  return dir / "sweep.toml";
}

const std::string kTiny =
    "seeds = 2\n[set]\n\"run.duration\" = 0.15\n\"run.output_interval\" = 0.01\n\"run.snapshot_interval\" = 0.0\n"
    "\"run.progress_interval\" = 0.0\n[grid]\n\"particles.count\" = [60, 90]\n";

std::vector<std::vector<std::string>> read_csv(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    rows.push_back(cells);
  }
  return rows;
}
}  // namespace

TEST(Sweep, GridTimesZipGivesEveryCombinationWithTheZipKeysTogether) {
  const auto file = write_sweep(fs::temp_directory_path() / "granseg_sweep_parse",
                                "seeds = [4, 9]\n[grid]\n\"particles.count\" = [100, 200, 300]\n"
                                "[zip]\n\"drive.frequency\" = [7.0, 20]\n\"window.center\" = [0.02, 0.03]\n");
  const SweepSpec spec = read_sweep(file);
  ASSERT_EQ(spec.keys, (std::vector<std::string>{"particles.count", "drive.frequency", "window.center"}));
  ASSERT_EQ(spec.points.size(), 6u);
  EXPECT_EQ(spec.seeds, (std::vector<std::int64_t>{4, 9}));
  EXPECT_EQ(spec.points[0].values, (std::vector<std::string>{"100", "7.0", "0.02"}));
  EXPECT_EQ(spec.points[1].values, (std::vector<std::string>{"100", "20", "0.03"}));
  EXPECT_EQ(spec.points[5].values, (std::vector<std::string>{"300", "20", "0.03"}));
  // The values reach the runs' configs.
  const auto runs = sweep_runs(spec, fs::temp_directory_path() / "granseg_sweep_parse" / "out");
  ASSERT_EQ(runs.size(), 12u);
  EXPECT_EQ(runs[3].config.particles.count, 100);
  EXPECT_EQ(runs[3].config.drive.frequency, 20.0);
  EXPECT_EQ(runs[3].config.window.center, 0.03);
  EXPECT_EQ(runs[3].config.run.seed, 9);
}

TEST(Sweep, BadSweepFilesNameTheKey) {
  const auto dir = fs::temp_directory_path() / "granseg_sweep_bad";
  const std::vector<std::pair<std::string, std::string>> cases{
      {"[zip]\n\"a.b\" = [1, 2]\n\"c.d\" = [1]\n", "zip.c.d: has 1 values, but zip.a.b has 2"},
      {"[grid]\n\"particles.count\" = [50, 100, 50]\n", "grid.particles.count: the point (50) is listed twice"},
      {"[zip]\n\"drive.frequency\" = [7.0, 20, 7.0]\n\"window.center\" = [0.02, 0.02, 0.02]\n",
       "zip: the point (7.0, 0.02) is listed twice (entries 1 and 3)"},
      {"[set]\n\"particles.count\" = 10\n[grid]\n\"particles.count\" = [50, 100]\n",
       "particles.count: both fixed in [set] and swept"},
      {"seedz = 2\n", "seedz"},
      {"[grid]\n\"run.seed\" = [1, 2]\n", "run.seed"},
      {"[grid]\n\"particles.count\" = []\n", "grid.particles.count"},
      {"[grid]\n\"particles.count\" = [100, \"many\"]\n", "particles.count"},
      {"seeds = 0\n", "seeds"},
  };
  for (const auto& [body, key] : cases) {
    try {
      const SweepSpec spec = read_sweep(write_sweep(dir, body));
      sweep_runs(spec, dir / "out");
      ADD_FAILURE() << "accepted: " << body;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << body << " -> " << e.what();
    }
  }
}

TEST(Sweep, SameResultsSeriallyAndInParallelAndAResumeRunsOnlyWhatIsMissing) {
  const auto dir = fs::temp_directory_path() / "granseg_sweep_run";
  fs::remove_all(dir);
  const auto file = write_sweep(dir, kTiny);
  const SweepSpec spec = read_sweep(file);
  EnsembleOptions serial, parallel;
  serial.workers = 1;
  parallel.workers = 2;
  serial.quiet = parallel.quiet = true;
  EXPECT_EQ(run_sweep(spec, file, dir / "serial", serial).failed, 0u);
  EXPECT_EQ(run_sweep(spec, file, dir / "parallel", parallel).failed, 0u);
  auto a = read_csv(dir / "serial" / "results.csv"), b = read_csv(dir / "parallel" / "results.csv");
  ASSERT_EQ(a.size(), 5u);  // header + 2 points x 2 seeds
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t r = 0; r < a.size(); ++r) {
    a[r].pop_back();  // wall time
    b[r].pop_back();
    EXPECT_EQ(a[r], b[r]) << "row " << r;
  }
  // As if killed after three runs: one summary missing. Only that run goes again.
  const auto kept = dir / "serial" / "runs" / "p000" / "s1" / "summary.json";
  const auto lost = dir / "serial" / "runs" / "p001" / "s2" / "summary.json";
  const auto kept_time = fs::last_write_time(kept);
  fs::remove(lost);
  EXPECT_EQ(run_sweep(spec, file, dir / "serial", serial).failed, 0u);
  EXPECT_TRUE(fs::exists(lost));
  EXPECT_EQ(fs::last_write_time(kept), kept_time);
  auto again = read_csv(dir / "serial" / "results.csv");
  for (auto& row : again) row.pop_back();
  EXPECT_EQ(again, a);
}

TEST(Sweep, PointsHoldTheSeedStatisticsOfTheirRuns) {
  const auto dir = fs::temp_directory_path() / "granseg_sweep_points";
  fs::remove_all(dir);
  const auto file = write_sweep(dir, std::string(kTiny).replace(kTiny.find("seeds = 2"), 9, "seeds = 3"));
  EnsembleOptions o;
  o.quiet = true;
  ASSERT_EQ(run_sweep(read_sweep(file), file, dir / "out", o).failed, 0u);
  const auto results = read_csv(dir / "out" / "results.csv"), points = read_csv(dir / "out" / "points.csv");
  const auto column = [](const std::vector<std::string>& header, const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  // eps_raw of each run, as results.csv has it, and the verdicts counted.
  std::map<std::string, std::vector<double>> eps_raw;
  std::map<std::string, int> verdicts;
  for (std::size_t r = 1; r < results.size(); ++r) {
    eps_raw[results[r][0]].push_back(std::stod(results[r][column(results[0], "eps_raw")]));
    ++verdicts[results[r][0] + "/" + results[r][column(results[0], "verdict")]];
  }
  ASSERT_EQ(points.size(), 3u);
  for (std::size_t r = 1; r < points.size(); ++r) {
    const auto& p = points[r];
    const auto& v = eps_raw.at(p[0]);
    ASSERT_EQ(v.size(), 3u);
    EXPECT_EQ(std::stoul(p[column(points[0], "runs")]), 3u);
    const double mean = (v[0] + v[1] + v[2]) / 3.0;
    const double var = ((v[0] - mean) * (v[0] - mean) + (v[1] - mean) * (v[1] - mean) + (v[2] - mean) * (v[2] - mean)) / 2.0;
    EXPECT_NEAR(std::stod(p[column(points[0], "eps_raw_mean")]), mean, 1e-8 * std::max(1.0, mean));
    EXPECT_NEAR(std::stod(p[column(points[0], "eps_raw_stderr")]), std::sqrt(var / 3.0), 1e-8);
    // 0.15 s runs are far too short to tell: every seed not resolved, so no eps and no tau.
    EXPECT_EQ(verdicts[p[0] + "/not resolved"], 3);
    EXPECT_EQ(p[column(points[0], "not_resolved_runs")], "3");
    EXPECT_EQ(p[column(points[0], "not_resolved_fraction")], "1");
    EXPECT_EQ(p[column(points[0], "eps_runs")], "0");
    EXPECT_EQ(p[column(points[0], "eps_mean")], "");
    EXPECT_EQ(p[column(points[0], "tau_median")], "");
  }
}

namespace {
SeedOutcome seed(SegregationVerdict v, std::optional<double> eps, std::optional<double> tau = std::nullopt,
                 bool changing = false, std::optional<double> bound = std::nullopt) {
  SeedOutcome o;
  o.verdict = v;
  o.eps = eps;
  o.eps_raw = eps.value_or(0.01);
  o.tau = tau;
  o.still_changing = changing;
  o.tau_lower_bound = bound;
  return o;
}
constexpr auto kSeg = SegregationVerdict::segregated;
constexpr auto kNot = SegregationVerdict::not_segregated;
constexpr auto kUnres = SegregationVerdict::not_resolved;
}  // namespace

// The censoring rules of analysis/seed_statistics.hpp on outcomes whose answer is counted by hand.
TEST(SeedStatistics, CountsVerdictsAndHandlesCensoredWaitingTimes) {
  // Three reached (100, 120, 300) and one censored (lower bound 200) of four segregated runs,
  // plus one not segregated and one not resolved: the median over the four with the censored
  // run above every reached one is (120 + 300) / 2; no mean, since one is censored.
  const auto a = seed_statistics({seed(kSeg, 0.3, 100.0), seed(kSeg, 0.32, 120.0), seed(kSeg, 0.34, 300.0),
                                  seed(kSeg, 0.31, std::nullopt, false, 200.0), seed(kNot, 0.0), seed(kUnres, {})});
  EXPECT_EQ(a.runs, 6u);
  EXPECT_EQ(a.segregated, 4u);
  EXPECT_EQ(a.not_segregated, 1u);
  EXPECT_EQ(a.not_resolved, 1u);
  EXPECT_EQ(a.eps_runs, 5u);  // four segregated and the not segregated one (eps 0)
  EXPECT_NEAR(*a.eps_mean, (0.3 + 0.32 + 0.34 + 0.31 + 0.0) / 5.0, 1e-12);
  EXPECT_EQ(a.tau_runs, 4u);
  EXPECT_EQ(a.tau_reached, 3u);
  ASSERT_TRUE(a.tau_median.has_value());
  EXPECT_DOUBLE_EQ(*a.tau_median, 210.0);
  EXPECT_FALSE(a.tau_lower_bound.has_value());
  EXPECT_FALSE(a.tau_mean.has_value());

  // One reached (50) of three: a lower bound, the median with the censored at their bounds
  // (a still-changing run's own tau 80, a censored run's 290): 80.
  const auto b = seed_statistics({seed(kSeg, 0.2, 50.0), seed(kSeg, 0.25, 80.0, true),
                                  seed(kSeg, 0.1, std::nullopt, true, 290.0)});
  EXPECT_EQ(b.still_changing, 2u);
  EXPECT_EQ(b.eps_runs, 1u);  // the still-changing runs are counted apart
  EXPECT_DOUBLE_EQ(*b.eps_mean, 0.2);
  EXPECT_FALSE(b.eps_stderr.has_value());
  EXPECT_DOUBLE_EQ(*b.eps_lower_bound, 0.175);
  EXPECT_FALSE(b.tau_median.has_value());
  ASSERT_TRUE(b.tau_lower_bound.has_value());
  EXPECT_DOUBLE_EQ(*b.tau_lower_bound, 80.0);

  // All reached: median, and the mean with its standard error.
  const auto c = seed_statistics({seed(kSeg, 0.3, 100.0), seed(kSeg, 0.3, 140.0)});
  EXPECT_DOUBLE_EQ(*c.tau_median, 120.0);
  EXPECT_DOUBLE_EQ(*c.tau_mean, 120.0);
  EXPECT_DOUBLE_EQ(*c.tau_stderr, 20.0);

  // Nothing resolved: counts only.
  const auto d = seed_statistics({seed(kUnres, {}), seed(kUnres, {})});
  EXPECT_EQ(d.not_resolved, 2u);
  EXPECT_FALSE(d.eps_mean.has_value());
  EXPECT_EQ(d.tau_runs, 0u);
  EXPECT_FALSE(d.tau_lower_bound.has_value());
  EXPECT_TRUE(d.eps_raw_mean.has_value());
}

TEST(Sweep, QuickTableReplacesSeedsSetAndAxisListsOnlyInQuickMode) {
  const auto file = write_sweep(fs::temp_directory_path() / "granseg_sweep_quick",
                                "seeds = 3\n[set]\n\"run.duration\" = 300.0\n[grid]\n\"particles.count\" = [800, 900, 1000]\n"
                                "\"drive.frequency\" = [7.0, 20.0]\n"
                                "[quick]\nseeds = 1\nset = { \"run.duration\" = 30.0, \"run.dt_fraction\" = 0.05 }\n"
                                "grid = { \"particles.count\" = [850] }\n");
  const SweepSpec full = read_sweep(file);
  EXPECT_EQ(full.points.size(), 6u);
  EXPECT_EQ(full.seeds.size(), 3u);
  const SweepSpec quick = read_sweep(file, SweepMode::kQuick);
  ASSERT_EQ(quick.points.size(), 2u);  // the frequency axis stays, the count axis is replaced
  EXPECT_EQ(quick.seeds, (std::vector<std::int64_t>{1}));
  const auto runs = sweep_runs(quick, fs::temp_directory_path() / "granseg_sweep_quick" / "out");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].config.particles.count, 850);
  EXPECT_EQ(runs[0].config.run.duration, 30.0);
  EXPECT_EQ(runs[0].config.run.dt_fraction, 0.05);
  EXPECT_EQ(runs[1].config.drive.frequency, 20.0);
  EXPECT_EQ(sweep_runs(full, fs::temp_directory_path() / "granseg_sweep_quick" / "out")[0].config.run.duration, 300.0);
}

TEST(Sweep, QuickTableMayOnlyChangeKeysTheSweepHas) {
  const fs::path dir = fs::temp_directory_path() / "granseg_sweep_quick_bad";
  const std::string head = "[grid]\n\"particles.count\" = [800]\n";
  for (const auto& [body, key] :
       std::vector<std::pair<std::string, std::string>>{{"[quick]\ngrid = { \"drive.frequency\" = [7.0] }\n", "quick.grid.drive.frequency"},
                                                        {"[quick]\nzip = { \"window.center\" = [0.01] }\n", "quick.zip"},
                                                        {"[quick]\nduration = 3.0\n", "quick.duration"}}) {
    const auto file = write_sweep(dir, head + body);
    try {
      read_sweep(file, SweepMode::kQuick);
      ADD_FAILURE() << "accepted: " << body;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), key) << body;
    }
  }
}

// Every shipped study is a valid sweep in both modes: its file parses and every run's config
// loads and passes the checks (particles fit the cell, dt below t_c/5, ...).
TEST(Sweep, EveryShippedStudyLoadsInBothModes) {
  std::size_t studies = 0;
  // studies/ and studies/calibration/ (the calibration sweeps, which reproduce does not run).
  for (const auto& e : fs::recursive_directory_iterator(fs::path(GRANSEG_TEST_SOURCE_DIR) / "studies")) {
    // cost_model.toml is reproduce --plan's cost model, not a study.
    if (e.path().extension() != ".toml" || e.path().filename() == "cost_model.toml") continue;
    ++studies;
    for (const SweepMode mode : {SweepMode::kFull, SweepMode::kQuick}) {
      SCOPED_TRACE(e.path().string() + (mode == SweepMode::kQuick ? " (quick)" : " (full)"));
      const SweepSpec spec = read_sweep(e.path(), mode);
      const auto runs = sweep_runs(spec, fs::temp_directory_path() / "granseg_studies_check");
      EXPECT_FALSE(runs.empty());
      for (const auto& r : runs) EXPECT_NO_THROW(resolve_config(r.config));
    }
  }
  EXPECT_GE(studies, 11u);
}

// A flux table per choice: a sweep over particles.count x contact.wall.restitution writes one
// F(N) table per restitution (DIR/flux/g000, g001, listed in index.csv), each the same as the
// table of a sweep over particles.count alone at that restitution (DIR/flux.csv). Without
// particles.count among the swept keys, flux_table is refused when the file is read.
TEST(Sweep, FluxTablesPerChoiceOfTheOtherSweptKeys) {
  const fs::path dir = fs::temp_directory_path() / "granseg_sweep_flux_groups";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string head = std::string("base = \"") + GRANSEG_TEST_SOURCE_DIR + "/scenarios/single_cell.toml\"\n" +
                           "seeds = 1\n[set]\n\"run.duration\" = 1.0\n\"run.snapshot_interval\" = 0.0\n"
                           "\"run.progress_interval\" = 0.0\n[analysis]\nflux_table = true\n"
                           "model_window = \"x20mm\"\nmodel_totals = [60, 500]\n";
  std::ofstream(dir / "both.toml") << head << "[grid]\n\"particles.count\" = [40, 60, 80]\n"
                                   << "\"contact.wall.restitution\" = [0.5, 0.9]\n";
  // The same runs at restitution 0.9 only (the key in [set], before [analysis]).
  std::ofstream(dir / "one.toml") << std::string("base = \"") + GRANSEG_TEST_SOURCE_DIR + "/scenarios/single_cell.toml\"\n"
                                  << "seeds = 1\n[set]\n\"run.duration\" = 1.0\n\"run.snapshot_interval\" = 0.0\n"
                                  << "\"run.progress_interval\" = 0.0\n\"contact.wall.restitution\" = 0.9\n"
                                  << "[analysis]\nflux_table = true\nmodel_window = \"x20mm\"\n[grid]\n\"particles.count\" = [40, 60, 80]\n";
  EnsembleOptions o;
  o.quiet = true;
  ASSERT_EQ(run_sweep(read_sweep(dir / "both.toml"), dir / "both.toml", dir / "both", o).failed, 0u);
  ASSERT_EQ(run_sweep(read_sweep(dir / "one.toml"), dir / "one.toml", dir / "one", o).failed, 0u);
  const auto index = read_csv(dir / "both" / "flux" / "index.csv");
  ASSERT_EQ(index.size(), 3u);
  EXPECT_EQ(index[0], (std::vector<std::string>{"group", "contact.wall.restitution"}));
  EXPECT_EQ(index[1], (std::vector<std::string>{"g000", "0.5"}));
  EXPECT_EQ(index[2], (std::vector<std::string>{"g001", "0.9"}));
  EXPECT_FALSE(fs::exists(dir / "both" / "flux.csv"));
  ASSERT_TRUE(fs::exists(dir / "one" / "flux.csv"));
  const auto read = [](const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  EXPECT_EQ(read(dir / "both" / "flux" / "g001" / "flux.csv"), read(dir / "one" / "flux.csv"));
  EXPECT_NE(read(dir / "both" / "flux" / "g000" / "flux.csv"), read(dir / "one" / "flux.csv"));
  EXPECT_EQ(read_csv(dir / "both" / "flux" / "g000" / "flux.csv").size(),
            read_csv(dir / "one" / "flux.csv").size());
  // critical.csv: per choice, N_c = 2 x the first maximum of the x20mm table read back and
  // smoothed (makima); a total beyond the table (500 > 80, the largest count) has empty fields.
  const auto critical = read_csv(dir / "both" / "flux" / "critical.csv");
  ASSERT_EQ(critical.size(), 3u);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(critical[0].begin(), critical[0].end(), name);
    EXPECT_NE(it, critical[0].end()) << name;
    return static_cast<std::size_t>(it - critical[0].begin());
  };
  for (std::size_t g = 0; g < 2; ++g) {
    const auto& row = critical[g + 1];
    ASSERT_EQ(row.size(), critical[0].size());
    EXPECT_EQ(row[column("window")], "x20mm");
    // Every count of the choice finished, one seed each: 3 of 3 counts, 3 of 3 runs.
    EXPECT_EQ(row[column("counts_finished")], "3");
    EXPECT_EQ(row[column("counts_planned")], "3");
    EXPECT_EQ(row[column("runs_finished")], "3");
    EXPECT_EQ(row[column("runs_planned")], "3");
    const FluxFunction f(read_flux_csv(dir / "both" / "flux" / row[0] / "flux.csv").of("x20mm"), FluxSmoothing::makima);
    // N_c only where the table shows F rising to its first maximum and falling after it: a
    // count on each side whose rate plus its error lies below the maximum.
    const auto first = f.first_maximum();
    const auto table = read_flux_csv(dir / "both" / "flux" / row[0] / "flux.csv").of("x20mm");
    const auto below = [&](bool before) {
      return std::any_of(table.begin(), table.end(), [&](const FluxPoint& p) {
        return (before ? p.n < first->n : p.n > first->n) && p.rate + p.rate_stderr < first->rate;
      });
    };
    if (first && below(true) && below(false)) {
      EXPECT_EQ(row[column("maximum_within_table")], "1");
      EXPECT_NEAR(std::stod(row[column("critical_total_N")]), 2.0 * first->n, 1e-4 * first->n);
    } else {
      EXPECT_EQ(row[column("maximum_within_table")], first ? "0" : "");
      EXPECT_EQ(row[column("critical_total_N")], "");
    }
    EXPECT_EQ(row[column("bootstrap_replicates")], "200");
    EXPECT_EQ(row[column("stable_eps_N500")], "");
    EXPECT_NE(row[column("stable_eps_N60")], "");
  }

  std::ofstream(dir / "bad.toml") << std::string("base = \"") + GRANSEG_TEST_SOURCE_DIR + "/scenarios/single_cell.toml\"\n"
                                  << "[analysis]\nflux_table = true\n[grid]\n\"drive.frequency\" = [7.0, 9.0]\n";
  try {
    read_sweep(dir / "bad.toml");
    ADD_FAILURE() << "a flux table without particles.count was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "analysis.flux_table");
  }
}
