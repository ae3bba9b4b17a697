// Ensembles: runs spread over workers give the same outputs as the same runs one after another,
// and a finished run is reused, not rerun.
#include <gtest/gtest.h>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "config/config.hpp"
#include "analysis/segregation.hpp"
#include "ensemble/ensemble.hpp"
#include "run/stop_signal.hpp"

using namespace granseg;

namespace {
std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<EnsembleRun> tiny_runs(const std::filesystem::path& root) {
  std::vector<EnsembleRun> runs;
  for (int seed : {1, 2, 3}) {
    Config c = load_config(std::string(GRANSEG_TEST_SOURCE_DIR) + "/scenarios/single_cell.toml",
                           {"particles.count=" + std::to_string(40 * seed), "run.duration=0.02", "run.seed=" + std::to_string(seed)});
    runs.push_back({"seed" + std::to_string(seed), c, root / ("seed" + std::to_string(seed))});
  }
  return runs;
}
// One SJ-10 double-cell run in root/cell (root cleared first), with these overrides and no
// snapshots or progress lines.
std::vector<EnsembleRun> small_double_cell(const std::filesystem::path& root, std::vector<std::string> overrides) {
  std::filesystem::remove_all(root);
  overrides.insert(overrides.end(), {"run.snapshot_interval=0", "run.progress_interval=0"});
  return {{"cell", load_config(std::string(GRANSEG_TEST_SOURCE_DIR) + "/scenarios/sj10.toml", overrides), root / "cell"}};
}

EnsembleOptions quiet() {
  EnsembleOptions o;
  o.quiet = true;
  return o;
}
}  // namespace

TEST(Ensemble, ParallelRunsMatchSerialRunsAndFinishedRunsAreReused) {
  const auto root = std::filesystem::temp_directory_path() / "granseg_ensemble";
  std::filesystem::remove_all(root);
  EnsembleOptions serial, parallel;
  serial.workers = 1;
  parallel.workers = 2;
  serial.quiet = parallel.quiet = true;
  const auto a = run_ensemble(tiny_runs(root / "serial"), serial);
  const auto b = run_ensemble(tiny_runs(root / "parallel"), parallel);
  ASSERT_EQ(a.size(), 3u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(a[i].error.empty()) << a[i].error;
    ASSERT_TRUE(b[i].error.empty()) << b[i].error;
    EXPECT_FALSE(a[i].reused);
    const std::string name = "seed" + std::to_string(i + 1);
    EXPECT_EQ(read(root / "serial" / name / "final_state.csv"), read(root / "parallel" / name / "final_state.csv"));
    EXPECT_EQ(a[i].summary["N"], b[i].summary["N"]);  // outcomes come back in input order
    EXPECT_EQ(a[i].summary["N"].get<int>(), 40 * static_cast<int>(i + 1));
  }
  // Again: everything is reused; a changed config is not.
  const auto again = run_ensemble(tiny_runs(root / "serial"), serial);
  for (const auto& o : again) EXPECT_TRUE(o.reused);
  auto changed = tiny_runs(root / "serial");
  changed[1].config.run.duration = 0.03;
  const auto rerun = run_ensemble(changed, serial);
  EXPECT_TRUE(rerun[0].reused);
  EXPECT_FALSE(rerun[1].reused);
  EXPECT_TRUE(rerun[2].reused);
}

TEST(Ensemble, AFailingRunIsReportedAndTheOthersStillRun) {
  const auto root = std::filesystem::temp_directory_path() / "granseg_ensemble_fail";
  std::filesystem::remove_all(root);
  auto runs = tiny_runs(root);
  runs[0].config.particles.count = 10000000;  // does not fit the box: a config error at resolve time
  EnsembleOptions o;
  o.quiet = true;
  const auto out = run_ensemble(runs, o);
  EXPECT_FALSE(out[0].error.empty());
  EXPECT_NE(out[0].error.find("particles.count"), std::string::npos) << out[0].error;
  EXPECT_TRUE(out[1].error.empty());
  EXPECT_TRUE(out[2].error.empty());
}

TEST(Ensemble, ARunWithAnUnusableCheckpointStartsAgain) {
  const auto root = std::filesystem::temp_directory_path() / "granseg_ensemble_badckpt";
  std::filesystem::remove_all(root);
  EnsembleOptions o;
  o.quiet = true;
  o.workers = 1;
  auto runs = tiny_runs(root);
  runs.resize(1);
  ASSERT_TRUE(run_ensemble(runs, o)[0].error.empty());
  const std::string reference = read(root / "seed1" / "final_state.csv");
  // As if killed: no summary, and a checkpoint that is damaged.
  std::filesystem::remove(root / "seed1" / "summary.json");
  std::ofstream(root / "seed1" / "checkpoint.bin", std::ios::binary) << "GRANSEG-CHECKPOINT 2\ngarbage";
  const auto again = run_ensemble(runs, o);
  EXPECT_TRUE(again[0].error.empty()) << again[0].error;
  EXPECT_FALSE(again[0].reused);
  EXPECT_EQ(read(root / "seed1" / "final_state.csv"), reference);
}

// A Ctrl-C during an ensemble (a flux scan, a sweep) stops its runs with a checkpoint: they
// are "interrupted, resumable", not FAILED.
TEST(Ensemble, RunsStoppedByASignalAreInterruptedAndResumableNotFailed) {
  const auto root = std::filesystem::temp_directory_path() / "granseg_ensemble_interrupted";
  std::filesystem::remove_all(root);
  const Config c = load_config(std::string(GRANSEG_TEST_SOURCE_DIR) + "/scenarios/single_cell.toml",
                               {"particles.count=200", "run.duration=30", "run.checkpoint_interval=0"});
  const std::vector<EnsembleRun> runs{{"first", c, root / "first"}, {"second", c, root / "second"}};
  EnsembleOptions o;
  o.workers = 1;
  o.quiet = true;
  install_stop_handlers();
  std::thread ctrl_c([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::raise(SIGINT);
  });
  const auto out = run_ensemble(runs, o);
  ctrl_c.join();
  clear_stop_request();
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[0].interrupted);  // in flight: stopped with a checkpoint
  EXPECT_NE(out[0].error.find("interrupted, resumable"), std::string::npos) << out[0].error;
  EXPECT_TRUE(std::filesystem::exists(root / "first" / "checkpoint.bin"));
  EXPECT_TRUE(out[1].interrupted);  // never started
  EXPECT_EQ(out[1].error.find("FAILED"), std::string::npos) << out[1].error;
}

// A double-cell run finished under earlier segregation rules (no "rules", or another version,
// in its summary's segregation block) is analysed again from its timeseries.csv when reused.
// The run's own series is replaced by a synthetic one of N = 2800 whose verdict the block does
// not hold: eps_1 rising to -0.39 with a slow wobble and 12000 crossings, which the current
// rules call segregated (far from even: the bound 5 sqrt(12000) / 2800 = 0.196). The block
// becomes what analyze_segregation gives on the same arrays, on disk too, and is left alone
// by the next reuse.
TEST(Ensemble, AReusedRunFinishedUnderOlderSegregationRulesIsAnalysedAgain) {
  const auto root = std::filesystem::temp_directory_path() / "granseg_ensemble_rules";
  const auto runs = small_double_cell(root, {"particles.count=60", "run.duration=0.2", "run.output_interval=0.01"});
  const EnsembleOptions o = quiet();
  const auto first = run_ensemble(runs, o);
  ASSERT_TRUE(first[0].error.empty()) << first[0].error;
  EXPECT_EQ(first[0].summary.at("segregation").at("rules").get<int>(), kSegregationRulesVersion);

  std::vector<double> t, eps1;
  std::string csv = "t,N_1,N_2,eps_1,crossings_12,crossings_21\n";
  for (int k = 0; k <= 6000; ++k) {
    const double tk = 0.1 * k;
    const double n1 = std::round(1400.0 - 0.39 * 2800.0 * 0.5 * (1.0 + std::tanh((tk - 150.0) / 30.0)) +
                                 20.0 * std::sin(tk / 40.0));
    t.push_back(std::stod(fmt::format("{:.10g}", tk)));
    eps1.push_back(eps1_of(n1, 2800.0));
    csv += fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{},{}\n", tk, n1, 2800.0 - n1, eps1.back(), k, k);
  }
  {
    std::ofstream(root / "cell" / "timeseries.csv") << csv;
    nlohmann::json stale = first[0].summary;
    stale["segregation"] = {{"verdict", "not resolved"}, {"eps_raw", -1.0}};  // rules absent: version 1
    std::ofstream(root / "cell" / "summary.json") << stale.dump(2) << "\n";
  }
  SegregationSettings settings = segregation_settings_for(2800.0);
  settings.crossings = 12000.0;
  const SegregationResult expected = analyze_segregation(t, eps1, settings);
  ASSERT_EQ(expected.verdict, SegregationVerdict::segregated) << expected.reason;
  ASSERT_EQ(expected.test, SegregationTest::far_from_even);

  const auto again = run_ensemble(runs, o);
  ASSERT_TRUE(again[0].reused);
  const nlohmann::json fresh = again[0].summary.at("segregation");
  EXPECT_EQ(fresh.at("reanalyzed_from"), "timeseries.csv");
  nlohmann::json want = segregation_json(expected);
  want["reanalyzed_from"] = "timeseries.csv";
  want["reanalyzed_times"] = "as written";  // 0.1 k is no multiple of the run's dt: not snapped
  EXPECT_EQ(fresh, want);
  const std::string on_disk = read(root / "cell" / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(on_disk).at("segregation"), fresh);

  const auto third = run_ensemble(runs, o);
  ASSERT_TRUE(third[0].reused);
  EXPECT_EQ(read(root / "cell" / "summary.json"), on_disk);  // current rules: not rewritten

  // A series that cannot be read keeps the old block, marked, and the run is still reused.
  {
    std::ofstream(root / "cell" / "timeseries.csv") << "t,N_1\n0,1\n";
    nlohmann::json stale = first[0].summary;
    stale["segregation"] = {{"verdict", "not resolved"}};
    std::ofstream(root / "cell" / "summary.json") << stale.dump(2) << "\n";
  }
  const auto broken = run_ensemble(runs, o);
  ASSERT_TRUE(broken[0].reused) << broken[0].error;
  EXPECT_EQ(broken[0].summary.at("segregation").at("verdict"), "not resolved");
  EXPECT_NE(broken[0].summary.at("segregation").at("refresh_error").get<std::string>().find("no column"),
            std::string::npos);
}

// A real run analysed again from its timeseries.csv gives the block the run itself wrote, bit
// for bit: the re-analysis snaps the file's 10-digit times back to the run's step times.
// (Without the snap the times differ in their last digits, and so do the block's estimates.)
TEST(Ensemble, AReanalysedRealRunGivesItsOwnSegregationBlockExactly) {
  const auto root = std::filesystem::temp_directory_path() / "granseg_ensemble_reanalysis";
  const auto runs =
      small_double_cell(root, {"particles.count=200", "run.duration=0.3", "run.output_interval=0.0013"});
  const EnsembleOptions o = quiet();
  const auto first = run_ensemble(runs, o);
  ASSERT_TRUE(first[0].error.empty()) << first[0].error;
  const nlohmann::json in_run = first[0].summary.at("segregation");
  ASSERT_EQ(in_run.at("rules").get<int>(), kSegregationRulesVersion);
  {
    nlohmann::json stale = first[0].summary;
    stale["segregation"]["rules"] = kSegregationRulesVersion - 1;
    std::ofstream(root / "cell" / "summary.json") << stale.dump(2) << "\n";
  }
  const auto again = run_ensemble(runs, o);
  ASSERT_TRUE(again[0].reused);
  nlohmann::json fresh = again[0].summary.at("segregation");
  EXPECT_EQ(fresh.at("reanalyzed_from"), "timeseries.csv");
  EXPECT_EQ(fresh.at("reanalyzed_times"), "step times");
  fresh.erase("reanalyzed_from");
  fresh.erase("reanalyzed_times");
  EXPECT_EQ(fresh, in_run);
}
