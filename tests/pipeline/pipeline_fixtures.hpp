#pragma once
// Shared by the pipeline tests: an in-memory sink that captures everything written (and checks it
// arrives in order), generated corpora held in memory, and one call that runs the pipeline on them.

#include <gtest/gtest.h>
#include <oneapi/tbb/global_control.h>

#include <new>
#include <vector>

#include "datasets/generator.hpp"
#include "engine/pipeline/memory_frames.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/pipeline/run_summary.hpp"

namespace declash::engine::fixtures {

class MemorySink final : public FrameSink {
 public:
  void write(const FrameBlock& block, std::span<const FrameStats> stats) override {
    EXPECT_EQ(block.begin, next_);
    EXPECT_EQ(static_cast<std::size_t>(block.count), stats.size());
    next_ += block.count;
    rotations.insert(rotations.end(), block.local_rotation.begin(), block.local_rotation.end());
    roots.insert(roots.end(), block.root_translation.begin(), block.root_translation.end());
    frame_stats.insert(frame_stats.end(), stats.begin(), stats.end());
  }
  void finish(const RunSummary&) override { finished = true; }

  std::vector<float> rotations, roots;
  std::vector<FrameStats> frame_stats;
  bool finished = false;

 private:
  std::int64_t next_ = 0;
};

inline MotionData generated(std::int64_t frames, int clips, double colliding,
                            datasets::SkeletonKind skeleton = datasets::SkeletonKind::smpl24, std::uint64_t seed = 11) {
  datasets::GeneratorOptions g;
  g.skeleton = skeleton;
  g.frames = frames;
  g.clips = clips;
  g.seed = seed;
  g.colliding_fraction = colliding;
  datasets::GeneratedSource source(g);
  MotionData data;
  data.header = source.header();
  source.read(0, frames, data.frames);
  return data;
}

struct PipelineRun {
  MemorySink sink;
  RunSummary summary;
};

inline PipelineRun run_all(const MotionData& data, bool repair, int threads, int batch, std::int64_t shard,
                           std::int64_t chunk = 128, const Params& params = Params{}) {
  MemorySource source(data, chunk);
  PipelineOptions options;
  options.repair = repair;
  options.threads = threads;
  options.batch_frames = batch;
  options.shard_frames = shard;
  PipelineRun r;
  {
    // Fresh TBB workers for each run, joined before the results are read: ThreadSanitizer cannot see the
    // system libtbb's own synchronisation, but it sees the workers' creation and join, so the run is
    // ordered before and after everything else the test does (tools/tsan.supp).
    tbb::task_scheduler_handle workers{tbb::attach{}};
    r.summary = run_pipeline(source, r.sink, params, options);
    EXPECT_TRUE(tbb::finalize(workers, std::nothrow)) << "TBB workers still busy after the run";
  }
  return r;
}

}  // namespace declash::engine::fixtures
