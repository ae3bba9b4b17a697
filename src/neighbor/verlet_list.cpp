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
  const int nx = nc_[0], ny = nc_[1], nz = nc_[2];
  const double* __restrict px = p.x.data();
  const double* __restrict py = p.y.data();
  const double* __restrict pz = p.z.data();
  const std::uint32_t* __restrict items = cell_items_.data();
  const std::uint32_t* __restrict start = cell_start_.data();
  std::size_t m = 0;  // pairs so far; the lists are sized ahead, so the append is branch-free
  // Particles in the sorted slots [a, b) (consecutive cells of one row) that are within rc of i.
  auto scan = [&](std::uint32_t i, double xi, double yi, double zi, std::uint32_t a, std::uint32_t b) {
    if (first_.size() < m + (b - a)) {
      first_.resize(2 * (m + (b - a)));
      second_.resize(2 * (m + (b - a)));
    }
    std::uint32_t* __restrict f = first_.data();
    std::uint32_t* __restrict s2 = second_.data();
    for (std::uint32_t k = a; k < b; ++k) {
      const std::uint32_t j = items[k];
      const double dx = xi - px[j], dy = yi - py[j], dz = zi - pz[j];
      f[m] = i;
      s2[m] = j;
      m += dx * dx + dy * dy + dz * dz < rc2 ? 1 : 0;
    }
  };
  // Half stencil, walked in sorted (cell) order: the particles after i in its own cell, and the
  // 13 neighbour cells "after" it, so every pair of adjacent cells is visited from one side
  // only. Cells adjacent in x are adjacent in the sort, so the stencil is 5 runs of slots:
  // (own cell after i, cell x+1), the row y+1, and the three rows of the layer z+1.
  for (std::uint32_t k = 0; k < n; ++k) {
    const std::uint32_t i = items[k];
    const int c = static_cast<int>(particle_cell_[i]);
    const int cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    const double xi = px[i], yi = py[i], zi = pz[i];
    const int xl = std::max(cx - 1, 0), xh = std::min(cx + 1, nx - 1);
    auto row = [&](int y, int z) {
      const int base = (z * ny + y) * nx;
      scan(i, xi, yi, zi, start[base + xl], start[base + xh + 1]);
    };
    scan(i, xi, yi, zi, k + 1, start[c - cx + xh + 1]);
    if (cy + 1 < ny) row(cy + 1, cz);
    if (cz + 1 < nz)
      for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, ny - 1); ++y) row(y, cz + 1);
  }
  first_.resize(m);
  second_.resize(m);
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
