#include "io/vtk_writer.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <numeric>
#include <stdexcept>
#include <system_error>
#include <vector>

#include <fmt/format.h>

namespace granseg {

void write_vtk_particles(const std::filesystem::path& file, const ParticleStore& p, double time) {
  // The engine reorders the store for locality; files must list particles in input order so
  // that row k is the same particle in every snapshot.
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  const std::size_t n = p.size();

  fmt::memory_buffer buf;
  auto out = std::back_inserter(buf);
  fmt::format_to(out, "# vtk DataFile Version 3.0\ngranseg t={:.17g}\nASCII\nDATASET POLYDATA\n", time);
  fmt::format_to(out, "FIELD FieldData 1\nTIME 1 1 double\n{:.17g}\n", time);
  fmt::format_to(out, "POINTS {} double\n", n);
  for (std::size_t i : order) fmt::format_to(out, "{:.17g} {:.17g} {:.17g}\n", p.x[i], p.y[i], p.z[i]);
  fmt::format_to(out, "VERTICES {} {}\n", n, 2 * n);
  for (std::size_t k = 0; k < n; ++k) fmt::format_to(out, "1 {}\n", k);
  fmt::format_to(out, "POINT_DATA {}\nSCALARS radius double 1\nLOOKUP_TABLE default\n", n);
  // The store is monodisperse, but per-point radii let ParaView's glyph filter scale spheres.
  const std::string radius = fmt::format("{:.17g}\n", p.radius);
  for (std::size_t k = 0; k < n; ++k) fmt::format_to(out, "{}", radius);
  fmt::format_to(out, "VECTORS velocity double\n");
  for (std::size_t i : order) fmt::format_to(out, "{:.17g} {:.17g} {:.17g}\n", p.vx[i], p.vy[i], p.vz[i]);
  fmt::format_to(out, "VECTORS angular_velocity double\n");
  for (std::size_t i : order) fmt::format_to(out, "{:.17g} {:.17g} {:.17g}\n", p.wx[i], p.wy[i], p.wz[i]);

  // Written beside the target and renamed over it: a viewer polling the directory during a
  // run sees either the old snapshot or the complete new one, never a truncated file.
  std::filesystem::path tmp = file;
  tmp += ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error(fmt::format("cannot write VTK file '{}'", tmp.string()));
    f.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    f.close();
    if (!f) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw std::runtime_error(fmt::format("error writing VTK file '{}' (disk full?)", tmp.string()));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(fmt::format("cannot move '{}' to VTK file '{}': {}", tmp.string(), file.string(),
                                         ec.message()));
  }
}

}  // namespace granseg
