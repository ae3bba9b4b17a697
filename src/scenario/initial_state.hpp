#pragma once
// Initial states: a dilute random gas (paper 3.2.1: random non-overlapping positions, every
// particle at the same speed in a random direction, no rotation).
#include <cstddef>
#include <stdexcept>
#include <vector>

#include "core/rng.hpp"
#include "io/particle_csv.hpp"
#include "neighbor/verlet_list.hpp"

namespace granseg {

class PlacementError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Random sequential placement of `count` spheres of radius R with centres in `centres`
// (the region where a centre is at least R from every wall), no two closer than 2R.
// Throws PlacementError when a particle finds no free spot in many tries.
std::vector<ParticleState> random_gas(std::size_t count, double radius, const Box& centres, double speed, Rng& rng);

// Append to an existing list (one region at a time, e.g. one compartment after the other),
// keeping clear of the particles already placed.
void add_random_gas(std::vector<ParticleState>& out, std::size_t count, double radius, const Box& centres,
                    double speed, Rng& rng);

}  // namespace granseg
