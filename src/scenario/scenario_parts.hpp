#pragma once
// Pieces every cell builder uses: materials, initial states, the standard observers.
#include <filesystem>
#include <memory>
#include <vector>

#include "scenario/initial_state.hpp"
#include "scenario/scenario.hpp"

namespace granseg {

ContactMaterial material_of(const ContactMaterialConfig& c);

// Particles, materials, gravity, dt and skin from the config; walls and domain are the cell's.
SystemSetup base_setup(const Config& c);

// The initial state: read from particles.initial_state (its row count must equal
// particles.count), or a random gas with counts[k] particles in regions[k].
std::vector<ParticleState> initial_state(const Config& c, const std::vector<Box>& regions,
                                         const std::vector<std::size_t>& counts);

// The scenario with its system: the state checked against the walls (check_inside) and for
// overlaps the containment guard would stop at (pairs and walls), and put
// into the setup's particles, run length and steady interval from the config. The cell then
// adds its own observers and calls add_standard_observers.
Scenario make_scenario(const Config& c, SystemSetup setup, const std::vector<ParticleState>& state);

// Refuse a particle centre on the far side of any wall plane (within its extent) or inside a
// thick divider's solid.
void check_inside(const std::vector<ParticleState>& state, const std::vector<PlaneWall>& walls,
                  const std::vector<DividerPlate>& plates);

// Energy budget (first), then after the cell's own observers: density profile, containment
// guard, snapshots, time series (with the cell's extra columns, which must be observers
// already in sc.observers) and progress. sc.steady must be set.
void add_standard_observers(Scenario& sc, const Config& c, const std::filesystem::path& out_dir,
                            std::vector<TimeSeriesColumns*> cell_columns);

}  // namespace granseg
