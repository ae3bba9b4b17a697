// granseg reproduce --plan: the predicted cost of a small studies directory, checked against
// the arithmetic done by hand (N x duration / dt x ns per particle-step, per regime), the
// finished runs counted as done, and the longest-first wall time on K cores.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "config/config.hpp"
#include "run/run.hpp"
#include "core/constants.hpp"
#include "ensemble/ensemble.hpp"
#include "scenario/scenario.hpp"
#include "sweep/plan.hpp"
#include "sweep/sweep.hpp"

#include <nlohmann/json.hpp>

using namespace granseg;
namespace fs = std::filesystem;

namespace {
const std::string kSource = GRANSEG_TEST_SOURCE_DIR;

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

// A cost model with round figures.
fs::path cost_model(const fs::path& dir) {
  write(dir / "cost_model.toml",
        "[single_zero_g]\nns_per_particle_step = 2.0\nmeasured = \"by hand\"\n"
        "[double_zero_g]\nns_per_particle_step = 4.0\nmeasured = \"by hand\"\n"
        "[gravity_bed]\nns_per_particle_step = 100.0\nmeasured = \"by hand\"\n"
        "[gravity_fluidized]\nns_per_particle_step = 10.0\nmeasured = \"by hand\"\n");
  return dir / "cost_model.toml";
}
}  // namespace

TEST(Plan, LongestFirstMakespanIsTheEnsemblesSchedule) {
  // 5 and 4 start; the 3s go to whichever core is free first: 4+3, 5+3, 7+3.
  EXPECT_DOUBLE_EQ(longest_first_makespan({3, 5, 3, 4, 3}, 2), 10.0);
  EXPECT_DOUBLE_EQ(longest_first_makespan({3, 5, 3, 4, 3}, 1), 18.0);
  EXPECT_DOUBLE_EQ(longest_first_makespan({3, 5, 3, 4, 3}, 8), 5.0);
  EXPECT_DOUBLE_EQ(longest_first_makespan({}, 2), 0.0);
}

TEST(Plan, CostsEachRunByItsRegimeAtItsLongestDurationAndCountsFinishedRunsAsDone) {
  const fs::path dir = fs::temp_directory_path() / "granseg_plan_test";
  fs::remove_all(dir);
  fs::create_directories(dir / "studies");
  write(dir / "studies" / "a_single.toml", "base = \"" + kSource + "/scenarios/single_cell.toml\"\nseeds = 2\n"
                                           "[set]\n\"run.duration\" = 0.01\n\"run.progress_interval\" = 5\n"
                                           "[grid]\n\"particles.count\" = [100, 300]\n");
  write(dir / "studies" / "b_double.toml", "base = \"" + kSource + "/scenarios/sj10.toml\"\nseeds = 1\n"
                                           "[set]\n\"run.until_steady\" = true\n\"run.min_duration\" = 50.0\n"
                                           "\"run.max_duration\" = 200.0\n[grid]\n\"particles.count\" = [1000]\n");
  write(dir / "studies" / "c_gravity.toml", "base = \"" + kSource + "/scenarios/sj10.toml\"\nseeds = 1\n"
                                            "[set]\n\"run.duration\" = 10.0\n\"gravity.vector\" = [9.81, 0, 0]\n"
                                            "[grid]\n\"particles.count\" = [500]\n");
  const CostModel model = read_cost_model(cost_model(dir));
  std::vector<PlannedStudyRuns> studies;
  for (const char* name : {"a_single", "b_double", "c_gravity"}) {
    const SweepSpec spec = read_sweep(dir / "studies" / (std::string(name) + ".toml"));
    studies.push_back({name, sweep_runs(spec, dir / "out" / name)});
  }
  // One run finished: N = 100, seed 1 of the first study, run as reproduce runs it (by the
  // ensemble, which records run.progress_interval = 0 in its config.toml: the plan counted no
  // such run as done before it compared the ensemble's config).
  ASSERT_EQ(studies[0].runs.size(), 4u);
  ASSERT_NE(studies[0].runs[0].config.run.progress_interval, 0.0);
  EnsembleOptions quiet;
  quiet.quiet = true;
  ASSERT_TRUE(run_ensemble({studies[0].runs[0]}, quiet).at(0).error.empty());

  // The same materials everywhere, so one dt.
  const double dt = *resolve_config(studies[0].runs[0].config).run.dt;
  ASSERT_EQ(dt, *resolve_config(studies[1].runs[0].config).run.dt);
  const double hour = 3600.0;
  const double single_run_100 = 100 * 0.01 / dt * 2e-9, single_run_300 = 300 * 0.01 / dt * 2e-9;
  const double double_run = 1000 * 200.0 / dt * 4e-9;  // at run.max_duration
  const double gravity_run = 500 * 10.0 / dt * 100e-9;

  const ReproductionPlan plan = plan_reproduction(studies, model, 2);
  ASSERT_EQ(plan.studies.size(), 3u);
  const StudyPlan& a = plan.studies[0];
  EXPECT_EQ(a.runs, 4u);
  EXPECT_EQ(a.done, 1u);
  EXPECT_EQ(a.regimes.at("single_zero_g"), 4u);
  EXPECT_NEAR(a.core_hours_all, (2 * single_run_100 + 2 * single_run_300) / hour, 1e-12);
  EXPECT_NEAR(a.core_hours_left, (single_run_100 + 2 * single_run_300) / hour, 1e-12);
  const StudyPlan& b = plan.studies[1];
  EXPECT_EQ(b.adaptive, 1u);
  EXPECT_EQ(b.regimes.at("double_zero_g"), 1u);
  EXPECT_NEAR(b.core_hours_left, double_run / hour, 1e-9);
  EXPECT_NEAR(b.particle_steps_left, 1000 * 200.0 / dt, 1.0);
  EXPECT_EQ(plan.studies[2].regimes.at("gravity_bed"), 1u);
  EXPECT_NEAR(plan.studies[2].core_hours_left, gravity_run / hour, 1e-9);
  EXPECT_EQ(plan.runs, 6u);
  EXPECT_EQ(plan.done, 1u);
  EXPECT_NEAR(plan.core_hours_left, (single_run_100 + 2 * single_run_300 + double_run + gravity_run) / hour, 1e-9);
  // Two cores: the double-cell run (the longest) on one, everything else on the other.
  ASSERT_GT(double_run, gravity_run + single_run_100 + 2 * single_run_300);
  EXPECT_NEAR(plan.wall_hours_left, double_run / hour, 1e-9);
  EXPECT_NEAR(plan_reproduction(studies, model, 1).wall_hours_left, plan.core_hours_left, 1e-9);
  // Without the output directory's runs every run is left.
  EXPECT_EQ(plan_reproduction(studies, model, 2, false).done, 0u);

  const std::string text = plan_text(plan, model);
  EXPECT_NE(text.find("| b_double | 1 | 0 | 1 |"), std::string::npos) << text;
  EXPECT_NE(text.find("costed at their run.max_duration"), std::string::npos) << text;
  EXPECT_NE(text.find("gravity_bed: 100 ns (by hand)"), std::string::npos) << text;
}

// With gravity the regime follows the piston's peak acceleration against |g|: below 2 |g| the
// bed rests on the piston, from 2 |g| on it is thrown off into a gas (kFluidizedGamma).
// The expected cost of an adaptive run left: its maximum's cost times the fraction of their
// maxima that the finished adaptive runs used, its study's own, else its regime's.
TEST(Plan, ExpectsAdaptiveRunsLeftToUseTheFractionOfTheirMaximumThatFinishedOnesUsed) {
  const fs::path dir = fs::temp_directory_path() / "granseg_plan_expected";
  fs::remove_all(dir);
  fs::create_directories(dir / "studies");
  const std::string adaptive = "base = \"" + kSource + "/scenarios/sj10.toml\"\n"
                               "[set]\n\"run.until_steady\" = true\n\"run.snapshot_interval\" = 0.0\n"
                               "\"run.progress_interval\" = 0.0\n";
  write(dir / "studies" / "d_done.toml", "seeds = 2\n" + adaptive +
                                             "\"run.min_duration\" = 0.01\n\"run.max_duration\" = 0.02\n"
                                             "[grid]\n\"particles.count\" = [60]\n");
  write(dir / "studies" / "e_other.toml", "seeds = 1\n" + adaptive +
                                              "\"run.min_duration\" = 50.0\n\"run.max_duration\" = 200.0\n"
                                              "[grid]\n\"particles.count\" = [1000]\n");
  const CostModel model = read_cost_model(cost_model(dir));
  std::vector<PlannedStudyRuns> studies;
  for (const char* name : {"d_done", "e_other"}) {
    const SweepSpec spec = read_sweep(dir / "studies" / (std::string(name) + ".toml"));
    studies.push_back({name, sweep_runs(spec, dir / "out" / name)});
  }
  ASSERT_EQ(studies[0].runs.size(), 2u);
  EnsembleOptions quiet;
  quiet.quiet = true;
  const auto done = run_ensemble({studies[0].runs[0]}, quiet).at(0);
  ASSERT_TRUE(done.error.empty()) << done.error;
  // As if it had stopped at a quarter of its maximum (this tiny run goes to its maximum).
  const double dt = *resolve_config(studies[0].runs[0].config).run.dt;
  const double max_steps = std::round(0.02 / dt);
  nlohmann::json summary = done.summary;
  summary["steps"] = max_steps / 4.0;
  write(studies[0].runs[0].dir / "summary.json", summary.dump(2));

  const ReproductionPlan plan = plan_reproduction(studies, model, 2);
  const double hour = 3600.0;
  const double d_max = 60 * 0.02 / dt * 4e-9, e_max = 1000 * 200.0 / dt * 4e-9;
  const double fraction = (max_steps / 4.0) / (0.02 / dt);
  ASSERT_GT(fraction, 0.2);
  ASSERT_LT(fraction, 0.3);
  const StudyPlan& d = plan.studies[0];
  EXPECT_EQ(d.done, 1u);
  EXPECT_EQ(d.adaptive_done, 1u);
  EXPECT_NEAR(d.core_hours_left, d_max / hour, 1e-12);
  EXPECT_NEAR(d.expected_core_hours_left, d_max * fraction / hour, 1e-12);
  // e_other has no finished run: its regime's fraction (the same regime, double_zero_g).
  EXPECT_NEAR(plan.studies[1].expected_core_hours_left, e_max * fraction / hour, 1e-9);
  EXPECT_NEAR(plan.expected_core_hours_left, (d_max + e_max) * fraction / hour, 1e-9);
  EXPECT_NEAR(plan.expected_wall_hours_left, e_max * fraction / hour, 1e-9);  // one run per core
  const std::string text = plan_text(plan, model);
  EXPECT_NE(text.find("d_done 25 % (1 run)"), std::string::npos) << text;
  // Nothing finished: the expected cost is the maximum's.
  const ReproductionPlan none = plan_reproduction(studies, model, 2, false);
  EXPECT_NEAR(none.expected_core_hours_left, none.core_hours_left, 1e-12);
  EXPECT_NE(plan_text(none, model).find("(none finished yet)"), std::string::npos);
}

TEST(Plan, GravityRunsAreABedBelowTwiceGAndFluidizedFromIt) {
  Config c = load_config(kSource + "/scenarios/sj10.toml");
  EXPECT_EQ(regime_of(c), "double_zero_g");
  c.gravity.vector = {9.81, 0.0, 0.0};
  c.drive.amplitude = 3.0e-3;
  const auto at_gamma = [&](double gamma, double g) {  // A (2 pi f)^2 = gamma g
    c.gravity.vector = {0.0, 0.0, g};
    c.drive.frequency = std::sqrt(gamma * g / c.drive.amplitude) / (2.0 * kPi);
    return regime_of(c);
  };
  EXPECT_EQ(at_gamma(1.0, 9.81), "gravity_bed");
  EXPECT_EQ(at_gamma(1.99, 9.81), "gravity_bed");
  EXPECT_EQ(at_gamma(2.01, 9.81), "gravity_fluidized");
  EXPECT_EQ(at_gamma(10.0, 9.81), "gravity_fluidized");
  // Against the gravity the run has, not the standard one: the same drive on the Moon is fluidized.
  c.drive.frequency = 10.0;  // A (2 pi f)^2 = 11.8 m/s^2: 1.2 g on Earth, 7.3 g on the Moon
  c.gravity.vector = {9.81, 0.0, 0.0};
  EXPECT_EQ(regime_of(c), "gravity_bed");
  c.gravity.vector = {1.62, 0.0, 0.0};
  EXPECT_EQ(regime_of(c), "gravity_fluidized");
}

TEST(Plan, ABadCostModelIsRefusedNamingTheKey) {
  const fs::path dir = fs::temp_directory_path() / "granseg_plan_bad_model";
  fs::create_directories(dir);
  const auto key_of = [&](const std::string& text) {
    write(dir / "m.toml", text);
    try {
      read_cost_model(dir / "m.toml");
    } catch (const ConfigError& e) {
      return e.key();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(key_of("[gravity_bed]\nns_per_particle_step = -3\n"), "gravity_bed.ns_per_particle_step");
  EXPECT_EQ(key_of("[gravity_bed]\nmeasured = \"x\"\n"), "gravity_bed.ns_per_particle_step");
  EXPECT_EQ(key_of("[gravity_bed]\nns_per_particle_step = 3\nspeed = 1\n"), "gravity_bed.speed");
  EXPECT_EQ(key_of("gravity_bed = 3\n"), "gravity_bed");
  EXPECT_EQ(key_of("[a\n"), "--cost-model");
  // A regime the model lacks is refused when a run needs it.
  write(dir / "m.toml", "[single_zero_g]\nns_per_particle_step = 2\n");
  const Config gravity = load_config(kSource + "/scenarios/sj10.toml", {"gravity.vector=[9.81,0,0]"});
  EXPECT_THROW(plan_reproduction({{"g", {{"g/p000/s1", gravity, dir / "g"}}}}, read_cost_model(dir / "m.toml"), 2),
               ConfigError);
}
