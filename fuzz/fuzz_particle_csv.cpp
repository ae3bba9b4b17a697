// The initial-state CSV reader on arbitrary bytes: states or InputFileError, nothing else.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "io/particle_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    for (const auto& p : granseg::parse_particle_csv(in, "fuzz.csv")) {
      if (!std::isfinite(p.position.x + p.position.y + p.position.z + p.velocity.x + p.velocity.y + p.velocity.z +
                         p.angular_velocity.x + p.angular_velocity.y + p.angular_velocity.z)) {
        __builtin_trap();  // the reader promises finite values
      }
    }
  } catch (const granseg::InputFileError&) {
  }
  return 0;
}
