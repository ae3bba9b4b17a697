#pragma once
// What the engine's parts share: the blocks that split the particles (the unit of parallel
// work), the OpenMP region of a step, and the kernel clones (core/kernel_clones.hpp). Included by
// src/engine/*.cpp only.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/kernel_clones.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace granseg::engine_detail {

// The block [lo, hi) of `count` items that block b of nb takes: contiguous, in order.
inline void block_of(std::size_t count, int b, int nb, std::size_t& lo, std::size_t& hi) {
  lo = count * static_cast<std::size_t>(b) / static_cast<std::size_t>(nb);
  hi = count * static_cast<std::size_t>(b + 1) / static_cast<std::size_t>(nb);
}

// Kernels over the particle arrays take restrict-qualified pointer parameters because GCC
// honours restrict there (not on local variables): without it the streams defeat its alias
// checks and the loops stay scalar.

// The filters of the scans (listed pairs, wall entries): the items [begin, end) for which
// passes(k) holds, compacted into hits, in order; returns their number. In chunks: first the
// tests (independent of each other, so they vectorize), then the compaction. With the
// compaction's store inside the test loop, each iteration's loads waited on the running count
// (the store's address): measured 1.5x slower on the zero-g gas's pair filter.
inline constexpr std::size_t kFilterChunk = 256;

// The compaction turns each 64 test results into a bit mask (eight bytes of 0 or 1 into eight
// bits with one multiply: the products land on distinct bits, so nothing carries) and writes
// only the items whose bit is set. For the tests that pass rarely (the gas's pair filter: a
// listed pair due for a test, about one in five, and one of those touching; a divider plate's
// candidate touching): a branch-free compaction spent one dependent add per item, more than
// the tests.
template <class Passes>
[[gnu::always_inline]] inline std::size_t compact_passing(std::size_t begin, std::size_t end, Passes passes,
                                                          std::uint32_t* __restrict hits) {
  alignas(64) std::uint8_t pass[kFilterChunk];
  std::size_t nhits = 0;
  for (std::size_t c = begin; c < end; c += kFilterChunk) {
    const std::size_t m = std::min(kFilterChunk, end - c);
    for (std::size_t k = 0; k < m; ++k) pass[k] = passes(c + k);
    const std::size_t m64 = (m + 63) & ~std::size_t{63};
    for (std::size_t k = m; k < m64; ++k) pass[k] = 0;
    for (std::size_t k0 = 0; k0 < m64; k0 += 64) {
      std::uint64_t mask = 0;
      for (std::size_t w = 0; w < 8; ++w) {
        std::uint64_t bytes;
        std::memcpy(&bytes, pass + k0 + 8 * w, sizeof bytes);
        mask |= ((bytes * 0x0102040810204080ull) >> 56) << (8 * w);
      }
      for (; mask != 0; mask &= mask - 1)
        hits[nhits++] = static_cast<std::uint32_t>(c + k0 + static_cast<std::size_t>(__builtin_ctzll(mask)));
    }
  }
  return nhits;
}

// compact_passing for tests that mostly pass (the pair filter of a bed: two thirds of the
// listed pairs touch), where a loop over the set bits would mispredict its exit at every
// mask: branch-free, the slot written for every item, the count advanced for those that pass.
template <class Passes>
[[gnu::always_inline]] inline std::size_t compact_passing_dense(std::size_t begin, std::size_t end, Passes passes,
                                                                std::uint32_t* __restrict hits) {
  std::uint8_t pass[kFilterChunk];
  std::size_t nhits = 0;
  for (std::size_t c = begin; c < end; c += kFilterChunk) {
    const std::size_t m = std::min(kFilterChunk, end - c);
    for (std::size_t k = 0; k < m; ++k) pass[k] = passes(c + k);
    for (std::size_t k = 0; k < m; ++k) {
      hits[nhits] = static_cast<std::uint32_t>(c + k);
      nhits += pass[k];
    }
  }
  return nhits;
}

// Run body(t, nt) on `threads` OpenMP threads, or directly when there is one. Calling the
// kernels from inside the region, rather than putting `omp for` on their loops, keeps their
// restrict-qualified parameters (an outlined omp-for body loses them, and its vectorization).
template <class Body>
inline void on_threads(int threads, Body&& body) {
  if (threads <= 1) {
    body(0, 1);
    return;
  }
#pragma omp parallel num_threads(threads)
  {
#ifdef _OPENMP
    body(omp_get_thread_num(), omp_get_num_threads());
#else
    body(0, 1);
#endif
  }
}

}  // namespace granseg::engine_detail
