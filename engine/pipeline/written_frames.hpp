#pragma once
// The last line of defence before the write stage (run on the workers, after a shard's compute): a frame that was valid on input is never written with a
// NaN, an infinite value or a quaternion that the input validation would refuse. The engine's own
// tests make this impossible; if a bug ever broke it, the run stops as an internal error (exit 70)
// rather than writing a corrupt dataset.

#include <span>

#include "engine/frame_stats.hpp"
#include "engine/params.hpp"
#include "engine/pipeline/motion.hpp"

namespace declash::engine {

// Throws std::logic_error naming the frame and joint unless every frame of block whose status is not
// `invalid` has finite root translation and quaternions, each |q| within [1 - tol, 1 + tol]
// (params.quat_norm_tolerance) or, with params.renormalize, finite and nonzero (the input rule).
// stats: one per frame of block.
void check_written_frames(const FrameBlock& block, std::span<const FrameStats> stats, const Params& params);

}  // namespace declash::engine
