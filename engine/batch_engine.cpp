#include "engine/batch_engine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <vector>

#include "engine/assert.hpp"
#include "engine/batch_state.hpp"
#include "engine/methods/repair_method.hpp"
#include "engine/scalar_reference.hpp"
#include "engine/temporal_falloff.hpp"

namespace declash::engine {
namespace {

const BatchKernels& select_kernels(Isa isa) {
  if (isa == Isa::automatic) {
    // DECLASH_ISA overrides the cpuid choice; an avx2 request on a CPU without it (or on a target
    // without the x86-64-v3 variant, such as aarch64) falls back to baseline
    const char* forced = std::getenv("DECLASH_ISA");
    if (forced && std::strcmp(forced, "baseline") == 0) isa = Isa::baseline;
    else isa = cpu_has_avx2() ? Isa::avx2 : Isa::baseline;
  }
  if (isa == Isa::avx2) {
    DECLASH_ASSERT(cpu_has_avx2());
#if DECLASH_KERNEL_AVX2
    return batch_kernels_avx2();
#endif
  }
  return batch_kernels_baseline();
}

// largest change of any joint's rotation between an AoS frame and lane `lane` of local_q
float lane_rotation_change(const BatchState& state, int joints, const float* frame, int lane) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  float largest = 0.0f;
  for (int j = 0; j < joints; ++j) {
    const float* column = state.local_q + static_cast<std::size_t>(j) * 4 * n + static_cast<std::size_t>(lane);
    const float q[4] = {column[0], column[n], column[2 * n], column[3 * n]};
    largest = std::max(largest, largest_rotation_change(frame + 4 * j, q, 1));
  }
  return largest;
}

// lane `lane` of anchor_q <- the AoS frame, each joint normalised and on local_q's side of the sphere (the
// pose a capped repair measures its joints' turns from)
void anchor_lane(BatchState& state, int joints, const float* frame, int lane) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  for (int j = 0; j < joints; ++j) {
    const std::size_t column = static_cast<std::size_t>(j) * 4 * n + static_cast<std::size_t>(lane);
    const float* q = state.local_q + column;
    const float* a = frame + 4 * j;
    const float dot = a[0] * q[0] + a[1] * q[n] + a[2] * q[2 * n] + a[3] * q[3 * n];
    const float norm = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3]);
    const float scale = (dot < 0.0f ? -1.0f : 1.0f) / (norm > 0.0f ? norm : 1.0f);
    for (std::size_t c = 0; c < 4; ++c) state.anchor_q[column + c * n] = scale * a[c];
  }
}

// lane `lane` of local_q <- the AoS frame
void restore_lane(BatchState& state, int joints, const float* frame, int lane) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  for (int j = 0; j < joints; ++j) {
    float* column = state.local_q + static_cast<std::size_t>(j) * 4 * n + static_cast<std::size_t>(lane);
    for (std::size_t c = 0; c < 4; ++c) column[c * n] = frame[4 * j + static_cast<int>(c)];
  }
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
#if DECLASH_KERNEL_AVX2
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;  // this target has no x86-64-v3 variant (engine/CMakeLists.txt)
#endif
}

struct BatchEngine::State {
  State(const Params& p, int max_joints, int frames, Isa isa)
      : params(p),
        method(make_method(p)),
        kernels(select_kernels(isa)),
        batch_frames(frames),
        model(max_joints),
        inflated(max_joints),
        detect(max_joints, frames),
        fix(max_joints, frames),
        queue(static_cast<std::size_t>(frames)),
        check_queue(static_cast<std::size_t>(frames)),
        polish_queue(static_cast<std::size_t>(frames)) {}

  // fk, broadphase over the valid lanes (counted), energies
  void detect_batch(const BatchModel& m, std::int64_t* pair_hits) {
    BatchState& s = detect.state();
    kernels.forward_kinematics(m, s);
    kernels.cull_pairs(m, s, s.valid, true);
    kernels.energy(m, s, pair_hits);
  }

  // repairs the queued frames in place and completes their stats. reference (nullable): the frames
  // before any change, for rotation_change and restoring (else the frames as queued). A polished frame
  // was clean before the temporal falloff moved it into collision: it is `smoothed` when the polish
  // clears it (E = 0) and otherwise gets its original bits back, `clean` again. Pair hits are counted
  // later, on the poses finally written (count_written).
  void flush(const BatchModel& m, float* rotations, const float* reference, std::span<FrameStats> stats, bool polish) {
    if (queued == 0) return;
    BatchState& s = fix.state();
    const std::size_t frame_floats = static_cast<std::size_t>(m.num_joints) * 4;
    kernels.gather(m, s, rotations, queue.data(), queued);
    // a capped repair measures each joint's turn from the original frames where the engine keeps them
    // (a temporal method): a polish starts from a blended pose, not from the original
    s.anchored = reference != nullptr && m.joint_caps > 0;
    if (s.anchored)
      for (int l = 0; l < queued; ++l)
        anchor_lane(s, m.num_joints, reference + static_cast<std::size_t>(queue[static_cast<std::size_t>(l)]) * frame_floats, l);
    kernels.repair(m, s, params.method, nullptr);
    s.anchored = false;
    for (int l = 0; l < queued; ++l) {
      DECLASH_ASSERT(s.valid[l]);
      const std::size_t frame = static_cast<std::size_t>(queue[static_cast<std::size_t>(l)]);
      FrameStats& out = stats[frame];
      out.after = lane_parts(s, l);
      out.steps += s.steps[l];
      const float* before = (reference ? reference : rotations) + frame * frame_floats;
      if (polish) {
        out.status = FrameStatus::smoothed;
        if (out.after.total > 0.0f) {
          // a smoothing that cannot be made clean is dropped: the frame was clean, and stays so
          restore_lane(s, m.num_joints, before, l);
          out.after = out.before;
          out.status = FrameStatus::clean;
        }
      } else {
        out.status = scalar::classify(out.before, out.after, params.tolerance);
        if (method->writes_only_repairs() && out.status != FrameStatus::repaired) {
          // separate writes a frame only when it repairs it: one it cannot (e.g. coincident joints, which
          // have no direction to separate along) keeps its original bits instead of drifting off
          restore_lane(s, m.num_joints, before, l);
          out.after = out.before;
          out.status = FrameStatus::unchanged;
        }
      }
      out.rotation_change = lane_rotation_change(s, m.num_joints, before, l);
    }
    kernels.scatter(m, s, rotations, queue.data(), queued);
    queued = 0;
  }

  // The engine's side of a method's finish(): the span of one repair() call and the re-check of the
  // frames the method moved there.
  struct Span final : SpanRepair {
    Span(State& st, const BatchModel& m, std::span<float> r, std::span<FrameStats> s)
        : state(st), model(m), frames(r), frame_stats(s) {}
    int joints() const override { return model.num_joints; }
    std::span<const float> original() const override { return {state.original_frames.data(), frames.size()}; }
    std::span<float> rotations() override { return frames; }
    std::span<const FrameStats> stats() const override { return frame_stats; }
    void recheck(std::span<const std::uint8_t> moved, std::span<const FalloffRole> role) override {
      state.recheck(model, frames, frame_stats, moved, role);
    }
    State& state;
    const BatchModel& model;
    std::span<float> frames;
    std::span<FrameStats> frame_stats;
  };

  // re-checks the frames a method's finish moved and polishes those it made collide (SpanRepair::recheck)
  void recheck(const BatchModel& m, std::span<float> rotations, std::span<FrameStats> stats,
               std::span<const std::uint8_t> moved, std::span<const FalloffRole> role) {
    const std::size_t n = stats.size();
    const std::size_t frame_floats = static_cast<std::size_t>(m.num_joints) * 4;
    DECLASH_ASSERT(moved.size() >= n && role.size() >= n);
    // the method's blend moved whole rotations: put a robot's joints back on their degrees of freedom
    if (m.joint_motion != nullptr)
      for (std::size_t g = 0; g < n; ++g)
        if (moved[g] != 0) project_frame_to_joints(m.num_joints, m.joint_motion, m.joint_constants, rotations.data() + g * frame_floats);
    // re-check the moved frames in detection batches (not counted: repair's inner passes never are)
    const BatchState& s = detect.state();
    std::size_t f = 0;
    while (const int count = detect_next(m, rotations, n, f, [&](std::size_t g) { return moved[g] != 0; }, nullptr)) {
      for (int l = 0; l < count; ++l) {
        const std::size_t frame = static_cast<std::size_t>(check_queue[static_cast<std::size_t>(l)]);
        FrameStats& out = stats[frame];
        const bool was_clean = role[frame] == FalloffRole::target;
        out.after = lane_parts(s, l);
        out.status = was_clean ? FrameStatus::smoothed : scalar::classify(out.before, out.after, params.tolerance);
        out.rotation_change = largest_rotation_change(original_frames.data() + frame * frame_floats,
                                                      rotations.data() + frame * frame_floats, m.num_joints);
        if (out.after.total > 0.0f) {
          // the blend made it collide (or left a repaired frame colliding): polish it from the blended pose
          (was_clean ? queue : polish_queue)[static_cast<std::size_t>(was_clean ? queued++ : polish_queued++)] =
              static_cast<std::int64_t>(frame);
          if (queued == batch_frames) flush(m, rotations.data(), original_frames.data(), stats, true);
          if (polish_queued == batch_frames) flush_sources(m, rotations.data(), stats);
        }
      }
    }
    flush_sources(m, rotations.data(), stats);
    flush(m, rotations.data(), original_frames.data(), stats, true);
  }

  // polishes the queued repaired frames that the smoothing left colliding (they keep a repair status)
  void flush_sources(const BatchModel& m, float* rotations, std::span<FrameStats> stats) {
    std::swap(queue, polish_queue);
    std::swap(queued, polish_queued);
    flush(m, rotations, original_frames.data(), stats, false);
    std::swap(queue, polish_queue);
    std::swap(queued, polish_queued);
  }

  // Detects, as they stand in rotations, the next batch of frames in [from, n) (of those selected), in
  // the detection state; advances `from` past them and returns how many (their indices in check_queue).
  // Pair hits go to pair_hits when it is given; the broadphase counters are not touched.
  template <class Selected>
  int detect_next(const BatchModel& m, std::span<const float> rotations, std::size_t n, std::size_t& from,
                  Selected selected, std::int64_t* pair_hits) {
    BatchState& s = detect.state();
    int count = 0;
    for (; from < n && count < batch_frames; ++from)
      if (selected(from)) check_queue[static_cast<std::size_t>(count++)] = static_cast<std::int64_t>(from);
    if (count == 0) return 0;
    kernels.gather(m, s, rotations.data(), check_queue.data(), count);
    kernels.forward_kinematics(m, s);
    kernels.cull_pairs(m, s, s.valid, false);
    kernels.energy(m, s, pair_hits);
    return count;
  }

  // Detection of every frame the repair wrote (status neither clean nor invalid) as it now stands:
  // pair_hits_after counts these poses, and each frame's `after` is their energy. Clean frames carry
  // their input bits (E = 0, no hit). The status of every frame must agree with the pose written.
  void count_written(const BatchModel& m, std::span<const float> rotations, std::span<FrameStats> stats,
                     std::int64_t* pair_hits_after) {
    const BatchState& s = detect.state();
    auto written = [&](std::size_t g) {
      return stats[g].status != FrameStatus::clean && stats[g].status != FrameStatus::invalid;
    };
    std::size_t f = 0;
    while (const int count = detect_next(m, rotations, stats.size(), f, written, pair_hits_after)) {
      for (int l = 0; l < count; ++l) {
        FrameStats& out = stats[static_cast<std::size_t>(check_queue[static_cast<std::size_t>(l)])];
        // the same kernels on the same bits: the energy the repair reported is the written pose's
        DECLASH_ASSERT(s.valid[l] && lane_parts(s, l).total == out.after.total);
        out.after = lane_parts(s, l);
        DECLASH_ASSERT(status_agrees(out, params.tolerance));
      }
    }
  }

  // binds the detection model and, when the method descends on one, its inflated model
  const BatchModel& bind(const Skeleton& skel) {
    if (const std::optional<float> growth = method->inflation()) {
      inflated.bind_inflated(skel, params, broadphase, *growth);
      model.bind(skel, params, broadphase);
      model.link_inflated(&inflated.model());
      return model.model();
    }
    return model.bind(skel, params, broadphase);
  }

  Params params;
  std::unique_ptr<RepairMethod> method;
  const BatchKernels& kernels;
  int batch_frames;
  bool broadphase = true;
  BatchModelStore model;
  BatchModelStore inflated;  // the method's descent model (method->inflation())
  BatchStateStore detect;  // detection batches, in frame order
  BatchStateStore fix;     // repair batches, compacted colliding frames
  std::vector<std::int64_t> queue;  // frame indices waiting for a repair batch
  std::vector<std::int64_t> check_queue;   // frame indices of one re-check batch (recheck())
  std::vector<std::int64_t> polish_queue;  // repaired frames to polish again after smoothing
  int queued = 0;
  int polish_queued = 0;
  // when the method needs_original(), per call of repair(): the frames as they came in; grown to the
  // largest span seen and then reused (a pipeline worker allocates it once, for its first shard)
  std::vector<float> original_frames;
};

BatchEngine::BatchEngine(const Params& params, int max_joints, int batch_frames)
    : BatchEngine(params, max_joints, batch_frames, Isa::automatic) {}

BatchEngine::BatchEngine(const Params& params, int max_joints, int batch_frames, Isa isa)
    : state_(std::make_unique<State>(params, max_joints, batch_frames, isa)) {}

BatchEngine::~BatchEngine() = default;

void BatchEngine::check(const Skeleton& skel, std::span<const float> rotations, std::span<FrameStats> stats,
                        std::span<std::int64_t> pair_hits) {
  check_ordered(skel, rotations, stats, pair_hits, false);
}

void BatchEngine::check_xyzw(const Skeleton& skel, std::span<const float> rotations, std::span<FrameStats> stats,
                             std::span<std::int64_t> pair_hits) {
  check_ordered(skel, rotations, stats, pair_hits, true);
}

void BatchEngine::check_ordered(const Skeleton& skel, std::span<const float> rotations, std::span<FrameStats> stats,
                                std::span<std::int64_t> pair_hits, bool xyzw) {
  State& st = *state_;
  const std::size_t frame_floats = static_cast<std::size_t>(skel.num_joints) * 4;
  const std::size_t n = stats.size();
  DECLASH_ASSERT(rotations.size() == n * frame_floats);
  DECLASH_ASSERT(pair_hits.size() == static_cast<std::size_t>(skel.num_pairs()));
  const BatchModel& m = st.model.bind(skel, st.params, st.broadphase);
  BatchState& s = st.detect.state();
  const auto gather = xyzw ? st.kernels.gather_xyzw : st.kernels.gather;

  for (std::size_t begin = 0; begin < n; begin += static_cast<std::size_t>(st.batch_frames)) {
    const int count = static_cast<int>(std::min(n - begin, static_cast<std::size_t>(st.batch_frames)));
    gather(m, s, rotations.data() + begin * frame_floats, nullptr, count);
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
  const BatchModel& m = st.bind(skel);
  BatchState& s = st.detect.state();
  const std::size_t lanes = static_cast<std::size_t>(s.lanes);
  st.queued = 0;
  st.polish_queued = 0;
  const bool temporal = st.method->needs_original();
  if (temporal) {
    if (st.original_frames.size() < rotations.size()) st.original_frames.resize(rotations.size());
    std::copy(rotations.begin(), rotations.end(), st.original_frames.begin());
  }
  const float* reference = temporal ? st.original_frames.data() : nullptr;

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
        if (st.queued == st.batch_frames) st.flush(m, rotations.data(), reference, stats, false);
      } else if (stats[frame].status == FrameStatus::clean && s.renormalized[f]) {
        // clean but renormalised on request: the output carries the normalised quaternions
        float* out = rotations.data() + frame * frame_floats;
        for (std::size_t j = 0; j < static_cast<std::size_t>(skel.num_joints); ++j)
          for (std::size_t c = 0; c < 4; ++c) out[4 * j + c] = s.local_q[(4 * j + c) * lanes + static_cast<std::size_t>(f)];
      }
      // clean and invalid frames are otherwise never written
    }
    if (on_batch) on_batch(count);
  }
  st.flush(m, rotations.data(), reference, stats, false);
  State::Span span(st, m, rotations, stats);
  st.method->finish(span);
  st.count_written(m, rotations, stats, pair_hits_after.data());
}

BroadphaseCounters BatchEngine::broadphase_counters() const {
  const BatchState& s = state_->detect.state();
  return {s.pairs_tested, s.pairs_culled};
}

int BatchEngine::batch_frames() const { return state_->batch_frames; }

const char* BatchEngine::isa_name() const { return state_->kernels.isa; }

void BatchEngine::set_broadphase_enabled(bool enabled) { state_->broadphase = enabled; }

}  // namespace declash::engine
