#pragma once
// Lane helpers for the batched kernels, in the kernel TU's ISA namespace (DECLASH_KERNEL_NS).
//
// The kernel TUs are compiled twice, once per ISA. Any inline function they share with each other's
// variant (std::min, std::sqrt, std::isfinite are such functions in <algorithm> and <cmath>) would be
// emitted out of line at -O0 in both objects, and the linker would keep one copy, possibly the AVX2
// one, for the baseline path too. So kernels use these helpers instead: builtins, or plain selects
// that GCC if-converts into vector min/max/blend. Their semantics match std::min / std::max exactly
// (same operand order), so results equal the scalar code that uses the std versions.

#include <cstdint>

#ifndef DECLASH_KERNEL_NS
#error "engine/simd.hpp is for the kernel TUs, which are compiled with -DDECLASH_KERNEL_NS=<isa>"
#endif

namespace declash::engine::DECLASH_KERNEL_NS {

// std::min(a, b): b < a ? b : a
inline float lane_min(float a, float b) { return b < a ? b : a; }
// std::max(a, b): a < b ? b : a
inline float lane_max(float a, float b) { return a < b ? b : a; }
// clamp to [0, 1] as engine/segment_distance.hpp's clamp01 does: min(max(x, 0), 1)
inline float lane_clamp01(float x) { return lane_min(lane_max(x, 0.0f), 1.0f); }
inline float lane_sqrt(float x) { return __builtin_sqrtf(x); }
inline bool lane_isfinite(float x) { return __builtin_isfinite(x); }
// on ? a : b for an int 0/1 lane flag, as bit operations (SSE2 has no blend of floats by int masks)
inline float lane_select(std::int32_t on, float a, float b) {
  const std::uint32_t mask = 0u - static_cast<std::uint32_t>(on);
  const std::uint32_t bits = (__builtin_bit_cast(std::uint32_t, a) & mask) | (__builtin_bit_cast(std::uint32_t, b) & ~mask);
  return __builtin_bit_cast(float, bits);
}

// Four floats as one value (GCC vector extension: SSE registers on both x86-64 ISAs, Advanced SIMD on
// aarch64, generic code elsewhere; plain lane-wise IEEE arithmetic, so no result differs from the scalar
// code). Used by the AoS <-> SoA transposes.
using Float4 = float __attribute__((vector_size(16)));

// unaligned load / store of four consecutive floats
inline Float4 load4(const float* p) {
  Float4 v;
  __builtin_memcpy(&v, p, sizeof(v));
  return v;
}
inline void store4(float* p, Float4 v) { __builtin_memcpy(p, &v, sizeof(v)); }

// 4x4 transpose in place: rows r[0..3] become columns (r[i][k] <-> r[k][i])
inline void transpose4(Float4 r[4]) {
  // GCC spells a two-input shuffle __builtin_shuffle(a, b, mask), clang __builtin_shufflevector(a, b, i...)
#if defined(__clang__)
#define DECLASH_SHUFFLE(a, b, i, j, k, l) __builtin_shufflevector(a, b, i, j, k, l)
#else
  using Int4 = std::int32_t __attribute__((vector_size(16)));
#define DECLASH_SHUFFLE(a, b, i, j, k, l) __builtin_shuffle(a, b, Int4{i, j, k, l})
#endif
  const Float4 lo01 = DECLASH_SHUFFLE(r[0], r[1], 0, 4, 1, 5);  // r00 r10 r01 r11
  const Float4 lo23 = DECLASH_SHUFFLE(r[2], r[3], 0, 4, 1, 5);  // r20 r30 r21 r31
  const Float4 hi01 = DECLASH_SHUFFLE(r[0], r[1], 2, 6, 3, 7);  // r02 r12 r03 r13
  const Float4 hi23 = DECLASH_SHUFFLE(r[2], r[3], 2, 6, 3, 7);  // r22 r32 r23 r33
  r[0] = DECLASH_SHUFFLE(lo01, lo23, 0, 1, 4, 5);
  r[1] = DECLASH_SHUFFLE(lo01, lo23, 2, 3, 6, 7);
  r[2] = DECLASH_SHUFFLE(hi01, hi23, 0, 1, 4, 5);
  r[3] = DECLASH_SHUFFLE(hi01, hi23, 2, 3, 6, 7);
#undef DECLASH_SHUFFLE
}

}  // namespace declash::engine::DECLASH_KERNEL_NS
