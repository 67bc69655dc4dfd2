#include "engine/batch_engine.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "engine/assert.hpp"
#include "engine/batch_state.hpp"
#include "engine/scalar_reference.hpp"

namespace declash::engine {
namespace {

const BatchKernels& select_kernels(Isa isa) {
  if (isa == Isa::automatic) {
    // DECLASH_ISA overrides the cpuid choice; an avx2 request on a CPU without it falls back
    const char* forced = std::getenv("DECLASH_ISA");
    if (forced && std::strcmp(forced, "baseline") == 0) isa = Isa::baseline;
    else isa = cpu_has_avx2() ? Isa::avx2 : Isa::baseline;
  }
  if (isa == Isa::avx2) {
    DECLASH_ASSERT(cpu_has_avx2());
    return batch_kernels_avx2();
  }
  return batch_kernels_baseline();
}

EnergyParts lane_parts(const BatchState& state, int lane) {
  const auto f = static_cast<std::size_t>(lane);
  return {state.energy_sphere[f], state.energy_capsule[f], state.energy_total[f], state.penetration[f]};
}

// detection result of one lane: invalid, clean, or colliding (unchanged until repaired)
FrameStats detection_stats(const BatchState& state, int lane) {
  FrameStats stats;
  if (!state.valid[lane]) {
    stats.status = FrameStatus::invalid;
    return stats;
  }
  stats.before = lane_parts(state, lane);
  stats.after = stats.before;
  stats.status = stats.before.total == 0.0f ? FrameStatus::clean : FrameStatus::unchanged;
  return stats;
}

}  // namespace

bool cpu_has_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

struct BatchEngine::State {
  State(const Params& p, int max_joints, int frames, Isa isa)
      : params(p),
        kernels(select_kernels(isa)),
        batch_frames(frames),
        model(max_joints),
        detect(max_joints, frames),
        fix(max_joints, frames),
        queue(static_cast<std::size_t>(frames)) {}

  // fk, broadphase over the valid lanes (counted), energies
  void detect_batch(const BatchModel& m, std::int64_t* pair_hits) {
    BatchState& s = detect.state();
    kernels.forward_kinematics(m, s);
    kernels.cull_capsule_pairs(m, s, s.valid, true);
    kernels.energy(m, s, pair_hits);
  }

  // repairs the queued colliding frames in place and completes their stats
  void flush(const BatchModel& m, float* rotations, std::span<FrameStats> stats, std::int64_t* pair_hits_after) {
    if (queued == 0) return;
    BatchState& s = fix.state();
    kernels.gather(m, s, rotations, queue.data(), queued);
    kernels.repair(m, s, params.method, pair_hits_after);
    kernels.scatter(m, s, rotations, queue.data(), queued);
    for (int l = 0; l < queued; ++l) {
      DECLASH_ASSERT(s.valid[l]);
      FrameStats& out = stats[static_cast<std::size_t>(queue[static_cast<std::size_t>(l)])];
      out.after = lane_parts(s, l);
      out.steps = s.steps[l];
      out.status = scalar::classify(out.before, out.after, params.tolerance);
    }
    queued = 0;
  }

  Params params;
  const BatchKernels& kernels;
  int batch_frames;
  bool broadphase = true;
  BatchModelStore model;
  BatchStateStore detect;  // detection batches, in frame order
  BatchStateStore fix;     // repair batches, compacted colliding frames
  std::vector<std::int64_t> queue;  // frame indices waiting for a repair batch
  int queued = 0;
};

BatchEngine::BatchEngine(const Params& params, int max_joints, int batch_frames)
    : BatchEngine(params, max_joints, batch_frames, Isa::automatic) {}

BatchEngine::BatchEngine(const Params& params, int max_joints, int batch_frames, Isa isa)
    : state_(std::make_unique<State>(params, max_joints, batch_frames, isa)) {}

BatchEngine::~BatchEngine() = default;

void BatchEngine::check(const Skeleton& skel, std::span<const float> rotations, std::span<FrameStats> stats,
                        std::span<std::int64_t> pair_hits) {
  State& st = *state_;
  const std::size_t frame_floats = static_cast<std::size_t>(skel.num_joints) * 4;
  const std::size_t n = stats.size();
  DECLASH_ASSERT(rotations.size() == n * frame_floats);
  DECLASH_ASSERT(pair_hits.size() == static_cast<std::size_t>(skel.num_pairs()));
  const BatchModel& m = st.model.bind(skel, st.params, st.broadphase);
  BatchState& s = st.detect.state();

  for (std::size_t begin = 0; begin < n; begin += static_cast<std::size_t>(st.batch_frames)) {
    const int count = static_cast<int>(std::min(n - begin, static_cast<std::size_t>(st.batch_frames)));
    st.kernels.gather(m, s, rotations.data() + begin * frame_floats, nullptr, count);
    st.detect_batch(m, pair_hits.data());
    for (int f = 0; f < count; ++f) stats[begin + static_cast<std::size_t>(f)] = detection_stats(s, f);
  }
}

void BatchEngine::repair(const Skeleton& skel, std::span<float> rotations, std::span<FrameStats> stats,
                         std::span<std::int64_t> pair_hits_before, std::span<std::int64_t> pair_hits_after) {
  State& st = *state_;
  const std::size_t frame_floats = static_cast<std::size_t>(skel.num_joints) * 4;
  const std::size_t n = stats.size();
  DECLASH_ASSERT(rotations.size() == n * frame_floats);
  DECLASH_ASSERT(pair_hits_before.size() == static_cast<std::size_t>(skel.num_pairs()));
  DECLASH_ASSERT(pair_hits_after.size() == static_cast<std::size_t>(skel.num_pairs()));
  const BatchModel& m = st.model.bind(skel, st.params, st.broadphase);
  BatchState& s = st.detect.state();
  const std::size_t lanes = static_cast<std::size_t>(s.lanes);
  st.queued = 0;

  for (std::size_t begin = 0; begin < n; begin += static_cast<std::size_t>(st.batch_frames)) {
    const int count = static_cast<int>(std::min(n - begin, static_cast<std::size_t>(st.batch_frames)));
    st.kernels.gather(m, s, rotations.data() + begin * frame_floats, nullptr, count);
    st.detect_batch(m, pair_hits_before.data());
    for (int f = 0; f < count; ++f) {
      const std::size_t frame = begin + static_cast<std::size_t>(f);
      stats[frame] = detection_stats(s, f);
      if (stats[frame].status == FrameStatus::unchanged) {
        // colliding: queue it for a compacted repair batch
        st.queue[static_cast<std::size_t>(st.queued++)] = static_cast<std::int64_t>(frame);
        if (st.queued == st.batch_frames) st.flush(m, rotations.data(), stats, pair_hits_after.data());
      } else if (stats[frame].status == FrameStatus::clean && s.renormalized[f]) {
        // clean but renormalised on request: the output carries the normalised quaternions
        float* out = rotations.data() + frame * frame_floats;
        for (std::size_t j = 0; j < static_cast<std::size_t>(skel.num_joints); ++j)
          for (std::size_t c = 0; c < 4; ++c) out[4 * j + c] = s.local_q[(4 * j + c) * lanes + static_cast<std::size_t>(f)];
      }
      // clean and invalid frames are otherwise never written
    }
  }
  st.flush(m, rotations.data(), stats, pair_hits_after.data());
}

BroadphaseCounters BatchEngine::broadphase_counters() const {
  const BatchState& s = state_->detect.state();
  return {s.pairs_tested, s.pairs_culled};
}

int BatchEngine::batch_frames() const { return state_->batch_frames; }

const char* BatchEngine::isa_name() const { return state_->kernels.isa; }

void BatchEngine::set_broadphase_enabled(bool enabled) { state_->broadphase = enabled; }

}  // namespace declash::engine
