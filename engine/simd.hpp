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

}  // namespace declash::engine::DECLASH_KERNEL_NS
