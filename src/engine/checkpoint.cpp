// System::checkpoint: what a restored system needs to continue bitwise, validated as input.
#include "engine/system.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;

void System::checkpoint(StateArchive& a) {
  const auto n = static_cast<std::uint64_t>(p_.size());
  a.expect("system.particles", n);
  a.expect("system.dt", dt_);
  a.expect("system.radius", p_.radius);
  a.expect("system.mass", p_.mass);
  a.expect("system.walls", static_cast<std::uint64_t>(walls_.size() + plates_.size()));
  a.field("system.step", step_);
  std::uint8_t kick = kick_pending_ ? 1 : 0;
  a.field("system.kick_pending", kick);
  if (a.reading()) {
    if (kick > 1) throw CheckpointError("checkpoint: system.kick_pending is neither 0 nor 1");
    kick_pending_ = kick == 1;
  }
  p_.for_each_array([&](const char* name, std::vector<double>& v) { a.field(std::string("particles.") + name, v); });
  a.field("particles.id", p_.id);
  list_.checkpoint(a);
  a.field("walls.entry_start", wall_entry_start_);
  a.field("walls.entry_particle", wall_entry_particle_);
  a.field("walls.contact_bits", wall_contact_bits_);
  a.field("plates.side_bits", plate_side_bits_);
  a.field("contacts.in_contact", in_contact_);
  a.field("contacts.in_contact_prev", in_contact_prev_);
  a.field("ledger", ledger_);
  a.field("ledger.last_dissipation_rate", last_dissipation_rate_);
  a.field("ledger.last_wall_power", last_wall_power_);
  if (a.reading()) {
    // Every index must be in range and every array the right length: a checkpoint is input.
    bool sizes_ok = p_.id.size() == n && wall_contact_bits_.size() == n && plate_side_bits_.size() == n &&
                    in_contact_.size() == n &&
                    in_contact_prev_.size() == n;
    p_.for_each_array([&](const char*, std::vector<double>& v) { sizes_ok = sizes_ok && v.size() == n; });
    for (const auto& r : list_.reference_positions()) sizes_ok = sizes_ok && r.size() == n;
    if (!sizes_ok) throw CheckpointError("checkpoint: particle arrays of inconsistent length");
    const auto below = [](const std::vector<std::uint32_t>& v, std::uint64_t limit) {
      return std::all_of(v.begin(), v.end(), [&](std::uint32_t k) { return k < limit; });
    };
    const std::uint64_t nwalls = walls_.size() + plates_.size();
    if (!below(list_.first(), n) || !below(list_.second(), n) || !below(wall_entry_particle_, n) || !below(p_.id, n)) {
      throw CheckpointError("checkpoint: a particle or wall index out of range");
    }
    // One run of wall entries per wall, in order, covering the entry list.
    if (wall_entry_start_.size() != nwalls + 1 || wall_entry_start_.front() != 0 ||
        wall_entry_start_.back() != wall_entry_particle_.size() ||
        !std::is_sorted(wall_entry_start_.begin(), wall_entry_start_.end())) {
      throw CheckpointError("checkpoint: wall entry runs inconsistent with the entry list");
    }
    size_scan_scratch();
    const std::uint32_t wall_mask = nwalls >= 32 ? 0xffffffffu : ((1u << nwalls) - 1u);
    if (!std::all_of(wall_contact_bits_.begin(), wall_contact_bits_.end(),
                     [&](std::uint32_t b) { return (b & ~wall_mask) == 0; })) {
      throw CheckpointError("checkpoint: contact flags for walls that do not exist");
    }
    const auto is_flag = [](const std::vector<std::uint8_t>& v) {
      return std::all_of(v.begin(), v.end(), [](std::uint8_t f) { return f <= 1; });
    };
    if (!is_flag(in_contact_) || !is_flag(in_contact_prev_)) throw CheckpointError("checkpoint: contact flags not 0 or 1");
    if (const std::string problem = unflagged_sum_problem(); !problem.empty())
      throw CheckpointError("checkpoint: " + problem);
    touched_lists_from_flags();
    displacement_bound_ = std::numeric_limits<double>::infinity();  // not saved: the next step measures
    const std::uint32_t plate_mask = plates_.size() >= 32 ? 0xffffffffu : ((1u << plates_.size()) - 1u);
    if (!std::all_of(plate_side_bits_.begin(), plate_side_bits_.end(),
                     [&](std::uint32_t b) { return (b & ~plate_mask) == 0; })) {
      throw CheckpointError("checkpoint: side flags for plates that do not exist");
    }
    onsets_.clear();  // the onsets and crossings of the saved step were seen by the observers before the save
    crossings_.clear();
  }
}

}  // namespace granseg
