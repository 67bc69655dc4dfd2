#pragma once
// declash.check on arrays without the file pipeline: the caller's [N, J, 4] array is cut into pieces of
// a few batches, each converted (dtype, strides, quaternion order) into its worker's buffer and passed to
// BatchEngine::check, the call the pipeline's compute stage makes, on the call's own threads
// (thread_team.hpp). Per-frame results go straight into the caller's output arrays; the summary is what
// the pipeline's writer stage would add up (frame-order sums, integer pair counts, the same input
// checksum), so the result is the pipeline's, bit for bit, at any thread count.

#include <cstdint>

#include "array_view.hpp"
#include "engine/pair_rules.hpp"
#include "engine/params.hpp"
#include "engine/pipeline/motion.hpp"
#include "engine/pipeline/run_summary.hpp"

namespace declash::python {

struct CheckOutputs {
  std::uint8_t* status;  // [N] FrameStatus
  float* energy;         // [N] E before
  float* penetration;    // [N] deepest penetration before
};

// header: the input's (skeleton as given, for the checksum; clips). shapes: the model's skeleton (the
// header's, or the resolved model's). root: null for zeros. threads 0: all cores. Called with the GIL
// held; releases it while computing and takes it back on the calling thread every few tens of
// milliseconds to let Python handle signals (Ctrl-C raises KeyboardInterrupt here).
engine::RunSummary check_arrays(const engine::MotionHeader& header, const engine::SkeletonSpec& shapes,
                                const engine::PairRules& rules, const engine::Params& params, const ArrayView& rotations,
                                const ArrayView* root, bool xyzw, int threads, int batch_frames, CheckOutputs out);

}  // namespace declash::python
