#pragma once
// What the report takes from the six per-frame columns of /stats/frames, gathered in one pass over the
// frames in order, block by block: from the file (io::FrameStatsReader, `declash report`) or from the
// blocks a check or repair writes as it writes them (`check/repair --report`), so that a run's own
// report reads no per-frame column at all. Either way the same values give the same FramePass, whatever
// the block lengths.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/pipeline/motion.hpp"
#include "io/stats_reader.hpp"
#include "report/envelope.hpp"

namespace declash::report {

// a changed stretch: a run of moved frames in one clip, with 2 frames of context each side
struct Stretch {
  int clip;
  std::int64_t begin, end;
};

// the frames colliding before (penetration before > 0), in frame order, with what the page shows of each
struct CollidingFrames {
  std::vector<std::int64_t> frame;
  std::vector<float> before, after;  // deepest penetration, m
  std::vector<std::uint8_t> status;
};

struct FramePass {
  std::int64_t within_0p1 = 0, within_1 = 0, zero = 0;  // of the frames colliding before (E > 0), after
  std::vector<EnvelopeBuilder> before, after;             // per clip: penetration timelines
  std::vector<StatusMaskBuilder> status;
  std::vector<std::int64_t> deepest;                       // per clip: its first deepest frame before, from its start
  std::vector<std::vector<Stretch>> stretches;             // per clip, in frame order
  CollidingFrames colliding;
  std::vector<std::vector<double>> rotation_change = std::vector<std::vector<double>>(3);  // degrees, by series
  double largest_rotation_change = 0.0;
  int buckets = 0;                                         // timeline buckets the envelopes were built with
};

class FramePassBuilder {
 public:
  FramePassBuilder(const engine::MotionHeader& header, int buckets);
  // the next block of frames: block.begin must be where the previous one ended (0 first)
  void add(const io::FrameStatsBlock& block);
  // every frame added: the finished pass (the builder is spent)
  FramePass finish();

 private:
  const engine::MotionHeader& header_;
  FramePass p_;
  std::vector<std::size_t> order_;        // the clips in frame order, empty ones left out
  std::vector<float> deepest_value_;
  std::vector<std::int64_t> run_start_;   // the open run of moved frames of each clip, or -1
  std::size_t next_clip_ = 0;             // the first clip in order that has not ended before this block
  std::int64_t next_frame_ = 0;
};

// The whole file's columns (path: a file io::read_stored_stats has validated), streamed in blocks.
FramePass stream_frame_pass(const std::string& path, const engine::MotionHeader& header, int buckets);

}  // namespace declash::report
