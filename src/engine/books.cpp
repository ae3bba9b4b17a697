// The books of a force evaluation: energy ledger, wall contact flags, onsets and plate
// crossings. Serial, and reads no particle arrays.
#include "engine/system.hpp"

#include <algorithm>

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;

// The energy ledger, wall contact flags and onsets; reads no particle arrays.
void System::keep_contact_books() {
  onsets_.clear();
  crossings_.clear();
  double elastic = 0.0, max_overlap = 0.0, dissipation = 0.0, wall_power = 0.0;
  std::uint64_t contacts = 0;
  // Sums in the order of the full walk (pairs of every block, then walls), as apply_contacts.
  for (const bool walls : {false, true}) {
    for (const BlockBuffers& buf : scan_) {
      const std::size_t from = walls ? buf.pair_records : 0, to = walls ? buf.books.size() : buf.pair_records;
      for (std::size_t r = from; r < to; ++r) {
        const ContactBookRecord& c = buf.books[r];
        elastic += c.elastic;
        max_overlap = std::max(max_overlap, c.delta);
        dissipation += c.dissipation;
        wall_power += c.wall_power;
      }
    }
  }
  for (const BlockBuffers& buf : scan_) {
    contacts += buf.books.size();
    for (const WallContactOnset& o : buf.onsets) note_wall_contact(o);
    for (const ContactRelease& r : buf.releases) wall_contact_bits_[r.i] &= ~(1u << r.wall);
    for (PlateCrossing c : buf.crossings) {
      const std::uint32_t i = c.id;
      plate_side_bits_[i] ^= 1u << c.plate;
      c.id = p_.id[i];
      crossings_.push_back(c);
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
