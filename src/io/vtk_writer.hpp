#pragma once
// Legacy-format VTK PolyData (ASCII) of the particles, which ParaView and VisIt read:
// points = centres, one vertex cell per particle, point data radius, velocity,
// angular_velocity, and the time in FIELD data. Rows in input order (by id).
#include <filesystem>

#include "core/particles.hpp"

namespace granseg {

void write_vtk_particles(const std::filesystem::path& file, const ParticleStore& p, double time);

}  // namespace granseg
