#include "io/particle_csv.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numeric>
#include <string>

#include <fmt/format.h>

namespace granseg {
namespace {
constexpr std::array<const char*, 9> kColumns = {"x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (ch != '\r' && ch != ' ' && ch != '\t') {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}
}  // namespace

std::vector<ParticleState> parse_particle_csv(std::istream& in, const std::string& name) {
  std::string line;
  if (!std::getline(in, line)) throw InputFileError(fmt::format("{}: empty file (expected a header row)", name));
  const auto header = split_csv(line);
  std::array<std::size_t, 9> where{};
  for (std::size_t c = 0; c < kColumns.size(); ++c) {
    std::size_t k = 0;
    while (k < header.size() && header[k] != kColumns[c]) ++k;
    if (k == header.size())
      throw InputFileError(fmt::format("{}:1: missing column '{}' (need x,y,z,vx,vy,vz,wx,wy,wz)", name,
                                       kColumns[c]));
    where[c] = k;
  }
  std::vector<ParticleState> out;
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto cells = split_csv(line);
    if (cells.size() != header.size())
      throw InputFileError(fmt::format("{}:{}: expected {} fields, got {}", name, lineno, header.size(),
                                       cells.size()));
    double v[9];
    for (std::size_t c = 0; c < 9; ++c) {
      const std::string& s = cells[where[c]];
      const auto r = std::from_chars(s.data(), s.data() + s.size(), v[c]);
      if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v[c]))
        throw InputFileError(fmt::format("{}:{}: column '{}': '{}' is not a finite number", name, lineno,
                                         kColumns[c], s));
    }
    out.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, {v[6], v[7], v[8]}});
  }
  if (out.empty()) throw InputFileError(fmt::format("{}: no particle rows", name));
  return out;
}

std::vector<ParticleState> read_particle_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw InputFileError(fmt::format("cannot read particle file '{}'", file.string()));
  return parse_particle_csv(in, file.string());
}

void write_particle_csv(const std::filesystem::path& file, const ParticleStore& p) {
  std::ofstream out(file);
  if (!out) throw std::runtime_error("cannot write " + file.string());
  out << "x,y,z,vx,vy,vz,wx,wy,wz\n";
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  for (std::size_t i : order)
    out << fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n", p.x[i], p.y[i],
                       p.z[i], p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i]);
}

}  // namespace granseg
