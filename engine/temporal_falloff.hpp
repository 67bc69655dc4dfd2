#pragma once
// Temporal consistency of method separate: the correction of each repaired frame (the per-joint
// rotation from its original to its repaired pose) is blended into the clean frames around it with a
// smooth falloff, so a repaired stretch of a clip does not pop in and out. Plain scalar code on AoS
// frames [n][J][4] in (w, x, y, z) order; frames are consecutive in time within one clip.
//
// A clean frame f takes, per non-root joint, the rotation vector
//   v_f = (w_L v_L + w_R v_R) / max(1, w_L + w_R),  w = falloff_weight(distance, window),
// of the nearest source frame on its left (L) and on its right (R) within `window` frames (a missing
// side has weight 0), and becomes original_f * exp(v_f) (a body-frame rotation of each joint, as the
// optimiser's steps are). So v is the source's own correction next to it and fades to exactly 0 at
// window + 1 frames, with zero slope at both ends (smoothstep); where two repaired stretches are close
// the corrections are interpolated rather than added. Frame f depends only on frames within `window`
// of it, which is what makes results independent of sharding given `window` frames of context.

#include <cstdint>
#include <span>

namespace declash::engine {

// What the blend may do with a frame.
enum class FalloffRole : std::uint8_t {
  fixed = 0,   // never touched and never a source (invalid frames)
  target = 1,  // clean: may be moved by a nearby source's correction
  source = 2,  // repaired: its correction (result vs original) spreads to its neighbours
};

// 1 at distance 0, 1 - 3x^2 + 2x^3 with x = distance / (window + 1), 0 from window + 1 on.
// Precondition: distance >= 0, window >= 0.
double falloff_weight(int distance, int window);

// Rotation vector (unit axis times angle in radians, angle in [0, pi]) of conj(a) * b, the body-frame
// rotation taking a to b; a and b are wxyz, normalised inside, q and -q give the same result.
void rotation_delta(const float* a, const float* b, double out[3]);

// Largest rotation angle (radians) between the local rotations of two frames of `joints` joints.
float largest_rotation_change(const float* a, const float* b, int joints);

// Blends the corrections of the source frames into the target frames within `window` of them.
// original: the frames before repair; result: the same frames after repair (sources hold their
// repaired poses), updated in place for the targets that move; role: [n]; moved: [n], set to 1 for
// each target that moved (its correction is not exactly 0), 0 otherwise. Root quaternions never change.
// Precondition: original.size() == result.size() == n * joints * 4.
void blend_corrections(int joints, int window, std::span<const float> original, std::span<float> result,
                       std::span<const FalloffRole> role, std::span<std::uint8_t> moved);

// Frames of the smoothing pass on each side of a frame (binomial kernel 1 4 6 4 1 / 16).
inline constexpr int kSmoothingRadius = 2;

// Smooths the correction (result vs original) of every non-fixed frame over time with the binomial
// kernel, treating fixed frames and frames beyond the span as uncorrected: this removes the jumps
// between consecutive repaired frames whose contacts (and so whose optimal corrections) differ.
// blended: scratch of the same size as result. moved[f] is set to 1 for every frame whose bits change.
// A frame depends on frames within kSmoothingRadius of it.
void smooth_corrections(int joints, std::span<const float> original, std::span<float> result,
                        std::span<float> blended, std::span<const FalloffRole> role, std::span<std::uint8_t> moved);

}  // namespace declash::engine
