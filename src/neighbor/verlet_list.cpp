#include "neighbor/verlet_list.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "core/kernel_clones.hpp"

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

namespace {

// The cell of every particle (positions outside the domain clamped into the edge cells), as
// one loop the compiler vectorizes. The index is clamped as a double, before the conversion,
// so that no position, however stray, converts out of range: std::max(0.0, v) returns 0 for a
// NaN v (its first argument unless v compares greater), so a NaN lands in cell 0 too and the
// containment guard, which checks less often than the list is rebuilt, reports it.
GRANSEG_KERNEL void cell_indices(std::size_t n, const double* __restrict x, const double* __restrict y,
                                 const double* __restrict z, const double* lo, const double* inv, const int* nc,
                                 std::uint32_t* __restrict cell) {
  const double lx = lo[0], ly = lo[1], lz = lo[2], ix = inv[0], iy = inv[1], iz = inv[2];
  const double hx = nc[0] - 1, hy = nc[1] - 1, hz = nc[2] - 1;
  const int nx = nc[0], ny = nc[1];
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) {
    const int kx = static_cast<int>(std::min(std::max(0.0, std::floor((x[i] - lx) * ix)), hx));
    const int ky = static_cast<int>(std::min(std::max(0.0, std::floor((y[i] - ly) * iy)), hy));
    const int kz = static_cast<int>(std::min(std::max(0.0, std::floor((z[i] - lz) * iz)), hz));
    cell[i] = static_cast<std::uint32_t>((kz * ny + ky) * nx + kx);
  }
}

// a[k] = a[0] + ... + a[k] over m counts. The grid has many more cells than particles (about
// 24 per particle in the SJ-10 cell), so this pass over every cell, one dependent add per cell
// in a plain loop, was most of the sort; eight at a time (a log-step scan inside each group,
// then the groups' carry) it takes about half as long. Integer sums: exact in any order.
GRANSEG_KERNEL void inclusive_scan(std::uint32_t* a, std::size_t m) {
  using Lanes = std::uint32_t __attribute__((vector_size(32)));
  const Lanes zero = {0, 0, 0, 0, 0, 0, 0, 0};
  Lanes carry = zero;
  std::size_t c = 0;
  for (; c + 8 <= m; c += 8) {
    Lanes v;
    std::memcpy(&v, a + c, sizeof v);
    v += __builtin_shufflevector(zero, v, 0, 8, 9, 10, 11, 12, 13, 14);
    v += __builtin_shufflevector(zero, v, 0, 1, 8, 9, 10, 11, 12, 13);
    v += __builtin_shufflevector(zero, v, 0, 1, 2, 3, 8, 9, 10, 11);
    const Lanes total = __builtin_shufflevector(v, v, 7, 7, 7, 7, 7, 7, 7, 7);
    v += carry;
    std::memcpy(a + c, &v, sizeof v);
    carry += total;
  }
  for (std::uint32_t sum = carry[0]; c < m; ++c) a[c] = sum += a[c];
}

}  // namespace

// Counting sort of particles into cells, stable (store order within a cell): the counts,
// their running sum (each cell's end), then the particles placed from the last, each one slot
// before the previous of its cell, which leaves cell_start_[c] at the cell's first slot.
void VerletList::count_into_cells(const ParticleStore& p) {
  const std::size_t n = p.size();
  particle_cell_.resize(n);
  const double lo[3] = {domain_.lo.x, domain_.lo.y, domain_.lo.z};
  cell_indices(n, p.x.data(), p.y.data(), p.z.data(), lo, inv_cell_, nc_, particle_cell_.data());
  std::fill(cell_start_.begin(), cell_start_.end(), 0u);
  for (std::size_t i = 0; i < n; ++i) ++cell_start_[particle_cell_[i]];
  inclusive_scan(cell_start_.data(), cell_start_.size() - 1);
  cell_start_.back() = static_cast<std::uint32_t>(n);
  cell_items_.resize(n);
  for (std::size_t i = n; i-- > 0;) cell_items_[--cell_start_[particle_cell_[i]]] = static_cast<std::uint32_t>(i);
}

void VerletList::cell_order(const ParticleStore& p, std::vector<std::uint32_t>& order) {
  count_into_cells(p);
  order = cell_items_;
}

void VerletList::build_in_cell_order(const ParticleStore& p) {
  // After the reorder, the k-th particle is the one cell_items_[k] was: its cell is known, and
  // a stable counting sort of the renumbered store lists the particles in store order, so the
  // k-th slot of the sort is particle k (build_pairs reads the slots as particle indices).
  const std::size_t n = p.size();
  if (cell_items_.size() != n) throw std::logic_error("VerletList::build_in_cell_order without cell_order");
  scratch_cell_.resize(n);
  for (std::size_t k = 0; k < n; ++k) scratch_cell_[k] = particle_cell_[cell_items_[k]];
  std::swap(particle_cell_, scratch_cell_);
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
    for (std::uint32_t j = a; j < b; ++j) {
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
  for (std::uint32_t i = 0; i < n; ++i) {
    const int c = static_cast<int>(particle_cell_[i]);
    const int cx = c % nx, cy = (c / nx) % ny, cz = c / (nx * ny);
    const double xi = px[i], yi = py[i], zi = pz[i];
    const int xl = std::max(cx - 1, 0), xh = std::min(cx + 1, nx - 1);
    auto row = [&](int y, int z) {
      const int base = (z * ny + y) * nx;
      scan(i, xi, yi, zi, start[base + xl], start[base + xh + 1]);
    };
    scan(i, xi, yi, zi, i + 1, start[c - cx + xh + 1]);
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
