// run.until_steady: a double-cell run that ends once its segregation analysis shows the
// plateau (resolved as not segregated, or segregated and not still changing), or at
// run.max_duration; its summary says why and describes the interval it used; the config keys
// are refused where they make no sense. Small soft cells (k = 1e3 N/m, L = 40 mm, f = 30 Hz)
// decide within a few simulated seconds.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "config/config.hpp"
#include "run/run.hpp"
#include "scenario/scenario.hpp"

using namespace granseg;
namespace fs = std::filesystem;

namespace {

const std::string kDoubleCell = std::string(GRANSEG_TEST_SOURCE_DIR) + "/scenarios/sj10.toml";

// The small fast cell; each case adds its window, drive and durations.
std::vector<std::string> small_cell(std::vector<std::string> extra) {
  std::vector<std::string> o{"particles.count=100",       "cell.length=0.04",          "drive.frequency=30",
                             "drive.amplitude=3e-3",      "contact.particle.stiffness=1e3", "contact.wall.stiffness=1e3",
                             "run.dt_fraction=0.2",       "run.snapshot_interval=0",   "run.progress_interval=0",
                             "run.until_steady=true"};
  o.insert(o.end(), extra.begin(), extra.end());
  return o;
}

nlohmann::json run(const std::string& name, const std::vector<std::string>& overrides) {
  const fs::path dir = fs::temp_directory_path() / ("granseg_until_steady_" + name);
  fs::remove_all(dir);
  return run_to_directory(load_config(kDoubleCell, overrides), dir);
}

std::string last_line(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// What every adaptive run's summary must say, whatever the reason it stopped.
void expect_consistent(const nlohmann::json& s, double min, double max, const fs::path& dir) {
  const auto& stop = s["stop"];
  const double end = s["simulated_time"].get<double>();
  const double dt = s["dt"].get<double>();
  EXPECT_EQ(stop["time"].get<double>(), end);
  EXPECT_LE(end, max + dt);
  // The checks: the first at min_duration (rounded up to a row), then 10 % of the time so far
  // (to whole rows), none at or after the end unless it stopped there.
  const auto& checks = stop["checks"];
  ASSERT_FALSE(checks.empty());
  EXPECT_NEAR(checks[0]["time"].get<double>(), min, 0.05);
  for (std::size_t k = 1; k < checks.size(); ++k) {
    const double before = checks[k - 1]["time"].get<double>(), t = checks[k]["time"].get<double>();
    EXPECT_NEAR(t - before, std::max(0.1 * before, 0.01), 0.026) << "check " << k;
  }
  EXPECT_LE(checks.back()["time"].get<double>(), end);
  // The steady interval is the second half of the run made.
  EXPECT_EQ(s["steady_interval"]["end"].get<double>(), end);
  EXPECT_NEAR(s["steady_interval"]["start"].get<double>(), 0.5 * end, 1e-3 * max);
  EXPECT_GT(s["profile"]["samples"].get<int>(), 0);
  // The time series ends at the stop, and the segregation block is that of the whole series.
  const std::string last = last_line(dir / "timeseries.csv");
  EXPECT_NEAR(std::stod(last.substr(0, last.find(','))), end, 1e-9);
  EXPECT_NEAR(s["segregation"]["steady_start"].get<double>(), 0.75 * end, 0.051);  // to a row (0.05 s)
}

}  // namespace

TEST(UntilSteady, AnEvenCellStopsOnceResolvedAsNotSegregated) {
  // A wide window between two driven compartments: exchange is fast, the test resolves early.
  const auto s = run("even", small_cell({"window.width=0.03", "run.min_duration=2", "run.max_duration=20"}));
  EXPECT_EQ(s["stop"]["reason"], "resolved_not_segregated");
  EXPECT_LT(s["simulated_time"].get<double>(), 10.0);
  EXPECT_EQ(s["segregation"]["verdict"], "not segregated");
  EXPECT_EQ(s["stop"]["checks"].back()["verdict"], "not segregated");
  // Every earlier check was undecided, or the run would have stopped there.
  for (std::size_t k = 0; k + 1 < s["stop"]["checks"].size(); ++k)
    EXPECT_EQ(s["stop"]["checks"][k]["verdict"], "not resolved");
  expect_consistent(s, 2.0, 20.0, fs::temp_directory_path() / "granseg_until_steady_even");
}

TEST(UntilSteady, ASegregatingCellStopsAtItsPlateau) {
  // Compartment 2's piston is static: particles that cross into it cool and stay.
  const auto s = run("segregated", small_cell({"particles.count=150", "pistons.right_2.amplitude=0",
                                               "run.min_duration=3", "run.max_duration=12"}));
  EXPECT_EQ(s["stop"]["reason"], "plateau_segregated");
  EXPECT_LT(s["simulated_time"].get<double>(), 12.0);
  EXPECT_EQ(s["segregation"]["verdict"], "segregated");
  EXPECT_FALSE(s["segregation"]["still_changing"].get<bool>());
  EXPECT_LT(s["segregation"]["eps1_mean"].get<double>(), 0.0);  // into the undriven compartment 2
  expect_consistent(s, 3.0, 12.0, fs::temp_directory_path() / "granseg_until_steady_segregated");
}

TEST(UntilSteady, AnUndecidedRunGoesOnToItsMaximum) {
  const auto s = run("undecided", small_cell({"pistons.right_2.amplitude=0", "window.width=0.03", "run.min_duration=2",
                                              "run.max_duration=4"}));
  EXPECT_EQ(s["stop"]["reason"], "max_duration");
  EXPECT_NEAR(s["simulated_time"].get<double>(), 4.0, s["dt"].get<double>());
  for (const auto& c : s["stop"]["checks"]) EXPECT_EQ(c["verdict"], "not resolved");
  expect_consistent(s, 2.0, 4.0, fs::temp_directory_path() / "granseg_until_steady_undecided");
}

TEST(UntilSteady, AFixedRunSaysSoAndKeepsItsSteadyInterval) {
  const fs::path dir = fs::temp_directory_path() / "granseg_until_steady_fixed";
  fs::remove_all(dir);
  const auto s = run_to_directory(
      load_config(kDoubleCell, {"particles.count=60", "run.duration=0.2", "run.snapshot_interval=0",
                                "run.progress_interval=0"}),
      dir);
  EXPECT_EQ(s["stop"]["reason"], "fixed_duration");
  EXPECT_FALSE(s["stop"].contains("checks"));
  EXPECT_EQ(s["steady_interval"]["start"].get<double>(), 0.1);
  EXPECT_EQ(s["steady_interval"]["end"].get<double>(), 0.2);
}

namespace {
std::string refusal(const std::vector<std::string>& overrides, const std::string& base = kDoubleCell) {
  try {
    resolve_config(load_config(base, overrides));
  } catch (const ConfigError& e) {
    return std::string(e.key()) + " | " + e.message();
  }
  return "";
}
}  // namespace

TEST(UntilSteady, MeaninglessOrIncompleteSettingsAreRefusedNamingTheKey) {
  const std::string single = std::string(GRANSEG_TEST_SOURCE_DIR) + "/scenarios/single_cell.toml";
  const auto refused = [](const std::string& r, const std::string& key, const std::string& words) {
    EXPECT_EQ(r.substr(0, r.find(" | ")), key) << r;
    EXPECT_NE(r.find(words), std::string::npos) << r;
  };
  refused(refusal({"run.until_steady=true", "run.min_duration=10", "run.max_duration=20"}, single), "run.until_steady",
          "only the double cell");
  refused(refusal({"run.until_steady=true", "run.max_duration=20"}), "run.min_duration", "needs it");
  refused(refusal({"run.until_steady=true", "run.min_duration=10"}), "run.max_duration", "needs it");
  refused(refusal({"run.until_steady=true", "run.min_duration=30", "run.max_duration=20"}), "run.min_duration",
          "beyond run.max_duration = 20");
  refused(refusal({"run.max_duration=20"}), "run.max_duration", "only with run.until_steady");
  refused(refusal({"run.min_duration=20"}), "run.min_duration", "only with run.until_steady");
  refused(refusal({"run.until_steady=true", "run.min_duration=10", "run.max_duration=20", "measure.steady_start=5"}),
          "measure.steady_start", "second half of the run made");
  refused(refusal({"run.until_steady=1"}), "run.until_steady", "expected true or false");
  refused(refusal({"run.until_steady=true", "run.min_duration=-1", "run.max_duration=20"}), "run.min_duration", "> 0");
}

TEST(UntilSteady, TheResolvedConfigRecordsTheMaximumAsDerivedAndRerunsTheSame) {
  const Config a =
      resolve_config(load_config(kDoubleCell, {"run.until_steady=true", "run.min_duration=100", "run.max_duration=600"}));
  EXPECT_EQ(a.run.duration, 600.0);
  EXPECT_FALSE(a.measure.steady_start.has_value());  // known only at the end
  const std::string text = config_to_string(a);
  EXPECT_NE(text.find("until_steady = true"), std::string::npos) << text;
  const auto derived = text.find("[derived.run]");
  ASSERT_NE(derived, std::string::npos) << text;
  EXPECT_NE(text.find("duration = 600", derived), std::string::npos) << text;
  EXPECT_EQ(config_to_string(resolve_config(load_config_string(text))), text);
}
