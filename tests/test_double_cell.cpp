// The two-compartment cell: the window lets particles through untouched, its rim bounces
// them with the normal from the closest solid point and restitution e, the populations and
// crossings add up exactly, and each piston acts on its own compartment only.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "measure/compartment_counter.hpp"
#include "measure/containment_guard.hpp"
#include "scenario/scenario.hpp"
#include "test_helpers.hpp"

using namespace granseg;
using namespace granseg::testing;

namespace {

// A state file of its own for each test (ctest runs the tests of this file in parallel).
std::string state_file(const std::string& name, const std::vector<Body>& bodies) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  const auto path = std::filesystem::temp_directory_path() / ("granseg_double_" + test + "_" + name + ".csv");
  std::ofstream f(path);
  f.precision(17);
  f << "x,y,z,vx,vy,vz,wx,wy,wz\n";
  for (const auto& b : bodies)
    f << b.r.x << ',' << b.r.y << ',' << b.r.z << ',' << b.v.x << ',' << b.v.y << ',' << b.v.z << ',' << b.w.x << ','
      << b.w.y << ',' << b.w.z << '\n';
  return path.string();
}

// A still double cell (no piston motion) holding the given bodies.
Config still_cell(const std::string& name, const std::vector<Body>& bodies, double e, double mu) {
  Config c;
  c.cell.kind = "double";
  c.particles.count = static_cast<std::int64_t>(bodies.size());
  c.particles.initial_state = state_file(name, bodies);
  c.drive.amplitude = 0.0;
  c.contact.wall.restitution = e;
  c.contact.wall.friction = mu;
  c.run.progress_interval = 0;
  c.run.duration = 0.1;
  c.run.dt_fraction = 0.01;
  c.measure.containment_check_steps = 1;
  return c;
}
// Steps the scenario to its end with its observers, calling check(system) after each step.
void step_checking(Scenario& sc, const std::function<void(const System&)>& check) {
  auto obs = sc.observer_list();
  for (auto* o : obs) o->start(*sc.system);
  for (std::uint64_t k = 0; k < sc.total_steps; ++k) {
    sc.system->step();
    for (auto* o : obs) o->after_step(*sc.system);
    check(*sc.system);
    if (::testing::Test::HasFatalFailure()) return;
  }
}
}  // namespace

TEST(DoubleCell, ParticleThroughTheMiddleOfTheWindowTouchesNothing) {
  const double W = 0.025, H = 0.025, xl = 0.020;
  Config c = still_cell("through", {{{xl, W - 3 * kR, H / 2}, {0, 0.1, 0}, {}}}, 0.8, 0.3);
  c.run.duration = 0.06;  // 6 mm of travel: from 1.5 mm before the divider to 4.5 mm past it
  Scenario sc = build_scenario(c);
  step_checking(sc, [](const System& s) { ASSERT_EQ(s.ledger().contacts, 0u) << "contact at t = " << s.time(); });
  auto* cc = find_observer<CompartmentCounter>(sc);
  EXPECT_EQ(cc->crossings_12(), 1u);
  EXPECT_EQ(cc->crossings_21(), 0u);
  EXPECT_EQ(cc->n1(), 0);
  EXPECT_EQ(sc.system->snapshot().vy[0], 0.1);
}

namespace {
// A frictionless particle moving along +y with its centre inside the opening but within R of
// the rim: it must leave with the normal velocity component reversed and scaled by e, where
// the normal points from the closest solid point to the centre (the rim edge).
void rim_bounce(const Config& base_cell, Vec3 start, Vec3 rim_point_axis_dir, Vec3 rim_point, double e) {
  const double v0 = 0.1;
  Config c = base_cell;
  c.contact.wall.restitution = e;
  c.contact.wall.friction = 0.0;
  c.particles.count = 1;
  c.particles.initial_state = state_file("rim", {{start, {0, v0, 0}, {}}});
  c.run.duration = 0.05;
  Scenario sc = build_scenario(c);
  auto obs = sc.observer_list();
  for (auto* o : obs) o->start(*sc.system);
  Vec3 n_onset;
  bool touched = false;
  for (std::uint64_t k = 0; k < sc.total_steps; ++k) {
    sc.system->step();
    for (auto* o : obs) o->after_step(*sc.system);
    if (sc.system->ledger().contacts > 0 && !touched) {
      touched = true;
      // Normal from the rim line (through rim_point along rim_point_axis_dir) to the centre.
      const Vec3 r = sc.system->snapshot().position(0) - rim_point;
      const Vec3 d = r - dot(r, rim_point_axis_dir) * rim_point_axis_dir;
      n_onset = d / norm(d);
    }
    if (touched && sc.system->ledger().contacts == 0) break;
  }
  ASSERT_TRUE(touched);
  const Vec3 v_in{0, v0, 0}, v_out = sc.system->snapshot().velocity(0);
  const double vn_in = dot(v_in, n_onset), vn_out = dot(v_out, n_onset);
  EXPECT_LT(vn_in, 0.0);
  EXPECT_NEAR(-vn_out / vn_in, e, 5e-3);
  // Frictionless: the velocity change lies along the normal (which turns by ~overlap/R
  // during the contact).
  const Vec3 dv = v_out - v_in;
  EXPECT_NEAR(std::abs(dot(dv, n_onset)) / norm(dv), 1.0, 1e-3);
  EXPECT_NEAR(dot(v_out, rim_point_axis_dir), 0.0, 1e-12);  // nothing along the edge
}
}  // namespace

TEST(DoubleCell, RimEdgeBouncesWithTheNormalFromTheClosestPoint) {
  const double W = 0.025, H = 0.025, xl = 0.020, ww = 0.012;
  const double x_edge = xl - 0.5 * ww;
  for (double e : {0.8, 1.0}) {
    Config c = still_cell("edge", {{{0.03, 0.01, 0.01}, {}, {}}}, e, 0.0);
    // Centre 0.3 R inside the opening from its left edge: the edge (a vertical line) is the
    // closest solid point.
    rim_bounce(c, {x_edge + 0.3 * kR, W - 2 * kR, H / 2}, {0, 0, 1}, {x_edge, W, H / 2}, e);
  }
}

TEST(DoubleCell, NearAWindowCornerTheCloserEdgeGivesTheNormal) {
  const double W = 0.025, xl = 0.020, ww = 0.012;
  Config c = still_cell("corner", {{{0.03, 0.01, 0.01}, {}, {}}}, 0.8, 0.0);
  c.window.bottom = 0.008;
  c.window.height = 0.010;
  const double x_edge = xl - 0.5 * ww, z_edge = 0.008;
  // Inside the opening, 0.3 R from its left edge and 0.6 R above its bottom edge: both edges
  // are within R; the closest solid point is on the left edge.
  rim_bounce(c, {x_edge + 0.3 * kR, W - 2 * kR, z_edge + 0.6 * kR}, {0, 0, 1}, {x_edge, W, z_edge + 0.6 * kR}, 0.8);
  // And 0.6 R from the left edge, 0.3 R above the bottom edge: the bottom edge is closest.
  rim_bounce(c, {x_edge + 0.6 * kR, W - 2 * kR, z_edge + 0.3 * kR}, {1, 0, 0}, {x_edge + 0.6 * kR, W, z_edge}, 0.8);
}

namespace {
// N_1 + N_2 = N and N_1(t) - N_1(0) = crossings 2->1 minus 1->2 at every row, and the final N_1
// counted again from the positions (the compartments meet at y = W + D/2).
void populations_and_crossings_add_up(double divider_thickness) {
  Config c;
  c.cell.kind = "double";
  c.cell.divider_thickness = divider_thickness;
  c.particles.count = 400;
  c.drive.frequency = 25.0;  // lively traffic through the window
  c.run.duration = 0.6;
  c.run.output_interval = 0.005;
  c.run.progress_interval = 0;
  Scenario sc = build_scenario(c);
  run_scenario(sc);
  auto* cc = find_observer<CompartmentCounter>(sc);
  const auto& ts = *sc.timeseries;
  const auto iN1 = ts.column("N_1"), iN2 = ts.column("N_2"), ic12 = ts.column("crossings_12"),
             ic21 = ts.column("crossings_21"), ieps = ts.column("eps_1");
  ASSERT_GT(ts.rows().size(), 50u);
  const double n1_0 = ts.rows().front()[iN1];
  EXPECT_EQ(n1_0, 200.0);
  for (const auto& row : ts.rows()) {
    EXPECT_EQ(row[iN1] + row[iN2], 400.0);
    EXPECT_EQ(row[iN1] - n1_0, row[ic21] - row[ic12]);
    EXPECT_DOUBLE_EQ(row[ieps], (row[iN1] - 200.0) / 400.0);
  }
  // Independent count of the final population from the positions.
  std::int64_t n1 = 0;
  for (double y : sc.system->positions().y) n1 += y < c.cell.width + 0.5 * divider_thickness ? 1 : 0;
  EXPECT_EQ(cc->n1(), n1);
  EXPECT_GT(cc->crossings_12() + cc->crossings_21(), 10u) << "the test needs traffic through the window";
}
}  // namespace

TEST(DoubleCell, PopulationsAndCrossingsAddUpExactly) { populations_and_crossings_add_up(0.0); }

TEST(DoubleCell, ALeftPistonDrivenAloneNeverTouchesTheOtherCompartment) {
  const double W = 0.025, H = 0.025;
  // Two particles at rest 1.5 mm from the left end, one in each compartment; the stroke of
  // piston left_1 (3 mm) reaches both x positions, but only compartment 1's particle is its own.
  Config c = still_cell("left", {{{1.5e-3, 0.5 * W, 0.5 * H}, {}, {}}, {{1.5e-3, 1.5 * W, 0.5 * H}, {}, {}}}, 0.8, 0.3);
  c.pistons.left_1.amplitude = 3e-3;
  c.pistons.left_1.frequency = 20.0;
  c.pistons.left_1.phase = 0.0;
  c.run.duration = 0.05;
  c.run.dt_fraction = 0.1;
  Scenario sc = build_scenario(c);
  run_scenario(sc);
  const ParticleStore p = sc.system->snapshot();
  EXPECT_GT(p.vx[0], 0.05) << "piston left_1 must have hit its own particle";
  EXPECT_EQ(p.vx[1], 0.0);
  EXPECT_EQ(p.vy[1], 0.0);
  EXPECT_EQ(p.x[1], 1.5e-3);
}

TEST(DoubleCell, WindowOutsideTheDividerIsAConfigError) {
  Config c;
  c.cell.kind = "double";
  c.window.center = 0.078;
  try {
    resolve_config(c);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "window.center");
  }
}

// ---- The solid divider separates: no contact through it, no passage through it ----

TEST(DividerPlate, SeparatesExactlyTheCentresWhoseSegmentMeetsTheSolidPlate) {
  DividerPlate d;
  d.y0 = 0.025;
  d.plate = {-0.001, 0.081, 0.0, 0.025};
  d.opening = {0.014, 0.026, 0.0, 0.025};
  const double y1 = 0.025 - 0.4e-3, y2 = 0.025 + 0.4e-3;
  EXPECT_TRUE(d.separates(0.050, y1, 0.01, 0.050, y2, 0.01));   // over the solid part
  EXPECT_FALSE(d.separates(0.020, y1, 0.01, 0.020, y2, 0.01));  // through the opening
  EXPECT_FALSE(d.separates(0.050, y1, 0.01, 0.050, y1 - 1e-4, 0.01));  // same side
  // Slanted segments: one centre over the opening, one over the solid; what counts is where
  // the segment meets the plane (x = 0.0259, in the opening; x = 0.0266, on the solid).
  EXPECT_FALSE(d.separates(0.0262, y1, 0.01, 0.0256, y2, 0.01));
  EXPECT_TRUE(d.separates(0.0256, y1, 0.01, 0.0296, y2 + 0.8e-3, 0.01));  // meets it at x = 0.0266
  EXPECT_TRUE(d.separates(0.026, y1, 0.01, 0.026, y2, 0.01));  // on the rim: solid
}

namespace {

struct Rebound {
  std::vector<double> vy;  // by particle id, after the run
};

// The still double cell with these bodies, run for `duration`; the velocities by id.
Rebound run_still(const std::string& name, const std::vector<Body>& bodies, double duration) {
  Config c = still_cell(name, bodies, 0.8, 0.3);
  c.run.duration = duration;
  c.run.dt_fraction = 0.1;
  Scenario sc = build_scenario(c);
  run_scenario(sc);
  const ParticleStore p = sc.system->snapshot();
  Rebound r;
  r.vy.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) r.vy[p.id[i]] = p.vy[i];
  return r;
}

}  // namespace

// Two spheres hitting the solid part of the divider from both sides at the same x and z
// overlap each other while both press on it; the plate is between them, so each must rebound
// exactly as it would alone (the fixed bug: a 1.4 % error from a force through the plate).
TEST(DoubleCell, SpheresOnOppositeFacesOfTheSolidPlateReboundAsEachAlone) {
  const double W = 0.025, H = 0.025, v = 0.5;
  for (const double x : {0.050, 0.014 - 0.3 * kR}) {  // mid-plate, and over the solid just short of the rim
    const Body a{{x, W - kR - 5e-5, H / 2}, {0, v, 0}, {}}, b{{x, W + kR + 5e-5, H / 2}, {0, -v, 0}, {}};
    const Rebound both = run_still("faces", {a, b}, 0.004);
    const Rebound alone_a = run_still("face_a", {a}, 0.004), alone_b = run_still("face_b", {b}, 0.004);
    EXPECT_LT(both.vy[0], -0.3) << "x = " << x << ": particle 1 must have rebounded";
    EXPECT_NEAR(both.vy[0], alone_a.vy[0], 1e-12 * v) << "x = " << x;
    EXPECT_NEAR(both.vy[1], alone_b.vy[0], 1e-12 * v) << "x = " << x;
  }
}

// Two spheres meeting in the middle of the window collide with each other: momentum conserved,
// velocities reversed with the pair restitution (head-on, no plate contact).
TEST(DoubleCell, SpheresMeetingInsideTheWindowCollide) {
  const double W = 0.025, H = 0.025, xl = 0.020, v = 0.1;
  const Rebound r = run_still("window_pair", {{{xl, W - 2 * kR, H / 2}, {0, v, 0}, {}}, {{xl, W + 2 * kR, H / 2}, {0, -v, 0}, {}}},
                              0.01);
  EXPECT_NEAR(r.vy[0] + r.vy[1], 0.0, 1e-12 * v);
  EXPECT_NEAR(-(r.vy[0] - r.vy[1]) / (2 * v), 0.8, 0.02);  // e at dt = t_c/10 (see HeadOn)
}

// A particle driven into the solid plate so fast that one step carries its centre past the
// plane (a plate far too soft for the impact): the containment guard stops the run, naming it.
TEST(DoubleCell, ContainmentGuardStopsAParticleThatPassesThroughTheSolidPlate) {
  const double W = 0.025, H = 0.025;
  Config c = still_cell("through_plate", {{{0.050, W - 1.15 * kR, H / 2}, {0, 0, 0}, {}}}, 0.8, 0.0);
  c.run.dt_fraction = 0.1;
  c.contact.wall.stiffness = 1.0;  // barely slows it
  c.run.max_overlap_fraction = 0.999;
  c.run.duration = 1e-3;
  // 0.3 R per step: centre at -1.15, -0.85, -0.55, -0.25 R from the plane, then +0.05 R.
  const double v = 0.3 * kR / (0.1 * pair_tc(material(0.8)));
  c.particles.initial_state = state_file("through_plate", {{{0.050, W - 1.15 * kR, H / 2}, {0, v, 0}, {}}});
  Scenario sc = build_scenario(c);
  try {
    run_scenario(sc);
    FAIL() << "the particle passed the solid plate unnoticed";
  } catch (const ContainmentError& e) {
    EXPECT_NE(std::string(e.what()).find("particle 0 passed through the solid part of plate 'divider'"),
              std::string::npos) << e.what();
    EXPECT_LE(sc.system->step_count(), 6u) << e.what();
  }
}

TEST(DoubleCell, WindowInTheStrokeOfDifferentlyMovingPistonsIsAConfigError) {
  Config c;
  c.cell.kind = "double";
  c.window.center = 0.080 - 0.006 - 0.0015;  // its right edge 1.5 mm from the right pistons' mean
  c.drive.amplitude = 1e-3;
  c.pistons.right_2.amplitude = 0.5e-3;
  try {
    resolve_config(c);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "window.center");
    EXPECT_NE(e.message().find("pistons.right_1, pistons.right_2"), std::string::npos) << e.message();
  }
  Config same = c;
  same.pistons.right_2.amplitude.reset();  // follows drive.*, as right_1 does
  EXPECT_NO_THROW(resolve_config(same));
}

// ---- A divider with a thickness (cell.divider_thickness): faces, tunnel walls, the slab ----

namespace {
constexpr double kD = 2e-3;  // a 2 mm divider: the window is a 2 mm long tunnel
Config thick(Config c) {
  c.cell.divider_thickness = kD;
  return c;
}
}  // namespace

TEST(ThickDivider, ParticleThroughTheTunnelTouchesNothingAndCrossesAtTheMidPlane) {
  const double W = 0.025, H = 0.025, xl = 0.020;
  // From 3R before the first face to past the second one (W + D) by 2R: 2D + 5R = 6.5 mm.
  Config c = thick(still_cell("tunnel", {{{xl, W - 3 * kR, H / 2}, {0, 0.1, 0}, {}}}, 0.8, 0.3));
  c.run.duration = 0.065;
  Scenario sc = build_scenario(c);
  const CompartmentCounter* counter = find_observer<CompartmentCounter>(sc);
  step_checking(sc, [&](const System& s) {
    ASSERT_EQ(s.ledger().contacts, 0u) << "contact at t = " << s.time();
    const double y = s.snapshot().y[0];
    ASSERT_EQ(counter->n1(), y >= W + 0.5 * kD ? 0 : 1) << "y = " << y;
  });
  EXPECT_GT(sc.system->snapshot().y[0], W + kD + kR);
  EXPECT_EQ(find_observer<CompartmentCounter>(sc)->crossings_12(), 1u);
  EXPECT_EQ(sc.system->snapshot().vy[0], 0.1);
}

// The faces of a thick divider are planes at y = W (compartment 1) and y = W + D (compartment
// 2): a head-on hit on the solid part rebounds as from the zero-thickness plate at y = W, the
// same contact shifted by D for compartment 2.
TEST(ThickDivider, FacesAreAtWAndWPlusDAndReboundAsTheThinPlate) {
  const double W = 0.025, H = 0.025, v = 0.2;
  const Body a{{0.050, W - kR - 1e-4, H / 2}, {0, v, 0}, {}};
  const Body b{{0.050, W + kD + kR + 1e-4, H / 2}, {0, -v, 0}, {}};
  auto run_one = [](Config c) {
    c.run.duration = 0.004;
    Scenario sc = build_scenario(c);
    run_scenario(sc);
    return sc.system->snapshot();
  };
  const ParticleStore thin = run_one(still_cell("thin_face", {a}, 0.8, 0.3));
  const ParticleStore face1 = run_one(thick(still_cell("thick_face1", {a}, 0.8, 0.3)));
  const ParticleStore face2 = run_one(thick(still_cell("thick_face2", {b}, 0.8, 0.3)));
  ASSERT_LT(thin.vy[0], -0.5 * v) << "the thin plate's particle must have rebounded";
  EXPECT_NEAR(face1.vy[0], thin.vy[0], 1e-9 * v);
  EXPECT_NEAR(face1.y[0], thin.y[0], 1e-12);
  EXPECT_NEAR(face2.vy[0], -thin.vy[0], 1e-9 * v);
  EXPECT_NEAR(face2.y[0] - (W + kD), W - thin.y[0], 1e-12);
}

// Inside the tunnel, off the mid-plane, a frictionless particle moving along -x meets the
// tunnel's wall x = x_l - w/2, a plane: it must leave along +x with e times its speed and no y
// velocity. (A zero-thickness plate's rim, a line at y = W, would have turned it in y.)
TEST(ThickDivider, TunnelWallIsAPlane) {
  const double W = 0.025, H = 0.025, xl = 0.020, ww = 0.012, v = 0.1, e = 0.8;
  const double y = W + 0.5 * kD + 0.4 * kR;  // in the slab (half-thickness 2R), above the mid-plane
  Config c = thick(still_cell("tunnel_wall", {{{xl - 0.5 * ww + 2 * kR, y, H / 2}, {-v, 0, 0}, {}}}, e, 0.0));
  c.run.duration = 0.02;
  Scenario sc = build_scenario(c);
  run_scenario(sc);
  const ParticleStore p = sc.system->snapshot();
  EXPECT_NEAR(p.vx[0] / v, e, 5e-3);  // e at dt = t_c/100
  EXPECT_EQ(p.vy[0], 0.0);
  EXPECT_EQ(p.vz[0], 0.0);
  EXPECT_EQ(p.y[0], y);
}

TEST(DividerPlate, ThickPlateSeparatesWhereTheSegmentInsideTheSlabMeetsTheSolid) {
  DividerPlate d;
  d.y0 = 0.026;
  d.half_thickness = 1e-3;  // the slab y in [0.025, 0.027]
  d.plate = {-0.001, 0.081, 0.0, 0.025};
  d.opening = {0.014, 0.026, 0.0, 0.025};
  const double below = 0.025 - 0.4e-3, above = 0.027 + 0.4e-3, in_slab = 0.0262;
  EXPECT_TRUE(d.separates(0.050, below, 0.01, 0.050, above, 0.01));   // across the solid
  EXPECT_FALSE(d.separates(0.020, below, 0.01, 0.020, above, 0.01));  // along the tunnel
  EXPECT_FALSE(d.separates(0.050, below, 0.01, 0.050, below - 1e-4, 0.01));  // both short of the slab
  // One centre in the tunnel, the other on the same side of the mid-plane but out over the
  // solid face: the segment enters the slab at x = 0.0270, on the solid (no zero-thickness
  // plate could be between them: they are on one side of its plane).
  EXPECT_TRUE(d.separates(0.0250, in_slab, 0.01, 0.0290, 0.0275, 0.01));
  // The same centres with the other one over the opening: the slab part stays in the tunnel.
  EXPECT_FALSE(d.separates(0.0250, in_slab, 0.01, 0.0230, 0.0275, 0.01));
  // A segment parallel to the faces inside the slab: solid once it leaves the opening.
  EXPECT_FALSE(d.separates(0.015, in_slab, 0.01, 0.025, in_slab, 0.01));
  EXPECT_TRUE(d.separates(0.020, in_slab, 0.01, 0.027, in_slab, 0.01));
  EXPECT_FALSE(d.separates(0.050, 0.0245, 0.01, 0.050, 0.0245, 0.02));  // parallel, outside the slab
}

TEST(ThickDivider, RandomStartKeepsClearOfTheSlabAndTheCellIsWiderByD) {
  Config c;
  c.cell.kind = "double";
  c.cell.divider_thickness = kD;
  c.particles.count = 600;
  Scenario sc = build_scenario(c);
  const double W = c.cell.width, mid = W + 0.5 * kD;
  std::int64_t n1 = 0;
  const ParticleStore p = sc.system->snapshot();
  for (std::size_t i = 0; i < p.size(); ++i) {
    n1 += p.y[i] < mid;
    EXPECT_TRUE(p.y[i] <= W - kR || p.y[i] >= W + kD + kR) << "particle " << i << " at y = " << p.y[i];
    EXPECT_LE(p.y[i], 2 * W + kD - kR);
  }
  EXPECT_EQ(n1, 300);
  EXPECT_EQ(sc.system->plates().front().y0, mid);
  const PlaneWall& far_side = sc.system->walls()[sc.system->wall_index("side_y2W")];
  EXPECT_EQ(far_side.motion.mean, 2 * W + kD);
}

TEST(ThickDivider, PopulationsAndCrossingsAddUpExactly) { populations_and_crossings_add_up(kD); }

TEST(ThickDivider, OnlyTheDoubleCellTakesAThickness) {
  Config c;
  c.cell.divider_thickness = kD;  // the single cell (the default)
  try {
    resolve_config(c);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "cell.divider_thickness");
  }
}

TEST(ThickDivider, AStartInsideTheSlabIsRefusedAndAJumpIntoItStopsTheRun) {
  const double W = 0.025, H = 0.025;
  // A centre inside the 2 mm plate, off the window: refused when the state is read.
  Config c = thick(still_cell("in_slab", {{{0.050, W + 0.5 * kD, H / 2}, {}, {}}}, 0.8, 0.0));
  try {
    build_scenario(c);
    FAIL() << "a centre inside the plate was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "particles.initial_state");
    EXPECT_NE(e.message().find("inside the divider"), std::string::npos) << e.message();
  }
  // In the window's tunnel it is free space.
  EXPECT_NO_THROW(build_scenario(thick(still_cell("in_tunnel", {{{0.020, W + 0.5 * kD, H / 2}, {}, {}}}, 0.8, 0.0))));
  // Driven into the face so fast (a barely stiff wall) that its centre enters the slab: the
  // containment guard stops the run, although the centre never crosses the mid-plane.
  Config fast = thick(still_cell("into_slab", {{{0.050, W - 1.15 * kR, H / 2}, {}, {}}}, 0.8, 0.0));
  fast.run.dt_fraction = 0.1;
  fast.contact.wall.stiffness = 1.0;
  fast.run.max_overlap_fraction = 0.999;
  fast.run.duration = 1e-3;
  const double v = 0.3 * kR / (0.1 * pair_tc(material(0.8)));  // 0.3 R per step: into the slab at step 5
  fast.particles.initial_state = state_file("into_slab", {{{0.050, W - 1.15 * kR, H / 2}, {0, v, 0}, {}}});
  Scenario sc = build_scenario(fast);
  try {
    run_scenario(sc);
    FAIL() << "the particle entered the plate unnoticed";
  } catch (const ContainmentError& e) {
    EXPECT_NE(std::string(e.what()).find("inside the solid of plate 'divider'"), std::string::npos) << e.what();
  }
}
