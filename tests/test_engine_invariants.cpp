// The engine's own lists and invariants, over the regimes the runs meet: a dilute gas, a
// dense cluster, a gravity bed on the piston and the double cell. The neighbour list and
// the wall candidate lists are checked against brute force (every pair within the contact
// distance, every particle touching a wall or the divider), and System::check_invariants()
// after every step; each check is shown to fail on a corrupted state.
#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <utility>

#include "scenario/scenario.hpp"
#include "test_helpers.hpp"

namespace granseg {
// Test access to the engine's private state, to break one invariant at a time.
struct SystemTestAccess {
  static ParticleStore& store(System& s) { return s.p_; }
  static std::vector<std::uint8_t>& contact_flags(System& s) { return s.in_contact_; }
  static std::vector<std::uint32_t>& plate_side_bits(System& s) { return s.plate_side_bits_; }
  static std::size_t& touched_count(System& s, int block) { return s.scan_[static_cast<std::size_t>(block)].touched_count; }
  static std::vector<double>& due_travels(System& s) { return s.pair_due_; }
  static std::vector<double>& sort_clear_array(System& s) { return s.clear_sum_; }
};
}  // namespace granseg

using namespace granseg;
using namespace granseg::testing;

namespace {

struct Regime {
  const char* name;
  Config config;
  std::uint64_t steps, check_every;
};

Config base(std::int64_t n) {
  Config c;
  c.particles.count = n;
  c.run.progress_interval = 0;
  c.run.duration = 1.0;
  return c;
}

std::vector<Regime> regimes() {
  std::vector<Regime> r;
  r.push_back({"dilute_gas", base(300), 20000, 200});
  Config cluster = base(2500);  // a short cell at ~22 % packing, driven: many lasting contacts
  cluster.cell.length = 0.012;
  cluster.virtual_windows = {{"middle", 0.006, 0.004, 0.0, std::nullopt}};
  r.push_back({"cluster", cluster, 20000, 400});
  Config bed = base(600);  // falls onto the piston within 0.08 s and bounces there
  bed.cell.length = 0.030;
  bed.virtual_windows = {{"middle", 0.015, 0.012, 0.0, std::nullopt}};
  bed.gravity.vector = {9.81, 0.0, 0.0};
  r.push_back({"gravity_bed", bed, 60000, 1000});
  Config dbl = base(400);
  dbl.cell.kind = "double";
  dbl.drive.frequency = 25.0;
  r.push_back({"double_cell", dbl, 30000, 500});
  return r;
}

// Every pair within the contact distance 2R is in the neighbour list; every particle that
// touches a plane wall (within R, inside its extent) or the divider's solid part is a
// candidate of that wall.
void expect_lists_complete(const System& s, const char* regime) {
  const System::Positions p = s.positions();
  const std::size_t n = p.x.size();
  const double d0 = 2.0 * s.radius(), R = s.radius();
  std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
  const VerletList& list = s.neighbor_list();
  for (std::size_t k = 0; k < list.pairs(); ++k)
    listed.insert(std::minmax(list.first()[k], list.second()[k]));
  std::size_t close = 0;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = i + 1; j < n; ++j) {
      const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], dz = p.z[i] - p.z[j];
      if (dx * dx + dy * dy + dz * dz >= d0 * d0) continue;
      ++close;
      ASSERT_TRUE(listed.count({i, j})) << regime << ": pair " << i << "," << j << " in contact but not listed at step "
                                        << s.step_count();
    }
  const double* pos[3] = {p.x.data(), p.y.data(), p.z.data()};
  for (std::size_t k = 0; k < s.walls().size() + s.plates().size(); ++k) {
    const auto cand = s.wall_candidates(k);
    const std::set<std::uint32_t> candidates(cand.begin(), cand.end());
    for (std::uint32_t i = 0; i < n; ++i) {
      bool touches;
      if (k < s.walls().size()) {
        const PlaneWall& w = s.walls()[k];
        touches = w.at(s.time()).touches(pos[w.axis][i], pos[w.tangent_axis(0)][i], pos[w.tangent_axis(1)][i], R);
      } else {
        const DividerPlate& d = s.plates()[k - s.walls().size()];
        double cx, cz;
        const bool solid = d.closest_point(p.x[i], p.z[i], cx, cz);
        const double dx = p.x[i] - cx, dy = p.y[i] - d.closest_y(p.y[i]), dz = p.z[i] - cz;
        touches = solid && dx * dx + dy * dy + dz * dz < R * R;
      }
      if (touches) {
        ASSERT_TRUE(candidates.count(i)) << regime << ": particle " << i << " touches wall " << k
                                         << " but is not its candidate at step " << s.step_count();
      }
    }
  }
  (void)close;
}

}  // namespace

TEST(EngineLists, NeighbourAndWallListsHoldEveryContactAndInvariantsHoldInEveryRegime) {
  for (Regime& r : regimes()) {
    Scenario sc = build_scenario(r.config);
    System& s = *sc.system;
    const std::uint64_t builds0 = s.neighbor_list().builds();
    std::uint64_t contacts = 0;
    for (std::uint64_t k = 1; k <= r.steps; ++k) {
      s.step();
      ASSERT_NO_THROW(s.check_invariants()) << r.name;
      contacts = std::max<std::uint64_t>(contacts, s.ledger().contacts);
      if (k % r.check_every == 0) {
        expect_lists_complete(s, r.name);
        if (::testing::Test::HasFatalFailure()) return;
      }
    }
    // The checks are only worth something if the lists were rebuilt often and held contacts.
    EXPECT_GT(s.neighbor_list().builds() - builds0, 20u) << r.name;
    EXPECT_GT(contacts, 0u) << r.name;
  }
}

namespace {
System small_gas() {
  Config c = base(200);
  c.cell.kind = "double";
  Scenario sc = build_scenario(c);
  // Run on until block 0 holds a particle with a contact (a wall touch will do).
  for (int k = 0; k < 3000 || SystemTestAccess::touched_count(*sc.system, 0) == 0; ++k) sc.system->step();
  return std::move(*sc.system);
}

std::size_t particle_without_contact(System& s) {
  const auto& flags = SystemTestAccess::contact_flags(s);
  for (std::size_t i = 0; i < flags.size(); ++i)
    if (!flags[i]) return i;
  throw std::runtime_error("every particle has a contact");
}

void expect_broken(const System& s, const std::string& what) {
  try {
    s.check_invariants();
    ADD_FAILURE() << "check_invariants() missed: " << what;
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(EngineInvariants, HoldAfterStepsAndTripOnEachCorruption) {
  {
    System s = small_gas();
    EXPECT_NO_THROW(s.check_invariants());
    SystemTestAccess::store(s).fx[particle_without_contact(s)] = 1e-9;  // a stale sum
    expect_broken(s, "not +0.0, without a contact");
  }
  {
    // -0.0 equals 0.0, but the cell sort, which moves flagged entries only, would make it +0.0.
    System s = small_gas();
    SystemTestAccess::store(s).fy[particle_without_contact(s)] = -0.0;
    expect_broken(s, "current force or torque sum");
  }
  {
    System s = small_gas();
    std::vector<double>& clear = SystemTestAccess::sort_clear_array(s);
    ASSERT_FALSE(clear.empty()) << "the cell sort has run";
    clear[clear.size() / 2] = 1e-9;  // would be moved into a particle at the next sort
    expect_broken(s, "clear array");
  }
  {
    System s = small_gas();
    SystemTestAccess::store(s).tz_prev[particle_without_contact(s)] = -1e-12;
    expect_broken(s, "previous force or torque sum");
  }
  {
    System s = small_gas();
    SystemTestAccess::contact_flags(s)[particle_without_contact(s)] = 1;  // flagged, not listed
    expect_broken(s, "is 1 but the particle is not in its block's list");
  }
  {
    System s = small_gas();
    std::size_t& count = SystemTestAccess::touched_count(s, 0);
    ASSERT_GT(count, 0u) << "the test needs a particle with a contact";
    --count;  // a listed particle dropped
    expect_broken(s, "but the particle is not in its block's list");
  }
  {
    System s = small_gas();
    SystemTestAccess::plate_side_bits(s)[0] ^= 1u;
    expect_broken(s, "side flag of particle 0");
  }
  {
    System s = small_gas();
    SystemTestAccess::store(s).x[5] += 0.6 * s.neighbor_list().skin();
    expect_broken(s, "moved more than skin/2");
  }
  {
    // A listed pair put in contact, with a due travel that would keep the filter off it: in
    // a single cell dense enough for listed pairs, few enough for the gas's filter.
    Config c = base(600);
    c.cell.length = 0.03;
    c.virtual_windows = {{"middle", 0.015, 0.012, 0.0, std::nullopt}};
    Scenario sc = build_scenario(c);
    System& s = *sc.system;
    for (int step = 0; step < 200; ++step) s.step();
    ASSERT_NO_THROW(s.check_invariants());
    ASSERT_GT(s.neighbor_list().pairs(), 0u) << "the test needs a listed pair";
    ASSERT_LT(s.neighbor_list().pairs(), s.size()) << "the test needs the due travels (a gas)";
    const std::size_t k = s.neighbor_list().pairs() / 2;
    const std::uint32_t i = s.neighbor_list().first()[k], j = s.neighbor_list().second()[k];
    ParticleStore& p = SystemTestAccess::store(s);
    p.x[j] = p.x[i] + s.radius();
    p.y[j] = p.y[i];
    p.z[j] = p.z[i];
    SystemTestAccess::due_travels(s)[k] = 1.0;
    expect_broken(s, "touches but the pair filter would skip it");
  }
}
