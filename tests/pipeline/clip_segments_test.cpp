#include "engine/pipeline/clip_segments.hpp"

#include <gtest/gtest.h>

#include <tuple>
#include <vector>

namespace declash::engine {
namespace {

using SegmentRun = std::tuple<std::int64_t, std::int64_t, int>;

std::vector<SegmentRun> runs_of(const MotionHeader& h, std::int64_t begin, std::int64_t count) {
  std::vector<SegmentRun> runs;
  ClipSegments(h).for_each(begin, count, [&](std::int64_t f, std::int64_t n, int c) { runs.emplace_back(f, n, c); });
  return runs;
}

MotionHeader header_with(std::vector<ClipInfo> clips, std::int64_t frames) {
  MotionHeader h;
  h.clips = std::move(clips);
  h.num_frames = frames;
  return h;
}

TEST(ClipSegments, RunsFollowClipBoundariesAndGaps) {
  // clips listed out of order, a gap at [10, 12) and frames past the last clip
  const MotionHeader h = header_with({{"b", 12, 8, 30}, {"a", 0, 10, 30}}, 25);
  EXPECT_EQ(runs_of(h, 0, 25),
            (std::vector<SegmentRun>{{0, 10, 1}, {10, 2, -1}, {12, 8, 0}, {20, 5, -1}}));
  EXPECT_EQ(runs_of(h, 5, 10), (std::vector<SegmentRun>{{5, 5, 1}, {10, 2, -1}, {12, 3, 0}}));
  EXPECT_EQ(runs_of(h, 13, 2), (std::vector<SegmentRun>{{13, 2, 0}}));
}

TEST(ClipSegments, EmptyClipsAreSkipped) {
  const MotionHeader h = header_with({{"a", 0, 4, 30}, {"empty", 4, 0, 30}, {"c", 4, 4, 30}}, 8);
  EXPECT_EQ(runs_of(h, 0, 8), (std::vector<SegmentRun>{{0, 4, 0}, {4, 4, 2}}));
}

TEST(ClipSegments, EveryFrameCoveredExactlyOnceForAnySplit) {
  const MotionHeader h = header_with({{"a", 3, 7, 30}, {"b", 10, 1, 30}, {"c", 15, 20, 30}}, 40);
  for (std::int64_t step = 1; step <= 40; ++step) {
    SCOPED_TRACE(step);
    std::vector<int> clip_of(40, -2);
    for (std::int64_t b = 0; b < 40; b += step) {
      ClipSegments(h).for_each(b, std::min<std::int64_t>(step, 40 - b), [&](std::int64_t f, std::int64_t n, int c) {
        for (std::int64_t i = f; i < f + n; ++i) {
          EXPECT_EQ(clip_of[i], -2);
          clip_of[i] = c;
        }
      });
    }
    for (int i = 0; i < 40; ++i) {
      const int expected = i >= 3 && i < 10 ? 0 : i == 10 ? 1 : i >= 15 && i < 35 ? 2 : -1;
      EXPECT_EQ(clip_of[i], expected) << "frame " << i;
    }
  }
}

}  // namespace
}  // namespace declash::engine
