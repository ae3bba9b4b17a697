#pragma once
// Particle state files: x,y,z,vx,vy,vz,wx,wy,wz, one row per particle (SI units). The same
// format is written as final_state.csv and read as particles.initial_state.
#include <filesystem>
#include <istream>
#include <string>
#include <stdexcept>
#include <vector>

#include "core/particles.hpp"
#include "core/vec3.hpp"

namespace granseg {

struct ParticleState {
  Vec3 position, velocity, angular_velocity;
};

class InputFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws InputFileError naming the file, the line and the problem.
std::vector<ParticleState> read_particle_csv(const std::filesystem::path& file);
// The same from a stream; `name` stands for the file in messages.
std::vector<ParticleState> parse_particle_csv(std::istream& in, const std::string& name);

// Rows in the particles' input order (by id), with 17 significant digits so a file read back
// reproduces the state bit for bit.
void write_particle_csv(const std::filesystem::path& file, const ParticleStore& p);

}  // namespace granseg
