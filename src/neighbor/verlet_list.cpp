#include "neighbor/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace granseg {

VerletList::VerletList(double cutoff, double skin, const Box& domain)
    : cutoff_(cutoff), skin_(skin), domain_(domain) {
  if (!(cutoff > 0.0) || !(skin > 0.0)) throw std::invalid_argument("VerletList: cutoff and skin must be > 0");
  const double cell = cutoff + skin;
  for (int a = 0; a < 3; ++a) {
    const double extent = domain.hi[a] - domain.lo[a];
    if (!(extent > 0.0)) throw std::invalid_argument("VerletList: empty domain");
    nc_[a] = std::max(1, static_cast<int>(std::floor(extent / cell)));
    inv_cell_[a] = nc_[a] / extent;
  }
  cell_start_.assign(static_cast<std::size_t>(nc_[0]) * nc_[1] * nc_[2] + 1, 0);
}

int VerletList::cell_of(double x, double y, double z) const {
  const double c[3] = {x, y, z};
  int idx[3];
  for (int a = 0; a < 3; ++a) {
    const int k = static_cast<int>(std::floor((c[a] - domain_.lo[a]) * inv_cell_[a]));
    idx[a] = std::clamp(k, 0, nc_[a] - 1);
  }
  return (idx[2] * nc_[1] + idx[1]) * nc_[0] + idx[0];
}

// Counting sort of particles into cells.
void VerletList::count_into_cells(const ParticleStore& p) {
  const std::size_t n = p.size();
  particle_cell_.resize(n);
  std::fill(cell_start_.begin(), cell_start_.end(), 0u);
  for (std::size_t i = 0; i < n; ++i) {
    particle_cell_[i] = static_cast<std::uint32_t>(cell_of(p.x[i], p.y[i], p.z[i]));
    ++cell_start_[particle_cell_[i] + 1];
  }
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  cell_items_.resize(n);
  cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) cell_items_[cell_fill_[particle_cell_[i]]++] = static_cast<std::uint32_t>(i);
}

void VerletList::cell_order(const ParticleStore& p, std::vector<std::uint32_t>& order) {
  count_into_cells(p);
  order = cell_items_;
}

void VerletList::build(const ParticleStore& p) {
  count_into_cells(p);
  build_pairs(p);
}

void VerletList::build_in_cell_order(const ParticleStore& p) {
  // After the reorder, the k-th particle is the one cell_items_[k] was: its cell is known, and
  // a stable counting sort of the renumbered store lists the particles in store order.
  const std::size_t n = p.size();
  if (cell_items_.size() != n) throw std::logic_error("VerletList::build_in_cell_order without cell_order");
  scratch_cell_.resize(n);
  for (std::size_t k = 0; k < n; ++k) scratch_cell_[k] = particle_cell_[cell_items_[k]];
  std::swap(particle_cell_, scratch_cell_);
  for (std::size_t k = 0; k < n; ++k) cell_items_[k] = static_cast<std::uint32_t>(k);
  build_pairs(p);
}

void VerletList::build_pairs(const ParticleStore& p) {
  const std::size_t n = p.size();
  ref_[0] = p.x;
  ref_[1] = p.y;
  ref_[2] = p.z;
  ++builds_;

  const double rc = cutoff_ + skin_;
  const double rc2 = rc * rc;
  first_.clear();
  second_.clear();
  const int nx = nc_[0], ny = nc_[1], nz = nc_[2];
  for (std::size_t i = 0; i < n; ++i) {
    const int c = static_cast<int>(particle_cell_[i]);
    const int cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i];
    auto scan = [&](int cc, bool same_cell) {
      for (std::uint32_t k = cell_start_[cc]; k < cell_start_[cc + 1]; ++k) {
        const std::uint32_t j = cell_items_[k];
        if (same_cell && j <= i) continue;
        const double dx = xi - p.x[j], dy = yi - p.y[j], dz = zi - p.z[j];
        if (dx * dx + dy * dy + dz * dz < rc2) {
          first_.push_back(static_cast<std::uint32_t>(i));
          second_.push_back(j);
        }
      }
    };
    // Half stencil: the own cell (pairs j > i) and the 13 neighbour cells "after" it, so
    // every pair of adjacent cells is visited from one side only.
    scan(c, true);
    for (int dz = 0; dz <= 1; ++dz)
      for (int dy = (dz == 0 ? 0 : -1); dy <= 1; ++dy)
        for (int dx = (dz == 0 && dy == 0 ? 1 : -1); dx <= 1; ++dx) {
          const int x = cx + dx, y = cy + dy, z = cz + dz;
          if (x < 0 || x >= nx || y < 0 || y >= ny || z >= nz) continue;
          scan((z * ny + y) * nx + x, false);
        }
  }
}

void VerletList::checkpoint(StateArchive& a) {
  a.expect("neighbors.skin", skin_);
  a.field("neighbors.first", first_);
  a.field("neighbors.second", second_);
  a.field("neighbors.ref_x", ref_[0]);
  a.field("neighbors.ref_y", ref_[1]);
  a.field("neighbors.ref_z", ref_[2]);
  a.field("neighbors.builds", builds_);
  if (a.reading() && first_.size() != second_.size()) throw CheckpointError("checkpoint: neighbour list halves differ");
}

}  // namespace granseg
