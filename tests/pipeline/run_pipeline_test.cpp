// The pipeline over in-memory sources and sinks: every frame written once, in order, with results that
// do not depend on threads, shard or batch size, and equal to the engine run directly.

#include "engine/pipeline/run_pipeline.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>
#include <thread>

#include "datasets/generator.hpp"
#include "engine/batch_engine.hpp"
#include "engine/pipeline/input_checksum.hpp"
#include "engine/pipeline/memory_frames.hpp"
#include "tests/pipeline/pipeline_fixtures.hpp"

namespace declash::engine {
namespace {

using fixtures::generated;
using fixtures::MemorySink;
using fixtures::PipelineRun;
using fixtures::run_all;

bool same_bytes(const std::vector<FrameStats>& a, const std::vector<FrameStats>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(FrameStats)) == 0;
}

TEST(Pipeline, OutputIdenticalAcrossThreadsShardsAndBatchSizes) {
  const MotionData data = generated(2500, 6, 0.3);
  const PipelineRun reference = run_all(data, true, 1, 64, 128);
  ASSERT_TRUE(reference.sink.finished);
  ASSERT_EQ(reference.sink.frame_stats.size(), 2500u);
  for (int threads : {1, 2, 7}) {
    for (int batch : {1, 64, 1000}) {
      for (std::int64_t shard : {128, 1000, 4096}) {
        SCOPED_TRACE(testing::Message() << "threads " << threads << " batch " << batch << " shard " << shard);
        const PipelineRun r = run_all(data, true, threads, batch, shard);
        EXPECT_EQ(r.sink.rotations, reference.sink.rotations);
        EXPECT_EQ(r.sink.roots, reference.sink.roots);
        EXPECT_TRUE(same_bytes(r.sink.frame_stats, reference.sink.frame_stats));
        EXPECT_EQ(r.summary.total.energy_after, reference.summary.total.energy_after);
        EXPECT_EQ(r.summary.input_checksum, reference.summary.input_checksum);
        for (std::size_t k = 0; k < r.summary.pairs.size(); ++k) {
          EXPECT_EQ(r.summary.pairs[k].frames_before, reference.summary.pairs[k].frames_before);
          EXPECT_EQ(r.summary.pairs[k].frames_after, reference.summary.pairs[k].frames_after);
        }
      }
    }
  }
}

TEST(Pipeline, MatchesTheEngineRunDirectly) {
  const MotionData data = generated(1500, 3, 0.4);
  const PipelineRun piped = run_all(data, true, 2, 64, 256);
  // the generator's clips share one skeleton, so one engine call over all frames is the reference
  const Skeleton skel = build_skeleton(data.header.skeleton, Params{});
  BatchEngine engine(Params{}, data.header.num_joints(), 64);
  std::vector<float> rotations = data.frames.local_rotation;
  std::vector<FrameStats> stats(1500);
  std::vector<std::int64_t> before(static_cast<std::size_t>(skel.num_pairs())), after(before.size());
  engine.repair(skel, rotations, stats, before, after);
  EXPECT_EQ(piped.sink.rotations, rotations);
  EXPECT_TRUE(same_bytes(piped.sink.frame_stats, stats));
  std::int64_t colliding = 0;
  for (const FrameStats& s : stats) colliding += s.before.total > 0.0f;
  EXPECT_EQ(piped.summary.total.colliding_before, colliding);
  EXPECT_GT(colliding, 300);  // the generator asked for 40 %
  for (std::size_t k = 0; k < before.size(); ++k) EXPECT_EQ(piped.summary.pairs[k].frames_before, before[k]);
}

TEST(Pipeline, CheckChangesNothingAndCountsLikeRepairBefore) {
  const MotionData data = generated(1200, 4, 0.3);
  const PipelineRun checked = run_all(data, false, 2, 64, 256);
  const PipelineRun repaired = run_all(data, true, 2, 64, 256);
  EXPECT_EQ(checked.sink.rotations, data.frames.local_rotation);
  EXPECT_EQ(checked.summary.total.colliding_before, repaired.summary.total.colliding_before);
  EXPECT_EQ(checked.summary.total.colliding_after, checked.summary.total.colliding_before);
  EXPECT_LT(repaired.summary.total.energy_after, repaired.summary.total.energy_before);
  std::int64_t per_clip = 0;
  for (const ClipSummary& c : repaired.summary.clips) per_clip += c.colliding_before;
  EXPECT_EQ(per_clip, repaired.summary.total.colliding_before);
}

TEST(Pipeline, EmptyDatasetFinishesTheSink) {
  MotionData data = generated(10, 1, 0.0);
  data.header.num_frames = 0;
  data.header.clips.clear();
  data.frames.resize(0, data.header.num_joints());
  const PipelineRun r = run_all(data, true, 2, 64, 128);
  EXPECT_TRUE(r.sink.finished);
  EXPECT_EQ(r.summary.total.frames, 0);
}

// A source that fails part-way: the error reaches the caller and the sink is never finished.
class FailingSource final : public FrameSource {
 public:
  explicit FailingSource(const MotionData& data) : inner_(data, 128) {}
  const MotionHeader& header() const override { return inner_.header(); }
  std::int64_t chunk_frames() const override { return 128; }
  void read(std::int64_t begin, std::int64_t count, FrameBlock& out) override {
    if (begin >= 512) throw std::runtime_error("disk on fire");
    inner_.read(begin, count, out);
  }

 private:
  MemorySource inner_;
};

TEST(Pipeline, SourceErrorCancelsTheRunAndNeverFinishesTheSink) {
  const MotionData data = generated(2000, 2, 0.2);
  FailingSource source(data);
  MemorySink sink;
  PipelineOptions options;
  options.repair = true;
  options.shard_frames = 128;
  {
    // fresh workers, joined after the run (as fixtures::run_all, for ThreadSanitizer)
    tbb::task_scheduler_handle workers{tbb::attach{}};
    EXPECT_THROW(run_pipeline(source, sink, Params{}, options), std::runtime_error);
    (void)tbb::finalize(workers, std::nothrow);
  }
  EXPECT_FALSE(sink.finished);
}

// bad data found on the workers (finish_read) in two shards: the later one fails first in time
class LateFailingSource final : public FrameSource {
 public:
  explicit LateFailingSource(const MotionData& data) : inner_(data, 128) {}
  const MotionHeader& header() const override { return inner_.header(); }
  std::int64_t chunk_frames() const override { return 128; }
  void read(std::int64_t begin, std::int64_t count, FrameBlock& out) override { inner_.read(begin, count, out); }
  void finish_read(FrameBlock& out) const override {
    if (out.begin == 256) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the shard after it has failed by now
      throw std::runtime_error("bad frame 300");
    }
    if (out.begin == 384) throw std::runtime_error("bad frame 400");
  }

 private:
  MemorySource inner_;
};

TEST(Pipeline, BadDataOnTheWorkersIsReportedInFrameOrder) {
  // whichever shard fails first in time, the error is the first bad shard's, as a serial run would give
  const MotionData data = generated(2000, 2, 0.2);
  for (const int threads : {1, 2, 4}) {
    SCOPED_TRACE(threads);
    LateFailingSource source(data);
    MemorySink sink;
    PipelineOptions options;
    options.shard_frames = 128;
    options.threads = threads;
    std::string message = "the run went through";
    {
      // fresh workers, joined before the message is looked at (as fixtures::run_all, for ThreadSanitizer)
      tbb::task_scheduler_handle workers{tbb::attach{}};
      try {
        run_pipeline(source, sink, Params{}, options);
      } catch (const std::runtime_error& e) {
        message = e.what();
      }
      (void)tbb::finalize(workers, std::nothrow);
    }
    EXPECT_EQ(message, "bad frame 300");
    EXPECT_FALSE(sink.finished);
  }
}

TEST(InputChecksum, StreamHashDoesNotDependOnHowBytesAreSplit) {
  std::vector<unsigned char> bytes(1001);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<unsigned char>(i * 37 + 11);
  StreamHash whole;
  whole.add_bytes(bytes.data(), bytes.size());
  for (std::size_t piece : {1, 3, 7, 8, 12, 500}) {
    StreamHash split;
    for (std::size_t i = 0; i < bytes.size(); i += piece) split.add_bytes(bytes.data() + i, std::min(piece, bytes.size() - i));
    EXPECT_EQ(split.value(), whole.value()) << "pieces of " << piece;
  }
  bytes[500] ^= 1;
  StreamHash flipped;
  flipped.add_bytes(bytes.data(), bytes.size());
  EXPECT_NE(flipped.value(), whole.value());
}

}  // namespace
}  // namespace declash::engine
