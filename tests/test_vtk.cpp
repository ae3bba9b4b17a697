// VTK snapshots: the file read back by an independent parser gives the exact state, and the
// snapshot observer writes at t = 0, every N steps and at the end, with a matching index.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "io/vtk_writer.hpp"
#include "measure/snapshot_writer.hpp"
#include "test_helpers.hpp"

using namespace granseg;

namespace {

// A deliberately small reader of the legacy layout the writer promises, so the test checks
// the file format itself rather than the writer's own idea of it.
struct VtkFile {
  std::vector<std::string> header;  // first four lines
  std::string field_line, time_line;
  double time = 0.0;
  std::string points_line, vertices_line;
  std::vector<std::array<double, 3>> points;
  std::vector<std::string> vertices;
  std::string point_data_line, scalars_line, lookup_line;
  std::vector<double> radius;
  std::map<std::string, std::vector<std::array<double, 3>>> vectors;
  std::vector<std::string> vector_order;
};

std::vector<std::string> lines_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::array<double, 3> triple(const std::string& line) {
  std::istringstream ss(line);
  std::string a, b, c, extra;
  ss >> a >> b >> c;
  EXPECT_FALSE(ss >> extra) << "more than three values in '" << line << "'";
  return {std::stod(a), std::stod(b), std::stod(c)};
}

std::size_t count_of(const std::string& line, const std::string& keyword) {
  std::istringstream ss(line);
  std::string kw;
  std::size_t n = 0;
  ss >> kw >> n;
  EXPECT_EQ(kw, keyword) << line;
  return n;
}

VtkFile parse_vtk(const std::filesystem::path& file) {
  const auto l = lines_of(file);
  VtkFile v;
  std::size_t k = 0;
  auto next = [&]() -> std::string {
    if (k >= l.size()) {
      ADD_FAILURE() << file << ": ends early";
      return "";
    }
    return l[k++];
  };
  for (int i = 0; i < 4; ++i) v.header.push_back(next());
  v.field_line = next();
  v.time_line = next();
  v.time = std::stod(next());
  v.points_line = next();
  const std::size_t n = count_of(v.points_line, "POINTS");
  for (std::size_t i = 0; i < n; ++i) v.points.push_back(triple(next()));
  v.vertices_line = next();
  const std::size_t nv = count_of(v.vertices_line, "VERTICES");
  for (std::size_t i = 0; i < nv; ++i) v.vertices.push_back(next());
  v.point_data_line = next();
  const std::size_t np = count_of(v.point_data_line, "POINT_DATA");
  v.scalars_line = next();
  v.lookup_line = next();
  for (std::size_t i = 0; i < np; ++i) v.radius.push_back(std::stod(next()));
  while (k < l.size()) {
    const std::string line = next();
    if (line.empty()) continue;
    std::istringstream ss(line);
    std::string kw, name, type;
    ss >> kw >> name >> type;
    EXPECT_EQ(kw, "VECTORS") << line;
    EXPECT_EQ(type, "double") << line;
    v.vector_order.push_back(name);
    auto& data = v.vectors[name];
    for (std::size_t i = 0; i < np; ++i) data.push_back(triple(next()));
  }
  return v;
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("granseg_vtk_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(VtkWriter, FileReadsBackExactly) {
  ParticleStore p = ParticleStore::spheres(0.5e-3, 4500);
  p.add({0.1 / 3.0, 1e-7, 0.0123456789012345678}, {-0.1, 1.0 / 7.0, 3e-300}, {12.5, -1.0 / 3.0, 0});
  p.add({0.02, 0.01, 0.005}, {0, 0, 0}, {0, 0, 1e10});
  p.add({-2.0 / 3.0, 5e-3, -1e-9}, {7.0, -2.5e-5, 1.0 / 3.0}, {-4.0, 0.25, 1.0 / 9.0});
  const auto dir = fresh_dir("exact");
  const auto file = dir / "state.vtk";
  const double t = 1.0 / 3.0;
  write_vtk_particles(file, p, t);

  const auto v = parse_vtk(file);
  ASSERT_EQ(v.header.size(), 4u);
  EXPECT_EQ(v.header[0], "# vtk DataFile Version 3.0");
  EXPECT_NE(v.header[1].find("granseg t="), std::string::npos);
  EXPECT_EQ(v.header[2], "ASCII");
  EXPECT_EQ(v.header[3], "DATASET POLYDATA");
  EXPECT_EQ(v.field_line, "FIELD FieldData 1");
  EXPECT_EQ(v.time_line, "TIME 1 1 double");
  EXPECT_EQ(v.time, t);
  EXPECT_EQ(v.points_line, "POINTS 3 double");
  ASSERT_EQ(v.points.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(v.points[i][0], p.x[i]) << i;
    EXPECT_EQ(v.points[i][1], p.y[i]) << i;
    EXPECT_EQ(v.points[i][2], p.z[i]) << i;
  }
  EXPECT_EQ(v.vertices_line, "VERTICES 3 6");
  EXPECT_EQ(v.vertices, (std::vector<std::string>{"1 0", "1 1", "1 2"}));
  EXPECT_EQ(v.point_data_line, "POINT_DATA 3");
  EXPECT_EQ(v.scalars_line, "SCALARS radius double 1");
  EXPECT_EQ(v.lookup_line, "LOOKUP_TABLE default");
  EXPECT_EQ(v.radius, (std::vector<double>{0.5e-3, 0.5e-3, 0.5e-3}));
  EXPECT_EQ(v.vector_order, (std::vector<std::string>{"velocity", "angular_velocity"}));
  const auto& vel = v.vectors.at("velocity");
  const auto& omega = v.vectors.at("angular_velocity");
  ASSERT_EQ(vel.size(), 3u);
  ASSERT_EQ(omega.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(vel[i], (std::array<double, 3>{p.vx[i], p.vy[i], p.vz[i]})) << i;
    EXPECT_EQ(omega[i], (std::array<double, 3>{p.wx[i], p.wy[i], p.wz[i]})) << i;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "state.vtk.tmp"));
  std::filesystem::remove_all(dir);
}

TEST(VtkWriter, RowsFollowIdNotStoreOrder) {
  // The engine permutes the store for locality; snapshots must not.
  ParticleStore p = ParticleStore::spheres(0.5e-3, 4500);
  p.add({1, 0, 0}, {10, 0, 0}, {100, 0, 0});
  p.add({2, 0, 0}, {20, 0, 0}, {200, 0, 0});
  p.add({3, 0, 0}, {30, 0, 0}, {300, 0, 0});
  for (auto* a : {&p.x, &p.vx, &p.wx}) std::swap((*a)[0], (*a)[2]);
  std::swap(p.id[0], p.id[2]);
  const auto dir = fresh_dir("order");
  write_vtk_particles(dir / "s.vtk", p, 0.0);
  const auto v = parse_vtk(dir / "s.vtk");
  ASSERT_EQ(v.points.size(), 3u);
  EXPECT_EQ(v.points[0][0], 1.0);
  EXPECT_EQ(v.points[2][0], 3.0);
  EXPECT_EQ(v.vectors.at("velocity")[0][0], 10.0);
  EXPECT_EQ(v.vectors.at("angular_velocity")[2][0], 300.0);
  std::filesystem::remove_all(dir);
}

TEST(VtkWriter, UnwritableFileThrowsNamingIt) {
  ParticleStore p = ParticleStore::spheres(0.5e-3, 4500);
  p.add({0, 0, 0}, {0, 0, 0}, {0, 0, 0});
  const auto file = std::filesystem::temp_directory_path() / "granseg_vtk_no_such_dir" / "x.vtk";
  std::filesystem::remove_all(file.parent_path());
  try {
    write_vtk_particles(file, p, 0.0);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("x.vtk"), std::string::npos) << e.what();
  }
}

TEST(SnapshotWriter, StartEveryNStepsAndFinal) {
  using namespace granseg::testing;
  System sys = make_system({{{-0.005, 0, 0}, {0.1, 0, 0}, {0, 0, 0}}, {{0.005, 0, 0}, {-0.1, 0.05, 0}, {0, 0, 1}}}, {},
                           material(0.9), material(0.9), 1e-6);
  const auto dir = fresh_dir("snapshots");
  SnapshotWriter w(4, dir);
  w.start(sys);
  for (int i = 0; i < 10; ++i) {
    sys.step();
    w.after_step(sys);
  }
  w.finish(sys);
  EXPECT_EQ(w.written(), 4u);

  const double expected[] = {0.0, 4e-6, 8e-6, 1e-5};
  for (int k = 0; k < 4; ++k) {
    const auto f = dir / "snapshots" / ("snapshot_00000" + std::to_string(k) + ".vtk");
    ASSERT_TRUE(std::filesystem::exists(f)) << f;
    const auto v = parse_vtk(f);
    EXPECT_NEAR(v.time, expected[k], 1e-15) << k;
    EXPECT_EQ(v.points.size(), 2u);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "snapshots" / "snapshot_000004.vtk"));
  // The last snapshot holds the state at the end: particle 1 moved by its velocity.
  const auto last = parse_vtk(dir / "snapshots" / "snapshot_000003.vtk");
  EXPECT_NEAR(last.points[1][1], 0.05 * 1e-5, 1e-12);

  const auto rows = lines_of(dir / "snapshots" / "snapshot_index.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0], "index,time,file");
  for (int k = 0; k < 4; ++k) {
    const std::string& r = rows[static_cast<std::size_t>(k) + 1];
    const auto c1 = r.find(',');
    const auto c2 = r.find(',', c1 + 1);
    ASSERT_NE(c2, std::string::npos) << r;
    EXPECT_EQ(std::stoi(r.substr(0, c1)), k);
    EXPECT_NEAR(std::stod(r.substr(c1 + 1, c2 - c1 - 1)), expected[k], 1e-15) << r;
    const std::string rel = r.substr(c2 + 1);
    EXPECT_EQ(rel, "snapshots/snapshot_00000" + std::to_string(k) + ".vtk");
    EXPECT_TRUE(std::filesystem::exists(dir / rel)) << rel;
  }
  std::filesystem::remove_all(dir);
}
