#pragma once
// The dataset-scale run: a serial in-order read of chunk-aligned shards, parallel check or repair of each
// shard on the worker threads, and a serial in-order write (oneTBB parallel_pipeline). At most
// `tokens` shards are in flight, and their buffers are allocated once and reused, so memory stays flat
// however large the input. Output does not depend on the thread count, shard size or batch size: every
// frame is computed on its own and every statistic is an ordered or integer reduction.

#include <cstdint>
#include <functional>
#include <vector>

#include "engine/pair_rules.hpp"
#include "engine/params.hpp"
#include "engine/pipeline/frame_io.hpp"
#include "engine/pipeline/run_summary.hpp"

namespace declash::engine {

struct PipelineOptions {
  bool repair = false;              // false: detection only (check)
  int threads = 0;                  // worker threads; 0: all cores
  std::int64_t shard_frames = 8192; // rounded up to a multiple of the source's chunk length
  int batch_frames = 64;            // B of the SoA batches (64 keeps a batch in L1/L2)
  int tokens_per_thread = 4;        // shards in flight per worker thread
  // called from the writer stage after each shard with (frames done, frames total)
  std::function<void(std::int64_t, std::int64_t)> progress;
  // called from the worker threads, concurrently and in any order, with the number of frames just computed
  // (detection and context-free repair only; every few batches), so progress can move inside a long shard
  std::function<void(std::int64_t)> frames_computed;
  // the collision model beyond Params: a skeleton whose radii (and collider flags) replace the source's
  // (null: the source's own, or the rho rule), and the pair rules (engine/pair_rules.hpp)
  const SkeletonSpec* shapes = nullptr;
  PairRules pair_rules;
  // frames [frame_begin, frame_end) only (-1: to the last), for one part of a split run
  // (engine/pipeline/part_range.hpp); shards keep the whole run's grid, so writes stay chunk-aligned
  std::int64_t frame_begin = 0;
  std::int64_t frame_end = -1;
};

// Runs the whole dataset from source to sink and returns what it found; sink.finish() has been called
// when this returns. Exceptions from the source, the sink or a worker cancel the run and propagate
// (the sink then never reaches finish(), so a file sink leaves no output).
RunSummary run_pipeline(FrameSource& source, FrameSink& sink, const Params& params, const PipelineOptions& options);

// Skeleton of every clip (per-clip bone offsets where the header has them), all sharing the base
// skeleton's pair tables so that pair indices mean the same pair in every clip.
std::vector<Skeleton> build_clip_skeletons(const MotionHeader& header, const Params& params,
                                           const PairRules& rules = {});

// Adds one frame's statistics to a clip's (or the run's) summary: what the writer stage does for every
// frame, in frame order (declash merge replays it over the parts' per-frame statistics).
void accumulate_frame(ClipSummary& sum, const FrameStats& s);

// A run's summary before any frame: the pair table of `base` (names, kinds, joints or bones), the
// rest-excluded pair names and `clips` empty clip summaries. Frames are added with accumulate_frame.
RunSummary start_summary(const Skeleton& base, std::size_t clips, const Params& params, bool repair);

// Frames of temporal context a repair method needs on each side of a shard (0 for seed; detection needs none).
int context_frames(const Params& params);

}  // namespace declash::engine
