#pragma once
// GRANSEG_KERNEL marks a loop over the particle arrays for clones. The drift, the contact
// kernels and the cell sort stream those arrays; with baseline SSE2 (two doubles per operation)
// such loops are bound by instruction throughput: clones for wider vectors, picked at load time
// for the CPU at hand, make them faster without tying the binary to one ISA. No contraction
// into FMAs (-ffp-contract=off), so every clone computes bitwise the same numbers.
#if defined(GRANSEG_KERNEL_CLONES) && !defined(__SANITIZE_ADDRESS__)
#define GRANSEG_KERNEL __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define GRANSEG_KERNEL
#endif
