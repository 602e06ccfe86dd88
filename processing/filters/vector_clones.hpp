#pragma once

// PINHOLE_VECTOR_CLONES on a function with a hot loop: compiled for AVX2 and
// SSE4.2 as well as the baseline and chosen at load time by the CPU (GCC's
// function multiversioning), so one binary runs everywhere and uses the
// machine's vector width. (No AVX-512 clone: it is slower than AVX2 for
// these loops.) Only wider registers, not fused multiply-adds, which round
// differently: the library is built with -ffp-contract=off, so every version
// gives the same bits.
// Not under ThreadSanitizer: the clones' resolver runs at load time, before
// TSan's runtime is up, and the instrumented binary crashed at start.

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__)
#define PINHOLE_VECTOR_CLONES __attribute__((target_clones("avx2", "sse4.2", "default")))
#else
#define PINHOLE_VECTOR_CLONES
#endif
