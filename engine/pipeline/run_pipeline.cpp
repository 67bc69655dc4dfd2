#include "engine/pipeline/run_pipeline.hpp"

#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <memory>
#include <numeric>

#include "engine/assert.hpp"
#include "engine/batch_engine.hpp"
#include "engine/pipeline/clip_segments.hpp"
#include "engine/pipeline/input_checksum.hpp"
#include "engine/pipeline/shard_context.hpp"
#include "engine/pipeline/slide_charts.hpp"
#include "engine/pipeline/written_frames.hpp"
#include "engine/methods/repair_method.hpp"

namespace declash::engine {
namespace {

// frames between two frames_computed reports, in batches
constexpr std::size_t kBatchesPerReport = 4;

// One shard in flight: its frames (with temporal context on both sides), their stats and the pair counts
// of its core frames. A fixed pool of these is allocated up front and recycled.
struct ShardSlot {
  std::int64_t begin = 0;        // core range [begin, begin + count): what this shard writes
  std::int64_t count = 0;
  FrameBlock frames;             // read range: core plus context, within [0, N)
  std::vector<FrameStats> stats; // one per frame of `frames`
  FrameBlock core;               // the core alone, when context was read (else unused)
  std::vector<FrameStats> core_stats;
  std::vector<std::uint64_t> frame_hash;  // InputChecksum::frame_hash of each core frame
  std::vector<float> slide_slots;         // the slide joints' slots as read, while their charts are on
  std::vector<std::int64_t> hits_before;
  std::vector<std::int64_t> hits_after;
  BroadphaseCounters broadphase;
  // what the parallel stage threw for this shard (bad data found in finish_read, a refused written
  // frame), thrown again by the write stage: in frame order, so the first bad shard is the one named
  // whatever the thread count and timing
  std::exception_ptr error;
  std::atomic<bool> in_use{false};
};

// what a shard writes: its core, cut out of the frames read when context was read around it
bool has_context(const ShardSlot& slot) { return slot.frames.begin != slot.begin || slot.frames.count != slot.count; }
const FrameBlock& written_block(const ShardSlot& slot) { return has_context(slot) ? slot.core : slot.frames; }
const std::vector<FrameStats>& written_stats(const ShardSlot& slot) {
  return has_context(slot) ? slot.core_stats : slot.stats;
}

}  // namespace

void accumulate_frame(ClipSummary& sum, const FrameStats& s) {
  ++sum.frames;
  if (s.before.total > 0.0f) {
    ++sum.colliding_before;
    if (s.after.penetration <= 1e-4f) ++sum.after_within_0p1mm;
    if (s.after.penetration <= 1e-3f) ++sum.after_within_1mm;
    if (s.after.total == 0.0f) ++sum.after_zero_energy;
  }
  if (s.after.total > 0.0f) ++sum.colliding_after;
  ++sum.status_count[static_cast<int>(s.status)];
  sum.energy_before += static_cast<double>(s.before.total);
  sum.energy_after += static_cast<double>(s.after.total);
  sum.max_penetration_before = std::max(sum.max_penetration_before, s.before.penetration);
  sum.max_penetration_after = std::max(sum.max_penetration_after, s.after.penetration);
}

namespace {

class ShardRunner {
 public:
  ShardRunner(const MotionHeader& header, const Params& params, const PipelineOptions& options)
      : header_(header), params_(params), options_(options), segments_(header),
        skeletons_(build_clip_skeletons(header, params, options.pair_rules)), slides_(header.skeleton),
        base_(build_skeleton(header.skeleton, params, options.pair_rules)),
        context_(options.repair ? context_frames(params) : 0) {
    const int workers = tbb::this_task_arena::max_concurrency();
    for (int w = 0; w < workers; ++w)
      engines_.push_back(std::make_unique<BatchEngine>(params, header.num_joints(), options.batch_frames));
  }

  const Skeleton& base() const { return base_; }
  int context() const { return context_; }

  // The skeleton of the frames of clip `clip` (-1: frames outside every clip).
  const Skeleton& skeleton_of(int clip) const { return clip < 0 ? base_ : skeletons_[clip]; }

  // Runs the engine over one shard on the calling worker thread.
  void compute(ShardSlot& slot) {
    BatchEngine& engine = *engines_[tbb::this_task_arena::current_thread_index()];
    const int joints = header_.num_joints();
    const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
    // broadphase counters cover the detection of core frames only, never context frames
    const BroadphaseCounters start = engine.broadphase_counters();
    slot.broadphase = {};
    std::fill(slot.hits_before.begin(), slot.hits_before.end(), 0);
    std::fill(slot.hits_after.begin(), slot.hits_after.end(), 0);
    slot.stats.resize(static_cast<std::size_t>(slot.frames.count));
    slides_.put_on(slot.frames, slot.slide_slots);

    segments_.for_each(slot.frames.begin, slot.frames.count, [&](std::int64_t first, std::int64_t n, int clip) {
      const std::size_t offset = static_cast<std::size_t>(first - slot.frames.begin);
      std::span<float> rotations(slot.frames.local_rotation.data() + offset * per_frame,
                                 static_cast<std::size_t>(n) * per_frame);
      std::span<FrameStats> stats(slot.stats.data() + offset, static_cast<std::size_t>(n));
      const Skeleton& skel = skeleton_of(clip);
      if (!options_.repair || context_ == 0) {
        // every frame is computed on its own here, so a segment runs in pieces and progress is reported
        // while a long shard computes (a seed repair with many steps); results do not depend on the pieces
        const std::size_t piece = static_cast<std::size_t>(std::max(1, options_.batch_frames)) * kBatchesPerReport;
        for (std::size_t done = 0; done < stats.size(); done += piece) {
          const std::size_t count = std::min(piece, stats.size() - done);
          const auto part = rotations.subspan(done * per_frame, count * per_frame);
          if (!options_.repair) engine.check(skel, part, stats.subspan(done, count), slot.hits_before);
          else engine.repair(skel, part, stats.subspan(done, count), slot.hits_before, slot.hits_after);
          if (options_.frames_computed) options_.frames_computed(static_cast<std::int64_t>(count));
        }
      } else {
        // with context, pair hits must count core frames only: count them with check() on the core part
        repair_with_context(engine, skel, slot, first, n, rotations, stats);
      }
    });
    if (!options_.repair) std::copy(slot.hits_before.begin(), slot.hits_before.end(), slot.hits_after.begin());

    if (context_ == 0 || !options_.repair) {
      const BroadphaseCounters end = engine.broadphase_counters();
      slot.broadphase = {end.tested - start.tested, end.culled - start.culled};
    }
    if (options_.repair) refresh_moved_coordinates(slot);
    slides_.take_off(slot.frames, slot.slide_slots, slot.stats);
    if (slot.frames.begin != slot.begin || slot.frames.count != slot.count) cut_core(slot);
  }

 private:
  void repair_with_context(BatchEngine& engine, const Skeleton& skel, ShardSlot& slot, std::int64_t first,
                           std::int64_t n, std::span<float> rotations, std::span<FrameStats> stats) {
    const std::size_t per_frame = rotations.size() / static_cast<std::size_t>(n);
    const std::int64_t core_first = std::max(first, slot.begin);
    const std::int64_t core_last = std::min(first + n, slot.begin + slot.count);
    const bool has_core = core_last > core_first;
    std::vector<FrameStats>& scratch = scratch_stats_[tbb::this_task_arena::current_thread_index()];
    auto core_rotations = [&] {
      return rotations.subspan(static_cast<std::size_t>(core_first - first) * per_frame,
                               static_cast<std::size_t>(core_last - core_first) * per_frame);
    };
    if (has_core) {
      scratch.resize(static_cast<std::size_t>(core_last - core_first));
      const BroadphaseCounters start = engine.broadphase_counters();
      engine.check(skel, core_rotations(), scratch, slot.hits_before);
      const BroadphaseCounters end = engine.broadphase_counters();
      slot.broadphase.tested += end.tested - start.tested;
      slot.broadphase.culled += end.culled - start.culled;
    }
    std::vector<std::int64_t>& ignored = scratch_hits_[tbb::this_task_arena::current_thread_index()];
    ignored.resize(slot.hits_after.size());
    // progress while the segment repairs: its core frames, spread over the batches as they are scanned
    std::int64_t scanned = 0, reported = 0;
    const std::int64_t core = has_core ? core_last - core_first : 0;
    if (options_.frames_computed && core > 0)
      engine.on_batch = [&](std::int64_t frames) {
        scanned += frames;
        const std::int64_t due = scanned * core / n;
        if (due > reported) options_.frames_computed(due - reported);
        reported = std::max(reported, due);
      };
    engine.repair(skel, rotations, stats, ignored, ignored);
    engine.on_batch = nullptr;
    if (has_core) engine.check(skel, core_rotations(), scratch, slot.hits_after);
  }

  // the joint coordinates of every frame the repair moved, from the pose it wrote (nearest the old ones)
  void refresh_moved_coordinates(ShardSlot& slot) const {
    if (slot.frames.joint_position.empty()) return;
    const std::size_t per_frame = static_cast<std::size_t>(header_.num_joints()) * 4;
    const std::size_t coordinates = slot.frames.joint_position.size() / static_cast<std::size_t>(slot.frames.count);
    for (std::size_t f = 0; f < slot.stats.size(); ++f) {
      // clean, unchanged and invalid frames keep their pose (slides: SlideCharts::take_off)
      if (!pose_moved(slot.stats[f].status)) continue;
      refresh_coordinates(header_.skeleton.joint_dof, coordinate_offsets_, slot.frames.local_rotation.data() + f * per_frame,
                          slot.frames.joint_position.data() + f * coordinates);
    }
  }

  void cut_core(ShardSlot& slot) const {
    const int joints = header_.num_joints();
    const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
    const std::size_t skip = static_cast<std::size_t>(slot.begin - slot.frames.begin);
    slot.core.begin = slot.begin;
    const std::size_t coordinates = slot.frames.joint_position.size() / static_cast<std::size_t>(slot.frames.count);
    slot.core.resize(slot.count, joints, static_cast<int>(coordinates));
    std::copy_n(slot.frames.joint_position.begin() + static_cast<std::ptrdiff_t>(skip * coordinates),
                static_cast<std::ptrdiff_t>(static_cast<std::size_t>(slot.count) * coordinates),
                slot.core.joint_position.begin());
    std::copy_n(slot.frames.local_rotation.begin() + static_cast<std::ptrdiff_t>(skip * per_frame),
                static_cast<std::ptrdiff_t>(static_cast<std::size_t>(slot.count) * per_frame),
                slot.core.local_rotation.begin());
    std::copy_n(slot.frames.root_translation.begin() + static_cast<std::ptrdiff_t>(skip * 3),
                static_cast<std::ptrdiff_t>(slot.count * 3), slot.core.root_translation.begin());
    slot.core_stats.assign(slot.stats.begin() + static_cast<std::ptrdiff_t>(skip),
                           slot.stats.begin() + static_cast<std::ptrdiff_t>(skip + static_cast<std::size_t>(slot.count)));
  }

  const MotionHeader& header_;
  const Params& params_;
  const PipelineOptions& options_;
  ClipSegments segments_;
  std::vector<Skeleton> skeletons_;
  SlideCharts slides_;
  std::vector<int> coordinate_offsets_ = coordinate_offsets(header_.skeleton.joint_dof);
  Skeleton base_;
  int context_;
  std::vector<std::unique_ptr<BatchEngine>> engines_;
  // per-worker scratch of the context path, indexed by worker slot
  std::vector<std::vector<FrameStats>> scratch_stats_ =
      std::vector<std::vector<FrameStats>>(static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()));
  std::vector<std::vector<std::int64_t>> scratch_hits_ =
      std::vector<std::vector<std::int64_t>>(static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()));
};

// hashes the core frames as read, before compute changes them
void hash_core_frames(ShardSlot& slot, int joints) {
  slot.frame_hash.resize(static_cast<std::size_t>(slot.count));
  InputChecksum::hash_frames(slot.frames, joints, slot.begin, slot.count, slot.frame_hash.data());
}

}  // namespace

RunSummary start_summary(const Skeleton& base, std::size_t clips, const Params& params, bool repair) {
  RunSummary summary;
  summary.repaired = repair;
  summary.params = params;
  summary.clips.resize(clips);
  for (int k = 0; k < base.num_pairs(); ++k) {
    PairSummary p;
    p.name = pair_name(base, k);
    p.capsule = k >= static_cast<int>(base.sphere_pairs.size());
    if (!p.capsule) {
      p.a = base.sphere_pairs[k].i;
      p.b = base.sphere_pairs[k].j;
    } else {
      const BonePair bp = base.capsule_pairs[k - base.sphere_pairs.size()];
      p.a = bp.m;
      p.b = bp.n;
    }
    summary.pairs.push_back(std::move(p));
  }
  for (const JointPair p : base.rest_excluded_sphere_pairs)
    summary.rest_excluded_pairs.push_back(base.joint_name[p.i] + " ~ " + base.joint_name[p.j]);
  for (const BonePair p : base.rest_excluded_capsule_pairs) {
    auto bone = [&](int b) { return base.joint_name[base.joint_parent[b]] + "-" + base.joint_name[b]; };
    summary.rest_excluded_pairs.push_back(bone(p.m) + " ~ " + bone(p.n));
  }
  return summary;
}

int context_frames(const Params& params) { return make_method(params)->context_frames(); }

std::vector<Skeleton> build_clip_skeletons(const MotionHeader& header, const Params& params, const PairRules& rules) {
  const Skeleton base = build_skeleton(header.skeleton, params, rules);
  std::vector<Skeleton> skeletons;
  const std::size_t per_clip = static_cast<std::size_t>(header.num_joints()) * 3;
  for (std::size_t k = 0; k < header.clips.size(); ++k) {
    if (header.clip_joint_offset.empty()) {
      skeletons.push_back(base);
      continue;
    }
    SkeletonSpec spec = header.skeleton;
    spec.joint_offset.assign(header.clip_joint_offset.begin() + static_cast<std::ptrdiff_t>(k * per_clip),
                             header.clip_joint_offset.begin() + static_cast<std::ptrdiff_t>((k + 1) * per_clip));
    Skeleton skel = build_skeleton(spec, params, rules);
    // same pairs as the base skeleton, so pair statistics add up across clips
    skel.sphere_pairs = base.sphere_pairs;
    skel.capsule_pairs = base.capsule_pairs;
    skel.rest_excluded_sphere_pairs = base.rest_excluded_sphere_pairs;
    skel.rest_excluded_capsule_pairs = base.rest_excluded_capsule_pairs;
    skel.excluded_pairs = base.excluded_pairs;
    skel.included_pairs = base.included_pairs;
    skeletons.push_back(std::move(skel));
  }
  return skeletons;
}

namespace {

RunSummary run_in_arena(FrameSource& source, FrameSink& sink, const Params& params, const PipelineOptions& options) {
  const MotionHeader& header = source.header();
  const std::int64_t first_frame = std::clamp<std::int64_t>(options.frame_begin, 0, header.num_frames);
  const std::int64_t end_frame = options.frame_end < 0 ? header.num_frames
                                                       : std::clamp(options.frame_end, first_frame, header.num_frames);
  const std::int64_t total_frames = end_frame - first_frame;
  const std::int64_t chunk = std::max<std::int64_t>(1, source.chunk_frames());
  const std::int64_t shard = std::max<std::int64_t>(1, (options.shard_frames + chunk - 1) / chunk) * chunk;

  // the model's skeleton: the run's shapes over the file's (the checksum below still hashes the input's)
  MotionHeader model_header;
  if (options.shapes != nullptr) {
    model_header = header;
    model_header.skeleton = *options.shapes;
  }
  ShardRunner runner(options.shapes != nullptr ? model_header : header, params, options);
  const Skeleton& base = runner.base();
  const int context = runner.context();
  const std::size_t pairs = static_cast<std::size_t>(base.num_pairs());

  RunSummary summary = start_summary(base, header.clips.size(), params, options.repair);

  // the slot pool: allocated once, recycled in token order (tokens leave the serial writer in order)
  const int threads = tbb::this_task_arena::max_concurrency();
  const int tokens = std::max(2, threads * std::max(1, options.tokens_per_thread));
  std::vector<std::unique_ptr<ShardSlot>> pool;
  for (int t = 0; t < tokens; ++t) {
    auto slot = std::make_unique<ShardSlot>();
    slot->hits_before.resize(pairs);
    slot->hits_after.resize(pairs);
    pool.push_back(std::move(slot));
  }

  InputChecksum checksum;
  checksum.add_skeleton(header);
  ClipSegments segments(header);
  std::int64_t next = first_frame;
  std::int64_t issued = 0;
  std::int64_t done = 0;

  auto read_stage = [&](tbb::flow_control& fc) -> ShardSlot* {
    if (next >= end_frame) {
      fc.stop();
      return nullptr;
    }
    ShardSlot& slot = *pool[static_cast<std::size_t>(issued++ % tokens)];
    DECLASH_ASSERT(!slot.in_use.exchange(true));
    slot.begin = next;
    slot.error = nullptr;
    slot.count = std::min((next / shard + 1) * shard, end_frame) - next;  // on the whole run's shard grid
    next += slot.count;
    const std::int64_t read_begin = std::max<std::int64_t>(0, slot.begin - context);
    const std::int64_t read_end = std::min(header.num_frames, slot.begin + slot.count + context);
    source.start_read(read_begin, read_end - read_begin, slot.frames);
    slot.frames.begin = read_begin;
    return &slot;
  };
  auto compute_stage = [&](ShardSlot* slot) -> ShardSlot* {
    const ComputingShard marker(slot->begin, slot->count);  // named in a crash report
    try {
      source.finish_read(slot->frames);
      hash_core_frames(*slot, header.num_joints());
      runner.compute(*slot);
      // on the workers; a check changes no frame and writes none, so only a repair has frames to check
      if (options.repair) check_written_frames(written_block(*slot), written_stats(*slot), params);
      sink.prepare(written_block(*slot));
    } catch (...) {
      slot->error = std::current_exception();
    }
    return slot;
  };
  auto write_stage = [&](ShardSlot* slot) {
    if (slot->error) std::rethrow_exception(slot->error);
    const FrameBlock& block = written_block(*slot);
    const std::vector<FrameStats>& stats = written_stats(*slot);
    sink.write(block, stats);
    sink.input_hashes(slot->begin, slot->frame_hash);
    for (const std::uint64_t h : slot->frame_hash) checksum.add_frame_hash(h);
    segments.for_each(slot->begin, slot->count, [&](std::int64_t first, std::int64_t n, int clip) {
      for (std::int64_t f = first; f < first + n; ++f) {
        const FrameStats& s = stats[static_cast<std::size_t>(f - slot->begin)];
        if (clip >= 0) accumulate_frame(summary.clips[static_cast<std::size_t>(clip)], s);
        accumulate_frame(summary.total, s);
      }
    });
    for (std::size_t k = 0; k < pairs; ++k) {
      summary.pairs[k].frames_before += slot->hits_before[k];
      summary.pairs[k].frames_after += slot->hits_after[k];
    }
    summary.broadphase.tested += slot->broadphase.tested;
    summary.broadphase.culled += slot->broadphase.culled;
    done += slot->count;
    slot->in_use.store(false);
    if (options.progress) options.progress(done, total_frames);
  };

  tbb::parallel_pipeline(static_cast<std::size_t>(tokens),
                         tbb::make_filter<void, ShardSlot*>(tbb::filter_mode::serial_in_order, read_stage) &
                             tbb::make_filter<ShardSlot*, ShardSlot*>(tbb::filter_mode::parallel, compute_stage) &
                             tbb::make_filter<ShardSlot*, void>(tbb::filter_mode::serial_in_order, write_stage));

  summary.input_checksum = checksum.value();
  summary.threads = threads;
  return summary;
}

}  // namespace

RunSummary run_pipeline(FrameSource& source, FrameSink& sink, const Params& params, const PipelineOptions& options) {
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  RunSummary summary = arena.execute([&] { return run_in_arena(source, sink, params, options); });
  sink.finish(summary);
  return summary;
}

}  // namespace declash::engine
