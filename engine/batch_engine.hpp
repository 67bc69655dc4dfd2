#pragma once
// The batched structure-of-arrays engine: what the pipeline calls, one instance per worker thread.
// Frames arrive as AoS quaternions [n][J][4] in (w, x, y, z) order (io/ permutes from the file's order);
// inside, batches of B frames are laid out [joint][component][frame] so every kernel is a frame loop
// the compiler vectorises. All buffers are allocated by the constructor; check() and repair() allocate
// nothing. Results are bit-identical whatever n and B are (no lane ever sees another frame's data).

#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "engine/frame_stats.hpp"
#include "engine/params.hpp"
#include "engine/skeleton.hpp"

namespace declash::engine {

// Counters of the capsule broadphase, in pair-frames (one capsule pair in one frame).
struct BroadphaseCounters {
  std::int64_t tested = 0;  // pair-frames that reached the exact segment distance
  std::int64_t culled = 0;  // pair-frames the conservative bound removed
};

// Which compiled variant of the kernels runs. Both give bit-identical results (-ffp-contract=off).
enum class Isa : std::uint8_t {
  automatic,  // avx2 when the CPU has AVX2 and FMA, else baseline; DECLASH_ISA=baseline|avx2 overrides
  baseline,   // x86-64 (SSE2) on x86-64, the target's default ISA elsewhere (aarch64: ARMv8-A)
  avx2,       // x86-64-v3; requires cpu_has_avx2()
};
// True when this CPU can run the avx2 variant (AVX2 and FMA); always false on a non-x86-64 target,
// which has only the baseline variant.
bool cpu_has_avx2();

class BatchEngine {
 public:
  // max_joints bounds every skeleton passed later; batch_frames is B.
  BatchEngine(const Params& params, int max_joints, int batch_frames);
  BatchEngine(const Params& params, int max_joints, int batch_frames, Isa isa);
  ~BatchEngine();
  BatchEngine(const BatchEngine&) = delete;
  BatchEngine& operator=(const BatchEngine&) = delete;

  // Detection only. rotations: [n][J][4] wxyz; stats: [n] (before == after, steps 0, status clean or
  // invalid or, for colliding frames, unchanged). pair_hits[k] += 1 for every frame where pair k
  // penetrates (size skel.num_pairs()).
  void check(const Skeleton& skel, std::span<const float> rotations, std::span<FrameStats> stats,
             std::span<std::int64_t> pair_hits);
  // check() of frames stored (x, y, z, w), as numpy and scipy hold them, read where they are: the
  // component order is taken in the gather, so the results are check()'s on the wxyz copy, bit for bit.
  void check_xyzw(const Skeleton& skel, std::span<const float> rotations, std::span<FrameStats> stats,
                  std::span<std::int64_t> pair_hits);

  // Detection, then repair of the colliding frames in place with params.method. Clean and invalid frames
  // are left bit-identical. pair_hits_before / pair_hits_after as in check(), before and after repair.
  void repair(const Skeleton& skel, std::span<float> rotations, std::span<FrameStats> stats,
              std::span<std::int64_t> pair_hits_before, std::span<std::int64_t> pair_hits_after);

  // Pair-frames of valid frames seen by the detection passes of check() and repair() since
  // construction (repair's inner steps are not counted: their lane sets depend on the batching).
  BroadphaseCounters broadphase_counters() const;
  int batch_frames() const;
  // "baseline" or "avx2": the kernel variant chosen at construction, for benchmark records.
  const char* isa_name() const;
  // Off: every capsule pair-frame reaches the exact test (results are identical; for tests and perf).
  void set_broadphase_enabled(bool enabled);

  // Called by repair() after each batch it has detected and queued, with that batch's frame count, so a
  // caller can show progress inside one long call (method separate repairs a whole segment at once).
  // Only counts: results never depend on it. Empty by default.
  std::function<void(std::int64_t)> on_batch;

 private:
  void check_ordered(const Skeleton& skel, std::span<const float> rotations, std::span<FrameStats> stats,
                     std::span<std::int64_t> pair_hits, bool xyzw);
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace declash::engine
