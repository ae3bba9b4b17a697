#include "measure/energy_budget.hpp"

#include <algorithm>

#include "engine/system.hpp"
#include "io/state_archive.hpp"

namespace granseg {

double EnergyBudget::balance(const System& s) {
  const EnergyLedger& l = s.ledger();
  return s.kinetic_translational() + s.kinetic_rotational() + l.elastic + s.potential_gravity() -
         (l.work_by_walls - l.dissipated);
}

void EnergyBudget::start(const System& s) {
  initial_balance_ = balance(s);
  max_overlap_since_row_ = s.ledger().max_overlap;
}

void EnergyBudget::after_step(const System& s) {
  max_overlap_since_row_ = std::max(max_overlap_since_row_, s.ledger().max_overlap);
}

void EnergyBudget::column_names(std::vector<std::string>& names) const {
  for (const char* n : {"kinetic_translational", "kinetic_rotational", "elastic", "potential_gravity",
                        "work_by_walls", "dissipated", "energy_balance_drift", "max_overlap_over_R", "contacts"})
    names.emplace_back(n);
}

void EnergyBudget::sample(const System& s, std::vector<double>& v) {
  const EnergyLedger& l = s.ledger();
  const double ke = s.kinetic_translational(), kr = s.kinetic_rotational(), pot = s.potential_gravity();
  v.push_back(ke);
  v.push_back(kr);
  v.push_back(l.elastic);
  v.push_back(pot);
  v.push_back(l.work_by_walls);
  v.push_back(l.dissipated);
  v.push_back(ke + kr + l.elastic + pot - (l.work_by_walls - l.dissipated) - initial_balance_);
  v.push_back(max_overlap_since_row_ / s.radius());
  v.push_back(static_cast<double>(l.contacts));
  max_overlap_since_row_ = 0.0;
}

void EnergyBudget::checkpoint(StateArchive& a) {
  a.field("energy_budget.initial_balance", initial_balance_);
  a.field("energy_budget.max_overlap_since_row", max_overlap_since_row_);
}

}  // namespace granseg
