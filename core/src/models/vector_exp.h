// The models' vectorised exponentials (internal to core/src/models/):
// glibc's libmvec at 2, 4 or 8 lanes, the lane counts of the batch blocks
// (block_width, wide_block_width), and the scene-lit OSS's thickness
// transmittance through the same exponentials. Included by kernels.h.
#pragma once

#include <algorithm>
#include <cstddef>
#include <limits>

#include "oss/models.h"

#if OSS_VECTOR_EXP
#include <immintrin.h>
// glibc's libmvec (GLIBC_2.22): exp of two doubles (the SSE2 variant of the
// x86-64 vector ABI, ifunc-dispatched to SSE4.1 code where present) and of
// four (the AVX2 variant) and of eight (the AVX-512 one).
extern "C" __m128d _ZGVbN2v_exp(__m128d);
extern "C" [[gnu::target("avx2")]] __m256d _ZGVdN4v_exp(__m256d);
extern "C" [[gnu::target("avx512f")]] __m512d _ZGVeN8v_exp(__m512d);
#endif

namespace oss::models_detail {

// exp(x[i]) in place for i in [0, n), n a multiple of W. With
// OSS_VECTOR_EXP (glibc's libmvec, core/CMakeLists.txt) W at a time by
// libmvec's vector exp of GCC's `omp declare simd` ABI (_ZGVbN2v_exp,
// _ZGVdN4v_exp on AVX2): within 3 ulp of the scalar std::exp (measured over
// [-708, 709]: 55% equal, 43% 1 ulp, 2% 2-3 ulp), exact at 0, +-Inf and NaN.
// Every caller, scalar point or batch, goes through the same W (chosen once
// per process, block_width()), so a point's value does not depend on where
// it falls in a batch, nor on the thread count.
#if OSS_VECTOR_EXP
inline void exp2_in_place(double* x, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; i += 2) _mm_storeu_pd(x + i, _ZGVbN2v_exp(_mm_loadu_pd(x + i)));
}
[[gnu::target("avx2")]] inline void exp4_in_place(double* x, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; i += 4) _mm256_storeu_pd(x + i, _ZGVdN4v_exp(_mm256_loadu_pd(x + i)));
}
[[gnu::target("avx512f")]] inline void exp8_in_place(double* x, std::size_t n) noexcept {
  for (std::size_t i = 0; i < n; i += 8) _mm512_storeu_pd(x + i, _ZGVeN8v_exp(_mm512_loadu_pd(x + i)));
}
// 4 lanes (AVX2 loops and exp) where the CPU has AVX2, 2 (SSE2) otherwise:
// OSS's and the BRDF's blocks.
inline int block_width() noexcept {
  static const int w = __builtin_cpu_supports("avx2") ? 4 : 2;
  return w;
}
// The scaled BSSRDF's blocks: 8 lanes (AVX-512 loops and exp) where the CPU
// has AVX-512F, else block_width(). Measured per 10^6 points on the
// project's machine (an AVX-512 AMD EPYC): the BSSRDF 33 ms in AVX2, 22 in
// AVX-512; OSS's block 25.5 ms in AVX2 but 39 in AVX-512, so it keeps 4.
inline int wide_block_width() noexcept {
  static const int w = __builtin_cpu_supports("avx512f") ? 8 : block_width();
  return w;
}
#else
inline int block_width() noexcept { return 2; }
inline int wide_block_width() noexcept { return 2; }
#endif

template <int W>
[[gnu::always_inline]] inline void exp_in_place(double* x, std::size_t n) noexcept {
#if OSS_VECTOR_EXP
  if constexpr (W == 8)
    exp8_in_place(x, n);
  else if constexpr (W == 4)
    exp4_in_place(x, n);
  else
    exp2_in_place(x, n);
#else
  for (std::size_t i = 0; i < n; ++i) x[i] = std::exp(x[i]);
#endif
}

// Calls block.template lanes<W>(args...) with W = `width` (2, 4 or 8: from
// block_width() or wide_block_width()), each width compiled for its own
// instruction set: SSE2, AVX2 (without FMA: no contraction, the same
// roundings) and AVX-512F. A block's lanes<W> is always_inline, so that the
// target reaches its loops (a function of its own would be compiled for
// SSE2 alone).
template <class Block, class... Args>
void lanes2(const Block& block, const Args&... args) noexcept {
  block.template lanes<2>(args...);
}
#if OSS_VECTOR_EXP
template <class Block, class... Args>
[[gnu::target("avx2")]] void lanes4(const Block& block, const Args&... args) noexcept {
  block.template lanes<4>(args...);
}
template <class Block, class... Args>
[[gnu::target("avx512f")]] void lanes8(const Block& block, const Args&... args) noexcept {
  block.template lanes<8>(args...);
}
#endif

template <class Block, class... Args>
void run_lanes(int width, const Block& block, const Args&... args) noexcept {
#if OSS_VECTOR_EXP
  if (width == 8) return lanes8(block, args...);
  if (width == 4) return lanes4(block, args...);
#endif
  (void)width;
  lanes2(block, args...);
}

// thickness_transmittance() (oss/oss.h) with its three exponentials in one
// exp_in_place() call: the scene-lit OSS's, scalar and batch alike.
inline Vec3 thickness_transmittance_lanes(const Vec3& sigma_tr, double t_mm) noexcept {
  const double t = t_mm > 0.0 ? std::min(t_mm, std::numeric_limits<double>::max()) : 0.0;
  alignas(32) double x[4] = {-sigma_tr.x * t, -sigma_tr.y * t, -sigma_tr.z * t, 0.0};
  if (block_width() == 4)
    exp_in_place<4>(x, 4);
  else
    exp_in_place<2>(x, 4);
  return {x[0], x[1], x[2]};
}

}  // namespace oss::models_detail
