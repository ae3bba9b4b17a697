#pragma once
// The simulated system and its time step: the only hot loop of granseg.
//
// Integration: velocity Verlet (kick-drift-kick) for translation and rotation. The forces at
// t+dt are evaluated from positions at t+dt and the half-step velocities v(t+dt/2), w(t+dt/2)
// (the velocity-dependent dashpot and tangential forces use those), as LAMMPS does.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "contact/spring_dashpot.hpp"
#include "core/particles.hpp"
#include "core/vec3.hpp"
#include "engine/observer.hpp"
#include "io/state_archive.hpp"
#include "geometry/divider_plate.hpp"
#include "geometry/plane_wall.hpp"
#include "neighbor/verlet_list.hpp"

namespace granseg {

// A particle-wall contact that began in the last step (one per collision).
struct WallContactOnset {
  std::uint32_t particle;
  std::uint32_t wall;
  double px, py, pz;  // contact point: the centre's projection on the wall
};

// A centre that passed from one side of a divider plate's plane to the other in the last
// step; whether it passed through the opening is for the observers to judge (the containment
// guard fails the run if not, the compartment counter counts it).
struct PlateCrossing {
  std::uint32_t id;     // the particle's id (ParticleStore::id), not its store index
  std::uint32_t plate;  // index into System::plates()
  bool to_upper;        // now on the upper side (DividerPlate::upper_side)
  double x, y, z;       // the centre after the step
};

// Energy bookkeeping, integrated alongside the motion (trapezoidal rule over steps).
struct EnergyLedger {
  double work_by_walls = 0.0;  // work done on the particles by the walls [J]
  double dissipated = 0.0;     // energy lost in contacts (normal dashpot + friction) [J]
  double elastic = 0.0;        // sum of k delta^2 / 2 over current contacts [J]
  double max_overlap = 0.0;    // largest overlap in the last force evaluation [m]
  std::uint64_t contacts = 0;  // pair + wall contacts in the last force evaluation
};

// The rows of a block's contacts as raw pointers (i, j, force, torque), for the loops of the
// engine that take restrict-qualified parameters.
struct ContactRowPointers {
  const std::uint32_t *i, *j;
  const double *fx, *fy, *fz, *tx, *ty, *tz;
};

struct SystemSetup {
  ParticleStore particles;
  std::vector<PlaneWall> walls;
  std::vector<DividerPlate> plates;  // static; they count as walls walls.size() + k
  ContactMaterial pair_material;
  ContactMaterial wall_material;
  LeverArm lever_arm = LeverArm::kRadius;
  Vec3 gravity;
  double dt = 0.0;
  double skin = 0.0;
  Box domain;  // where particles can be (for the cell grid)
  int threads = 1;  // OpenMP threads for the step; results do not depend on it
};

class System {
 public:
  static constexpr std::size_t kMaxWalls = 32;  // planes + plates; contact flags are bits of a uint32

  explicit System(SystemSetup setup);
  friend struct SystemTestAccess;  // tests corrupt the private state to see check_invariants() fail

  void step();
  // Advance by n steps, calling every observer after each.
  void advance(std::uint64_t n, std::span<Observer* const> observers);

  // The engine leaves the closing half kick of each step pending (the next step's drift does
  // it in the same pass over memory), so its own velocity arrays lag half a kick behind the
  // current time between steps. Readers therefore choose what they get:
  //   positions(): the current positions, exact, no copy (observers that run every step);
  //   raw_state(): positions and the velocity arrays as stored (half a kick behind while a
  //     kick is pending): only for checks that hold either way, such as finiteness;
  //   snapshot(): a copy of the state at the current time with full-step velocities, which
  //     cannot go stale or be read half-kicked.
  // Particles are renumbered (sorted by cell) at every list rebuild; id follows a particle.
  struct Positions {
    std::span<const double> x, y, z;
    std::span<const std::uint32_t> id;
  };
  Positions positions() const { return {p_.x, p_.y, p_.z, p_.id}; }
  struct RawState {
    std::span<const double> x, y, z, vx, vy, vz, wx, wy, wz;
    std::span<const std::uint32_t> id;
  };
  RawState raw_state() const { return {p_.x, p_.y, p_.z, p_.vx, p_.vy, p_.vz, p_.wx, p_.wy, p_.wz, p_.id}; }
  ParticleStore snapshot() const;
  // The store for a change made from outside (an initial state, a test's corruption): the
  // pending kick is completed first; call refresh() after the change.
  ParticleStore& edit_particles();
  std::size_t size() const { return p_.size(); }
  double radius() const { return p_.radius; }
  const std::vector<PlaneWall>& walls() const { return walls_; }
  const std::vector<DividerPlate>& plates() const { return plates_; }
  const SpringDashpot& pair_law() const { return pair_law_; }
  const SpringDashpot& wall_law() const { return wall_law_; }
  const Vec3& gravity() const { return gravity_; }
  double dt() const { return dt_; }
  double time() const { return static_cast<double>(step_) * dt_; }
  std::uint64_t step_count() const { return step_; }
  const EnergyLedger& ledger() const { return ledger_; }
  const VerletList& neighbor_list() const { return list_; }
  std::span<const WallContactOnset> wall_onsets() const { return onsets_; }
  std::span<const PlateCrossing> plate_crossings() const { return crossings_; }
  // The index of the wall (plate) called `name` in walls() (plates()); throws
  // std::out_of_range if there is none.
  std::uint32_t wall_index(const std::string& name) const;
  std::uint32_t plate_index(const std::string& name) const;

  // The particles that are candidates of wall k (planes, then plates) until the next rebuild:
  // every particle that can touch wall k before then is one.
  std::span<const std::uint32_t> wall_candidates(std::size_t k) const {
    return std::span<const std::uint32_t>(wall_entry_particle_).subspan(wall_entry_start_[k],
                                                                         wall_entry_start_[k + 1] - wall_entry_start_[k]);
  }

  // The invariants the engine's speed rests on, checked at the end of a step; throws
  // std::logic_error naming the first one broken:
  //   - the contact flags are 0 or 1, and each block's touched lists hold exactly the flagged
  //     particles of the block, each once (last evaluation and the one before);
  //   - the force and torque sums are +0.0 to the bit wherever the matching flag is 0, and so
  //     is the cell sort's clear array (the sparse sums: a stale entry would be kicked into a
  //     particle without a contact; the cell sort moves the flagged entries only);
  //   - every particle's plate side flags say which side of each plate its centre is on;
  //   - the neighbour list is sorted by its first particle, and first < second in each pair;
  //   - no listed pair that the gas's pair filter would skip (its due travel above travel_)
  //     touches;
  //   - no particle has moved more than skin/2 since the neighbour list was built.
  // Built with GRANSEG_CHECK_INVARIANTS (the sanitizer build), step() calls it every step.
  void check_invariants() const;
  // Empty, or what breaks the rule the cell sort rests on: a sum without its contact flag
  // (or the sort's clear array) other than +0.0. Checked at a checkpoint's restore too.
  std::string unflagged_sum_problem() const;

  // Energies of the current state (full-step velocities) [J].
  double kinetic_translational() const;
  double kinetic_rotational() const;
  double potential_gravity() const;  // -m g.r summed, zero at the origin

  // Re-evaluate forces after the particle state was changed from outside (initial state).
  void refresh();

  // Saves or restores (as the archive says) everything the next steps depend on: particles with
  // their last two force evaluations, the pending half kick, the step, the neighbour and wall
  // candidate lists (their order fixes the order of force additions), the wall contact flags
  // (collision onsets) and the energy ledger. A restored system continues bitwise as the saved
  // one would have; it must have been built from the same config.
  void checkpoint(StateArchive& archive);

 private:
  // The parts of a step, each in the file named after it under src/engine/:
  //   drift.cpp        kick_drift, kick, largest_displacement2 (velocity Verlet, sparse sums)
  //   list_upkeep.cpp  rebuild_lists, sort_by_cell, touched_lists_from_flags
  //   scan_pairs.cpp   scan_pairs      scan_walls.cpp  scan_walls (planes and plates)
  //   apply.cpp        apply_contacts
  //   books.cpp        keep_contact_books (ledger, wall flags, onsets, plate crossings)
  //   checkpoint.cpp, invariants.cpp; system.cpp holds step() that calls them in order.
  //
  // The particles are split into blocks_ contiguous blocks, the unit of parallel work: a
  // thread takes whole blocks, and results depend on the blocks only, never on the threads.
  // On block b: v += (m g + F) dt/2m, x += v dt, w += T dt/2I (F, T: the contact sums in the
  // *_prev arrays after the swap), and clears the sums of the evaluation before for the next
  // one; returns the block's largest squared speed.
  double kick_drift(int b, bool pending);
  double largest_displacement2(int b) const;  // block b, from the list's reference positions
  void swap_force_arrays();
  void kick(ParticleStore& p) const;  // v += (m g + F) dt/2m, w += T dt/2I, on p (p_ or a copy of it)
  void rebuild_lists();
  void sort_by_cell();
  void compute_forces();  // a whole evaluation outside step(), into cleared buffers (refresh)
  // With more listed pairs than particles (a dense bed), the pair filter reads the positions
  // as one 32-byte row per particle (pos4_: x, y, z, 0), packed for each evaluation: one load
  // per particle instead of three gathers. A dilute gas, with few pairs, skips the packing.
  bool packs_positions() const { return list_.pairs() > p_.size(); }
  void pack_positions(int b);  // block b's rows of pos4_
  void scan_contacts(int b, bool packed, double travel);
  // The contacts found by the force scan of one block, one array per value: the vector
  // kernels write them in place, apply and the books read them in order. Force and torque
  // act on i (a pair's j gets -F and the same torque). Onsets (rare) and releases of wall
  // contacts are listed apart.
  struct ContactColumns {
    std::vector<std::uint32_t> i, j;  // j: pairs only
    std::vector<double> fx, fy, fz, tx, ty, tz, delta, dissipation, wall_power;  // wall_power: walls only
    std::size_t size = 0;
    std::size_t room = 0;  // rows every array holds: they are sized by reserve_rows only
    ContactRowPointers view() const {
      return {i.data(), j.data(), fx.data(), fy.data(), fz.data(), tx.data(), ty.data(), tz.data()};
    }
    void reserve_rows(std::size_t n) {  // room for n rows (kernels write without a check)
      if (n <= room) return;  // called per wall and step: one test, not eleven
      for (auto* v : {&i, &j}) v->resize(n);
      for (auto* v : {&fx, &fy, &fz, &tx, &ty, &tz, &delta, &dissipation, &wall_power}) v->resize(n);
      room = n;
    }
  };
  struct ContactRelease {
    std::uint32_t i, wall;
  };
  // One per block, reused every step, on its own cache lines (no false sharing). A block owns
  // a contiguous range of particles, and with them the listed pairs whose first particle is
  // one of them (the list is sorted by first, and first < second) and their wall entries.
  struct alignas(64) BlockBuffers {
    ContactColumns pairs;  // the block's pair contacts, in list order
    // The rows of `pairs` whose second particle belongs to a later block, which adds -F there
    // before its own pairs: every particle so receives its pair forces in list order.
    std::vector<std::uint32_t> spill;
    std::size_t spill_count = 0;
    ContactColumns walls;                   // wall and plate contacts, wall by wall, in entry order
    std::vector<std::size_t> wall_start;    // wall k's rows: [wall_start[k], wall_start[k + 1])
    std::vector<WallContactOnset> onsets;   // wall by wall, in entry order
    std::vector<ContactRelease> releases;
    std::vector<PlateCrossing> crossings;  // id holds the store index until the books
    std::vector<std::uint32_t> wall_hits;  // scratch of scan_walls: the entries that pass its filter
    std::vector<std::uint32_t> pair_hits;  // scratch of scan_pairs: the listed pairs that touch
    std::vector<std::uint32_t> pair_due_list;  // scratch of scan_pairs: the listed pairs it tests
    ContactColumns wall_scratch;           // scratch of scan_walls: one plane's filtered entries
    std::vector<std::uint8_t> touching;    // with it: whether the entry touches
    // The particles of the block with a contact in the last evaluation (touched) and
    // in the one before (touched_prev), each once: where the sparse contact sums are nonzero.
    std::vector<std::uint32_t> touched, touched_prev;
    std::size_t touched_count = 0, touched_prev_count = 0;
  };
  // The block's pairs are the listed pairs [begin, end); particle_end: the end of its particles;
  // packed: pos4_ holds the current positions; travel: travel_ at this evaluation. Writes the
  // block's stretch of pair_due_.
  void scan_pairs(std::size_t begin, std::size_t end, std::uint32_t particle_end, bool packed, double travel,
                  BlockBuffers& out);
  void scan_walls(std::size_t particle_begin, std::size_t particle_end, BlockBuffers& out) const;
  void apply_contacts(int b);
  void keep_contact_books();
  void touched_lists_from_flags();
  void size_scan_scratch();
  void note_wall_contact(const WallContactOnset& onset);

  ParticleStore p_;
  bool kick_pending_ = false;  // the closing half kick of the last step is not yet in p_
  std::vector<PlaneWall> walls_;
  std::vector<DividerPlate> plates_;
  SpringDashpot pair_law_, wall_law_;
  LeverArmRule pair_arm_, wall_arm_;
  Vec3 gravity_;
  double dt_;
  std::uint64_t step_ = 0;
  VerletList list_;
  // Wall candidates, rebuilt with the list: the particles of wall k (planes, then plates) are
  // wall_entry_particle_[wall_entry_start_[k] .. wall_entry_start_[k + 1]).
  std::vector<std::uint32_t> wall_entry_start_, wall_entry_particle_;
  // Room for every (wall, particle) pair, kept between rebuilds: (walls + plates) x N entries,
  // 36 bytes per particle for the double cell's nine.
  std::vector<std::uint32_t> wall_entry_scratch_;
  int threads_ = 1;
  int blocks_ = 1;  // = threads_
  std::vector<BlockBuffers> scan_;  // one per block
  std::vector<std::size_t> onset_cursor_, crossing_cursor_;  // scratch of keep_contact_books
  // 1 for the particles with a contact in the last evaluation (in_contact_) and the one
  // before (in_contact_prev_); swapped with the force arrays.
  std::vector<std::uint8_t> in_contact_, in_contact_prev_;
  std::vector<double> pos4_;        // x, y, z, 0 per particle, when packs_positions(), from rows4()
  // pos4_'s rows start on 32 bytes, so that no row straddles two cache lines.
  template <class T>
  static T* on_32_bytes(T* p) {
    return reinterpret_cast<T*>((reinterpret_cast<std::uintptr_t>(p) + 31) & ~std::uintptr_t{31});
  }
  double* rows4() { return on_32_bytes(pos4_.data()); }
  const double* rows4() const { return on_32_bytes(pos4_.data()); }
  std::vector<double> block_max_;   // per-block largest squared speed of the drift
  std::vector<double> block_disp_;  // per-block largest squared displacement, when measured
  // An upper bound on every particle's displacement since the list was built [m]; unknown
  // (infinite) after a restore, so the first step measures.
  double displacement_bound_ = 0.0;
  // The same per-step bound dt vmax summed since the list was built, never reset to a
  // measurement: no particle moved more than travel_(t') - travel_(t) between two evaluations.
  double travel_ = 0.0;
  // Per listed pair, the travel_ below which it cannot touch: the pair filter skips it until
  // then (each of the two moved less than half its gap at its last test). 0 after a rebuild:
  // every pair is tested. The pairs touching are exactly those the full test finds.
  std::vector<double> pair_due_;
  std::vector<std::uint32_t> order_, sort_scratch_u32_;  // scratch of sort_by_cell
  std::vector<double> sort_scratch_;
  std::vector<std::uint8_t> sort_scratch_u8_;
  std::vector<std::uint32_t> new_index_, flagged_;  // of sort_by_cell: where each particle goes; the flagged
  std::vector<double> clear_sum_;                    // of sort_by_cell: all +0.0 between sorts
  std::vector<std::uint32_t> wall_contact_bits_, wall_contact_bits_scratch_;
  std::vector<WallContactOnset> onsets_;
  // Bit k: the particle's centre is on the upper side of plate k (as of the last evaluation
  // for particles within R of the plate; the others cannot have crossed since).
  std::vector<std::uint32_t> plate_side_bits_;
  std::vector<PlateCrossing> crossings_;
  EnergyLedger ledger_;
  double last_dissipation_rate_ = 0.0, last_wall_power_ = 0.0;
};

}  // namespace granseg
