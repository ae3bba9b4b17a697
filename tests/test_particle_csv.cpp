// State files: exact round trip, and clear errors for malformed input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/particle_csv.hpp"

using namespace granseg;

namespace {
std::filesystem::path write_tmp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("granseg_csv_" + name);
  std::ofstream(p) << text;
  return p;
}
std::string error_of(const std::string& text) {
  try {
    read_particle_csv(write_tmp("bad.csv", text));
  } catch (const InputFileError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ParticleCsv, RoundTripIsBitExact) {
  ParticleStore p = ParticleStore::spheres(0.5e-3, 4500);
  p.add({0.1 / 3.0, 1e-7, 0.0123456789012345678}, {-0.1, 1.0 / 7.0, 3e-300}, {12.5, -1.0 / 3.0, 0});
  p.add({0.02, 0.01, 0.005}, {0, 0, 0}, {0, 0, 1e10});
  const auto file = std::filesystem::temp_directory_path() / "granseg_csv_roundtrip.csv";
  write_particle_csv(file, p);
  const auto s = read_particle_csv(file);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].position.x, p.x[0]);
  EXPECT_EQ(s[0].position.z, p.z[0]);
  EXPECT_EQ(s[0].velocity.y, p.vy[0]);
  EXPECT_EQ(s[0].velocity.z, p.vz[0]);
  EXPECT_EQ(s[0].angular_velocity.y, p.wy[0]);
  EXPECT_EQ(s[1].angular_velocity.z, 1e10);
}

TEST(ParticleCsv, ErrorsNameTheProblem) {
  EXPECT_NE(error_of("").find("empty file"), std::string::npos);
  EXPECT_NE(error_of("x,y,z,vx,vy,vz,wx,wy\n").find("missing column 'wz'"), std::string::npos);
  EXPECT_NE(error_of("x,y,z,vx,vy,vz,wx,wy,wz\n1,2,3\n").find(":2: expected 9 fields"), std::string::npos);
  EXPECT_NE(error_of("x,y,z,vx,vy,vz,wx,wy,wz\n1,2,3,4,5,abc,7,8,9\n").find("'vz': 'abc'"), std::string::npos);
  EXPECT_NE(error_of("x,y,z,vx,vy,vz,wx,wy,wz\n1,2,3,4,5,nan,7,8,9\n").find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of("x,y,z,vx,vy,vz,wx,wy,wz\n").find("no particle rows"), std::string::npos);
}
