// The books of a force evaluation: energy ledger, wall contact flags, onsets and plate
// crossings. Serial, and reads no particle arrays.
#include "engine/system.hpp"

#include <algorithm>

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;

// The energy ledger, wall contact flags and onsets; reads no particle arrays. Every sum runs
// in one order whatever the blocks: the pairs in list order (block after block), then the
// wall entries in entry order (wall by wall, and within a wall block after block); onsets and
// plate crossings are listed in that entry order too.
void System::keep_contact_books() {
  onsets_.clear();
  crossings_.clear();
  double elastic = 0.0, max_overlap = 0.0, dissipation = 0.0, wall_power = 0.0;
  std::uint64_t contacts = 0;
  const auto add = [&](const ContactColumns& c, std::size_t r, double k) {
    elastic += 0.5 * k * c.delta[r] * c.delta[r];
    max_overlap = std::max(max_overlap, c.delta[r]);
    dissipation += c.dissipation[r];
  };
  for (const BlockBuffers& buf : scan_) {
    for (std::size_t r = 0; r < buf.pairs.size; ++r) add(buf.pairs, r, pair_law_.k);
    contacts += buf.pairs.size + buf.walls.size;
  }
  const std::size_t nwalls = walls_.size() + plates_.size();
  for (std::size_t k = 0; k < nwalls; ++k) {
    for (const BlockBuffers& buf : scan_) {
      for (std::size_t r = buf.wall_start[k]; r < buf.wall_start[k + 1]; ++r) {
        add(buf.walls, r, wall_law_.k);
        wall_power += buf.walls.wall_power[r];
      }
    }
  }
  for (const BlockBuffers& buf : scan_)
    for (const ContactRelease& r : buf.releases) wall_contact_bits_[r.i] &= ~(1u << r.wall);
  // Each block lists its onsets and crossings wall by wall: merged wall-major.
  std::vector<std::size_t>& onset_at = onset_cursor_;
  std::vector<std::size_t>& crossing_at = crossing_cursor_;
  onset_at.assign(scan_.size(), 0);
  crossing_at.assign(scan_.size(), 0);
  for (std::uint32_t k = 0; k < nwalls; ++k) {
    for (std::size_t b = 0; b < scan_.size(); ++b) {
      const BlockBuffers& buf = scan_[b];
      for (; onset_at[b] < buf.onsets.size() && buf.onsets[onset_at[b]].wall == k; ++onset_at[b])
        note_wall_contact(buf.onsets[onset_at[b]]);
      if (k < walls_.size()) continue;
      for (; crossing_at[b] < buf.crossings.size() && buf.crossings[crossing_at[b]].plate + walls_.size() == k;
           ++crossing_at[b]) {
        PlateCrossing c = buf.crossings[crossing_at[b]];
        const std::uint32_t i = c.id;
        plate_side_bits_[i] ^= 1u << c.plate;
        c.id = p_.id[i];
        crossings_.push_back(c);
      }
    }
  }
  // Trapezoidal integration of the power terms over the step that led here.
  if (step_ > 0) {
    ledger_.dissipated += 0.5 * dt_ * (last_dissipation_rate_ + dissipation);
    ledger_.work_by_walls += 0.5 * dt_ * (last_wall_power_ + wall_power);
  }
  last_dissipation_rate_ = dissipation;
  last_wall_power_ = wall_power;
  ledger_.elastic = elastic;
  ledger_.max_overlap = max_overlap;
  ledger_.contacts = contacts;
}

void System::note_wall_contact(const WallContactOnset& o) {
  wall_contact_bits_[o.particle] |= 1u << o.wall;
  onsets_.push_back(o);
}

}  // namespace granseg
