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
  // Started by their maxima (10, 10, 10, 3), they take 1, 1, 1, 3: 1+1 on one core, 1+3 on the other.
  EXPECT_DOUBLE_EQ(makespan_in_order({10, 10, 10, 3}, {1, 1, 1, 3}, 2), 4.0);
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

// The expected cost of an adaptive run left: its maximum's cost times the fraction of their
// maxima that the finished adaptive runs used (particle-steps over those of their maxima): its
// study's own, else its regime's over every study; a run that is not adaptive at its full cost.
TEST(Plan, ExpectsAdaptiveRunsLeftToUseTheFractionOfTheirMaximumThatFinishedOnesUsed) {
  const fs::path dir = fs::temp_directory_path() / "granseg_plan_expected";
  fs::remove_all(dir);
  fs::create_directories(dir / "studies");
  const std::string adaptive = "seeds = 2\nbase = \"" + kSource + "/scenarios/sj10.toml\"\n"
                               "[set]\n\"run.until_steady\" = true\n\"run.snapshot_interval\" = 0.0\n"
                               "\"run.progress_interval\" = 0.0\n\"run.min_duration\" = 0.01\n";
  // d and e: one of two seeds finished (at a quarter and a half of its maximum); f: none.
  write(dir / "studies" / "d_quarter.toml", adaptive + "\"run.max_duration\" = 0.02\n[grid]\n\"particles.count\" = [60]\n");
  write(dir / "studies" / "e_half.toml", adaptive + "\"run.max_duration\" = 0.04\n[grid]\n\"particles.count\" = [60]\n");
  write(dir / "studies" / "f_none.toml", adaptive + "\"run.max_duration\" = 200.0\n[grid]\n\"particles.count\" = [1000]\n");
  write(dir / "studies" / "g_plain.toml", "seeds = 1\nbase = \"" + kSource + "/scenarios/sj10.toml\"\n"
                                          "[set]\n\"run.duration\" = 30.0\n[grid]\n\"particles.count\" = [100]\n");
  const CostModel model = read_cost_model(cost_model(dir));
  std::vector<PlannedStudyRuns> studies;
  for (const char* name : {"d_quarter", "e_half", "f_none", "g_plain"}) {
    const SweepSpec spec = read_sweep(dir / "studies" / (std::string(name) + ".toml"));
    studies.push_back({name, sweep_runs(spec, dir / "out" / name)});
  }
  EnsembleOptions quiet;
  quiet.quiet = true;
  const double dt = *resolve_config(studies[0].runs[0].config).run.dt;
  // Each finished as if it had stopped at this share of its maximum (these tiny runs go to it).
  const auto finish_at = [&](const EnsembleRun& run, double max_duration, double share) {
    const auto done = run_ensemble({run}, quiet).at(0);
    ASSERT_TRUE(done.error.empty()) << done.error;
    nlohmann::json summary = done.summary;
    summary["steps"] = std::round(max_duration / dt) * share;
    write(run.dir / "summary.json", summary.dump(2));
  };
  finish_at(studies[0].runs[0], 0.02, 0.25);
  finish_at(studies[1].runs[0], 0.04, 0.5);

  const ReproductionPlan plan = plan_reproduction(studies, model, 2);
  const double hour = 3600.0;
  const auto cost = [&](double n, double duration) { return n * duration / dt * 4e-9; };  // double_zero_g
  const auto used = [&](double max_duration, double share) {  // the finished run's particle-steps over its maximum's
    return 60 * std::round(max_duration / dt) * share;
  };
  const double d_fraction = used(0.02, 0.25) / (60 * 0.02 / dt), e_fraction = used(0.04, 0.5) / (60 * 0.04 / dt);
  // The regime's: weighted by particle-steps (e's maximum is twice d's).
  const double pooled = (used(0.02, 0.25) + used(0.04, 0.5)) / (60 * 0.02 / dt + 60 * 0.04 / dt);
  ASSERT_NEAR(d_fraction, 0.25, 1e-3);
  ASSERT_NEAR(e_fraction, 0.5, 1e-3);
  ASSERT_NEAR(pooled, (0.25 * 1 + 0.5 * 2) / 3, 1e-3);  // 0.417, not the mean of the two, 0.375
  EXPECT_EQ(plan.studies[0].adaptive_done, 1u);
  EXPECT_NEAR(plan.studies[0].core_hours_left, cost(60, 0.02) / hour, 1e-12);
  EXPECT_NEAR(plan.studies[0].expected_core_hours_left, cost(60, 0.02) * d_fraction / hour, 1e-12);
  EXPECT_NEAR(plan.studies[1].expected_core_hours_left, cost(60, 0.04) * e_fraction / hour, 1e-12);
  EXPECT_NEAR(plan.studies[2].expected_core_hours_left, 2 * cost(1000, 200.0) * pooled / hour, 1e-9);
  const double plain = 100 * 30.0 / dt * 4e-9;
  EXPECT_NEAR(plan.studies[3].expected_core_hours_left, plain / hour, 1e-9);
  // Started by their maxima: f's two runs first, one per core, then the rest on the first free.
  EXPECT_NEAR(plan.expected_wall_hours_left,
              makespan_in_order({cost(1000, 200.0), cost(1000, 200.0), plain, cost(60, 0.02), cost(60, 0.04)},
                                {cost(1000, 200.0) * pooled, cost(1000, 200.0) * pooled, plain,
                                 cost(60, 0.02) * d_fraction, cost(60, 0.04) * e_fraction},
                                2) / hour,
              1e-9);
  const std::string text = plan_text(plan, model);
  EXPECT_NE(text.find("d_quarter 25 % (1 run), e_half 50 % (1 run)"), std::string::npos) << text;
  // Nothing finished: the expected cost is the maximum's.
  const ReproductionPlan none = plan_reproduction(studies, model, 2, false);
  EXPECT_NEAR(none.expected_core_hours_left, none.core_hours_left, 1e-12);
  EXPECT_NE(plan_text(none, model).find("(none finished yet)"), std::string::npos);
}

// With gravity the regime follows the piston's peak acceleration against |g|: below 2 |g| the
// bed rests on the piston, from 2 |g| on it is thrown off into a gas (kFluidizedGamma).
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
