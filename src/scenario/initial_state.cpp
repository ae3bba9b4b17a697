#include "scenario/initial_state.hpp"

#include <cmath>
#include <unordered_map>

#include <fmt/format.h>

namespace granseg {
namespace {

// Hash grid of placed centres, cell size 2R: a new centre need only be tested against 27 cells.
class PlacementGrid {
 public:
  explicit PlacementGrid(double cell) : cell_(cell) {}
  void insert(const Vec3& p) { cells_[key(p, 0, 0, 0)].push_back(p); }
  bool free(const Vec3& p, double min_dist2) const {
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(p, dx, dy, dz));
          if (it == cells_.end()) continue;
          for (const Vec3& q : it->second) {
            const Vec3 d = p - q;
            if (dot(d, d) < min_dist2) return false;
          }
        }
    return true;
  }

 private:
  long long key(const Vec3& p, int dx, int dy, int dz) const {
    const long long ix = static_cast<long long>(std::floor(p.x / cell_)) + dx;
    const long long iy = static_cast<long long>(std::floor(p.y / cell_)) + dy;
    const long long iz = static_cast<long long>(std::floor(p.z / cell_)) + dz;
    return (ix * 1000003LL + iy) * 1000033LL + iz;
  }
  double cell_;
  std::unordered_map<long long, std::vector<Vec3>> cells_;
};

}  // namespace

void add_random_gas(std::vector<ParticleState>& out, std::size_t count, double radius, const Box& c, double speed,
                    Rng& rng) {
  constexpr int kTries = 20000;
  const double d2 = 4.0 * radius * radius;
  PlacementGrid grid(2.0 * radius);
  for (const auto& s : out) grid.insert(s.position);
  for (std::size_t n = 0; n < count; ++n) {
    bool placed = false;
    for (int t = 0; t < kTries && !placed; ++t) {
      const Vec3 p{rng.uniform(c.lo.x, c.hi.x), rng.uniform(c.lo.y, c.hi.y), rng.uniform(c.lo.z, c.hi.z)};
      if (!grid.free(p, d2)) continue;
      grid.insert(p);
      out.push_back({p, rng.unit_vector() * speed, {0.0, 0.0, 0.0}});
      placed = true;
    }
    if (!placed)
      throw PlacementError(fmt::format("random placement found no free spot for particle {} of {} after {} tries",
                                       n + 1, count, kTries));
  }
}

std::vector<ParticleState> random_gas(std::size_t count, double radius, const Box& centres, double speed, Rng& rng) {
  std::vector<ParticleState> out;
  out.reserve(count);
  add_random_gas(out, count, radius, centres, speed, rng);
  return out;
}

}  // namespace granseg
