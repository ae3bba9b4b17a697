// System::check_invariants: what the sparse sums and the lists rest on, checked.
#include "engine/system.hpp"

#include <algorithm>
#include <bit>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/engine_parallel.hpp"

namespace granseg {

using engine_detail::block_of;

// The cell sort moves only the flagged entries of the sums (sort_by_cell): every other entry,
// and every entry of its clear array, must be +0.0 to the bit.
std::string System::unflagged_sum_problem() const {
  const std::size_t n = p_.size();
  const auto zero = [](double v) { return std::bit_cast<std::uint64_t>(v) == 0; };
  const auto sparse = [&](const std::vector<std::uint8_t>& flags, std::initializer_list<const std::vector<double>*> sums,
                          const char* which) -> std::string {
    for (const std::vector<double>* a : sums)
      for (std::size_t i = 0; i < n; ++i)
        if (!flags[i] && !zero((*a)[i]))
          return std::string(which) + " force or torque sum of particle " + std::to_string(i) + " is " +
                 std::to_string((*a)[i]) + ", not +0.0, without a contact";
    return {};
  };
  std::string problem = sparse(in_contact_, {&p_.fx, &p_.fy, &p_.fz, &p_.tx, &p_.ty, &p_.tz}, "current");
  if (problem.empty())
    problem = sparse(in_contact_prev_, {&p_.fx_prev, &p_.fy_prev, &p_.fz_prev, &p_.tx_prev, &p_.ty_prev, &p_.tz_prev},
                     "previous");
  if (problem.empty() && !std::all_of(clear_sum_.begin(), clear_sum_.end(), zero))
    problem = "the cell sort's clear array holds a value other than +0.0";
  return problem;
}

void System::check_invariants() const {
  const std::size_t n = p_.size();
  const auto fail = [&](const std::string& what) {
    throw std::logic_error("System invariant broken at step " + std::to_string(step_) + ": " + what);
  };
  const auto check_lists = [&](const std::vector<std::uint8_t>& flags, bool prev, const char* which) {
    if (flags.size() != n) fail(std::string(which) + " flags of the wrong length");
    std::vector<std::uint8_t> listed(n, 0);
    for (int b = 0; b < blocks_; ++b) {
      std::size_t lo, hi;
      block_of(n, b, blocks_, lo, hi);
      const BlockBuffers& buf = scan_[static_cast<std::size_t>(b)];
      const std::size_t count = prev ? buf.touched_prev_count : buf.touched_count;
      const std::vector<std::uint32_t>& list = prev ? buf.touched_prev : buf.touched;
      for (std::size_t k = 0; k < count; ++k) {
        const std::uint32_t i = list[k];
        if (i < lo || i >= hi)
          fail(std::string(which) + " list of block " + std::to_string(b) + " holds particle " + std::to_string(i) +
               " of another block");
        if (listed[i]++) fail(std::string(which) + " list holds particle " + std::to_string(i) + " twice");
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (flags[i] > 1) fail(std::string(which) + " flag of particle " + std::to_string(i) + " is neither 0 nor 1");
      if (flags[i] != listed[i])
        fail(std::string(which) + " flag of particle " + std::to_string(i) + " is " + std::to_string(flags[i]) +
             " but the particle is " + (listed[i] ? "" : "not ") + "in its block's list");
    }
  };
  check_lists(in_contact_, false, "contact");
  check_lists(in_contact_prev_, true, "previous contact");
  if (const std::string problem = unflagged_sum_problem(); !problem.empty()) fail(problem);
  for (std::size_t k = 0; k < plates_.size(); ++k)
    for (std::size_t i = 0; i < n; ++i)
      if (plates_[k].upper_side(p_.y[i]) != (((plate_side_bits_[i] >> k) & 1u) != 0))
        fail("the side flag of particle " + std::to_string(i) + " for plate '" + plates_[k].name +
             "' disagrees with its centre");
  // The blocks own the pairs of their particles as one stretch of the list, and apply's order
  // rests on first < second: the list must be sorted by first.
  const auto& first = list_.first();
  const auto& second = list_.second();
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (!(first[k] < second[k]))
      fail("listed pair " + std::to_string(k) + " has first " + std::to_string(first[k]) + " not below second " +
           std::to_string(second[k]));
    if (k > 0 && first[k] < first[k - 1]) fail("the neighbour list is not sorted by first at pair " + std::to_string(k));
  }
  // The pair filter skips a listed pair until the travel reaches its due travel; a pair it
  // would skip now must be apart (in the dense mode every pair is tested).
  if (!packs_positions()) {
    if (pair_due_.size() != first.size()) fail("due travels and listed pairs of different lengths");
    const double d0 = 2.0 * p_.radius;
    for (std::size_t k = 0; k < first.size(); ++k) {
      if (pair_due_[k] <= travel_) continue;
      const std::uint32_t i = first[k], j = second[k];
      const double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j], dz = p_.z[i] - p_.z[j];
      if (dx * dx + dy * dy + dz * dz < d0 * d0)
        fail("listed pair " + std::to_string(k) + " touches but the pair filter would skip it (due travel " +
             std::to_string(pair_due_[k]) + " m above " + std::to_string(travel_) + " m)");
    }
  }
  const auto& ref = list_.reference_positions();
  const double half_skin2 = 0.25 * list_.skin() * list_.skin();
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = p_.x[i] - ref[0][i], dy = p_.y[i] - ref[1][i], dz = p_.z[i] - ref[2][i];
    if (dx * dx + dy * dy + dz * dz > half_skin2)
      fail("particle " + std::to_string(i) + " moved more than skin/2 since the neighbour list was built");
  }
}

}  // namespace granseg
