// The single cell scenario end to end: containment in a driven run, the virtual-window rate
// of a particle bouncing at a known speed, and the density profile's bookkeeping.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "measure/containment_guard.hpp"
#include "measure/density_profile.hpp"
#include "measure/virtual_window_counter.hpp"
#include "scenario/scenario.hpp"
#include "test_helpers.hpp"

using namespace granseg;
using namespace granseg::testing;

TEST(SingleCell, NoParticleLeavesTheCellInADrivenRun) {
  Config c;
  c.particles.count = 400;
  c.run.duration = 0.15;
  c.run.progress_interval = 0;
  c.drive.frequency = 30.0;  // strong drive: Gamma = 10.9, piston speed 0.57 m/s
  c.measure.containment_check_steps = 1;
  Scenario sc = build_scenario(c);
  run_scenario(sc);  // the guard throws ContainmentError on the first escape
  auto* guard = find_observer<ContainmentGuard>(sc);
  ASSERT_NE(guard, nullptr);
  EXPECT_EQ(guard->checks(), sc.total_steps + 2);  // every step, plus start and finish
  EXPECT_GT(sc.system->ledger().work_by_walls, 0.0);
}

TEST(SingleCell, ContainmentGuardCatchesAnEscapedParticle) {
  Config c;
  c.particles.count = 10;
  c.run.duration = 0.001;
  Scenario sc = build_scenario(c);
  sc.system->edit_particles().y[3] = -1e-4;
  EXPECT_THROW(ContainmentGuard::check_now(*sc.system), ContainmentError);
}

// One particle bouncing between the side walls along y, inside the first window and outside
// the second, with e = 1: the period is 2 (W - 2R) / v of free flight plus two wall contacts
// of duration t_c (Eq. 7 with m_ij = m), so the window on y = 0 sees one collision per period.
TEST(SingleCell, VirtualWindowRateOfABouncingParticle) {
  const auto dir = std::filesystem::temp_directory_path() / "granseg_window_test";
  std::filesystem::create_directories(dir);
  const double v = 0.1;
  {
    std::ofstream f(dir / "one.csv");
    f << "x,y,z,vx,vy,vz,wx,wy,wz\n0.010,0.0125,0.0125,0," << v << ",0,0,0,0\n";
  }
  Config c;
  c.particles.count = 1;
  c.particles.initial_state = (dir / "one.csv").string();
  c.contact.wall.restitution = 1.0;
  c.contact.wall.friction = 0.0;
  c.drive.amplitude = 0.0;
  c.run.duration = 3.0;
  c.run.progress_interval = 0;
  c.measure.steady_start = 0.0;
  c.virtual_windows = {{"hit", 0.010, 0.012, 0.0, std::nullopt}, {"miss", 0.040, 0.012, 0.0, std::nullopt}};
  Scenario sc = build_scenario(c);
  run_scenario(sc);
  auto* win = find_observer<VirtualWindowCounter>(sc);
  ASSERT_NE(win, nullptr);
  const double tc = wall_tc(material(1.0));
  const double period = 2.0 * (c.cell.width - 2.0 * kR) / v + 2.0 * tc;
  // First hit on y = 0 after flying up, bouncing off y = W and coming back down.
  const double first = (c.cell.width - kR - 0.0125) / v + tc + (c.cell.width - 2.0 * kR) / v;
  const double expected = std::floor((c.run.duration - first) / period) + 1.0;
  EXPECT_EQ(static_cast<double>(win->total_count(0)), expected);
  EXPECT_EQ(win->total_count(1), 0u);
  EXPECT_NEAR(win->rate(0).mean, 1.0 / period, 1.0 / c.run.duration);
  std::filesystem::remove_all(dir);
}

// A window's height (virtual_windows[].bottom, .height): the full-height window's collisions are
// those of its lower and upper halves together (a contact point exactly on z = H/2, counted by
// both, has probability zero), and in zero gravity, where nothing prefers a height, each half
// takes half of them: the halves' difference, a binomial with p = 1/2 over the total n, lies
// within 4 sqrt(n) of zero. A window reaching above the cell's top is refused, naming the key.
TEST(SingleCell, AVirtualWindowsHeightCountsTheCollisionsInsideIt) {
  Config c;
  c.particles.count = 800;
  c.run.duration = 1.0;
  c.run.progress_interval = 0;
  c.measure.steady_start = 0.0;
  const double H = c.cell.height;
  c.virtual_windows = {{"full", 0.020, 0.012, 0.0, std::nullopt},
                       {"lower", 0.020, 0.012, 0.0, 0.5 * H},
                       {"upper", 0.020, 0.012, 0.5 * H, std::nullopt}};
  Scenario sc = build_scenario(c);
  run_scenario(sc);
  auto* win = find_observer<VirtualWindowCounter>(sc);
  ASSERT_NE(win, nullptr);
  const auto full = win->total_count(0), lower = win->total_count(1), upper = win->total_count(2);
  EXPECT_GT(full, 50u);  // about 100 in this second
  EXPECT_EQ(full, lower + upper);
  EXPECT_LT(std::abs(static_cast<double>(lower) - static_cast<double>(upper)), 4.0 * std::sqrt(static_cast<double>(full)));

  c.virtual_windows = {{"tall", 0.020, 0.012, 0.5 * H, 0.6 * H}};
  try {
    build_scenario(c);
    ADD_FAILURE() << "a window above the top was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "virtual_windows[0].height");
  }
}

TEST(SingleCell, ProfileFractionsSumToOneAndFavourTheCoolEnd) {
  Config c;
  c.particles.count = 1500;
  c.run.duration = 1.0;
  c.run.progress_interval = 0;
  c.measure.steady_start = 0.5;
  Scenario sc = build_scenario(c);
  run_scenario(sc);
  auto* prof = find_observer<DensityProfile>(sc);
  ASSERT_NE(prof, nullptr);
  const auto f = prof->fractions();
  ASSERT_EQ(f.size(), 20u);
  double sum = 0.0;
  for (const auto& m : f) sum += m.mean;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  // After a second of driving the hot end (last slabs) is already depleted relative to a
  // uniform 1/20, and the cool end holds more than the hot end.
  EXPECT_LT(f[19].mean, 0.05);
  EXPECT_GT(f[0].mean + f[1].mean, f[18].mean + f[19].mean);
}

TEST(SingleCell, SameSeedSameResult) {
  Config c;
  c.particles.count = 300;
  c.run.duration = 0.05;
  c.run.progress_interval = 0;
  Scenario a = build_scenario(c), b = build_scenario(c);
  run_scenario(a);
  run_scenario(b);
  EXPECT_EQ(a.system->snapshot().x, b.system->snapshot().x);
  EXPECT_EQ(a.system->snapshot().wz, b.system->snapshot().wz);
  c.run.seed = 2;
  Scenario d = build_scenario(c);
  EXPECT_NE(a.system->snapshot().x[0], d.system->snapshot().x[0]);
}

// Looking at the state (every step here, rarely there) must not change the trajectory: the
// engine's deferred half kick gives bitwise the same arithmetic either way.
TEST(SingleCell, TrajectoryDoesNotDependOnHowOftenItIsObserved) {
  Config c;
  c.particles.count = 300;
  c.run.duration = 0.05;
  c.run.progress_interval = 0;
  Config every_step = c;
  every_step.run.output_interval = 1e-9;  // below dt: refused
  EXPECT_THROW(build_scenario(every_step), ConfigError);
  every_step.run.output_interval = resolve_config(c).run.dt.value();
  every_step.measure.sample_interval = every_step.run.output_interval;
  Scenario a = build_scenario(c), b = build_scenario(every_step);
  run_scenario(a);
  run_scenario(b);
  EXPECT_GT(b.timeseries->rows().size(), 10 * a.timeseries->rows().size());
  EXPECT_EQ(a.system->snapshot().x, b.system->snapshot().x);
  EXPECT_EQ(a.system->snapshot().vy, b.system->snapshot().vy);
  EXPECT_EQ(a.system->snapshot().wx, b.system->snapshot().wx);
}

// The force pass runs its scan on several threads and applies the results in a fixed order:
// the trajectory must be bitwise the same for any thread count.
// With gravity the particles pile into a bed on the piston, where a particle often has a wall
// contact and two or more pair contacts at once: its contact sum then depends on the order of
// the additions, which must not depend on how the scan was split into blocks.
TEST(SingleCell, ThreadCountDoesNotChangeATrajectoryWithManyContactsPerParticle) {
  Config c;
  c.particles.count = 600;
  c.gravity.vector = {300.0, 0.0, 0.0};  // strong, so that the bed forms within a short run
  c.drive.frequency = 25.0;
  c.run.duration = 0.06;
  c.run.progress_interval = 0;
  Config threaded = c;
  threaded.run.threads = 2;
  Scenario a = build_scenario(c), b = build_scenario(threaded);
  run_scenario(a);
  run_scenario(b);
  EXPECT_GT(a.system->ledger().contacts, 300u) << "no bed formed: the test would not exercise many contacts";
  // More listed pairs than particles: the pair filter reads the packed position rows, and the
  // second block applies the rows of the first that reach into it.
  EXPECT_GT(a.system->neighbor_list().pairs(), a.system->size()) << "the dense filter would not be exercised";
  EXPECT_EQ(a.system->snapshot().x, b.system->snapshot().x);
  EXPECT_EQ(a.system->snapshot().vx, b.system->snapshot().vx);
  EXPECT_EQ(a.system->snapshot().wy, b.system->snapshot().wy);
  EXPECT_EQ(a.system->ledger().dissipated, b.system->ledger().dissipated);
  EXPECT_EQ(a.system->ledger().elastic, b.system->ledger().elastic);
}

TEST(SingleCell, ThreadCountDoesNotChangeTheTrajectory) {
  for (const char* kind : {"single", "double"}) {
    Config c;
    c.cell.kind = kind;
    c.particles.count = 600;
    c.drive.frequency = 25.0;
    c.run.duration = 0.05;
    c.run.progress_interval = 0;
    Config threaded = c;
    threaded.run.threads = 3;  // more threads than this machine's cores is fine, and uneven blocks
    Scenario a = build_scenario(c), b = build_scenario(threaded);
    run_scenario(a);
    run_scenario(b);
    EXPECT_GT(a.system->ledger().work_by_walls, 0.0);
    EXPECT_EQ(a.system->snapshot().x, b.system->snapshot().x) << kind;
    EXPECT_EQ(a.system->snapshot().vz, b.system->snapshot().vz) << kind;
    EXPECT_EQ(a.system->snapshot().wy, b.system->snapshot().wy) << kind;
    EXPECT_EQ(a.system->ledger().dissipated, b.system->ledger().dissipated) << kind;
  }
}
