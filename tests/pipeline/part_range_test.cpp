// The clip split of a distributed run (engine/pipeline/part_range.hpp): every split of random clip
// tables is checked against what it promises, and against a brute-force search for balance.

#include "engine/pipeline/part_range.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace declash::engine {
namespace {

MotionHeader clips_of(const std::vector<std::int64_t>& lengths, std::int64_t gap, std::int64_t tail) {
  MotionHeader h;
  std::int64_t at = gap;
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    h.clips.push_back({"c" + std::to_string(k), at, lengths[k], 30.0f});
    at += lengths[k] + gap;
  }
  h.num_frames = at + tail;
  return h;
}

TEST(PartRange, PartsAreContiguousWholeClipsCoveringEveryFrame) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::int64_t> lengths(1 + rng() % 40);
    for (auto& l : lengths) l = rng() % 4 == 0 ? 1 + rng() % 2000 : 1 + rng() % 50;
    const MotionHeader h = clips_of(lengths, rng() % 3, rng() % 5);
    const int clips = static_cast<int>(lengths.size());
    std::int64_t longest = 0;
    for (const ClipInfo& c : h.clips) longest = std::max(longest, c.length + 2);
    for (int n = 1; n <= clips; ++n) {
      std::int64_t frame = 0, clip = 0;
      for (int k = 0; k < n; ++k) {
        const PartRange r = part_range(h, k, n);
        ASSERT_EQ(r.frame_begin, frame) << "trial " << trial << " part " << k << "/" << n;
        ASSERT_EQ(r.clip_begin, clip);
        ASSERT_GT(r.clip_end, r.clip_begin) << "every part gets a clip";
        // whole clips: the part's clips lie inside its frames
        for (std::int64_t c = r.clip_begin; c < r.clip_end; ++c) {
          ASSERT_GE(h.clips[c].start, r.frame_begin);
          ASSERT_LE(h.clips[c].start + h.clips[c].length, r.frame_end);
        }
        frame = r.frame_end;
        clip = r.clip_end;
        EXPECT_EQ(part_range(h, k, n).frame_end, r.frame_end) << "deterministic";
      }
      EXPECT_EQ(frame, h.num_frames);
      EXPECT_EQ(clip, clips);
    }
  }
}

// Balance: where clips are small against the share, every boundary is within a clip (plus gap) of
// k * frames / n, which no split by whole clips can beat by more than that.
TEST(PartRange, BoundariesFallNearTheirShareOfFrames) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<std::int64_t> lengths(200 + rng() % 200);
    for (auto& l : lengths) l = 1 + rng() % 100;
    const MotionHeader h = clips_of(lengths, 1, 0);
    for (const int n : {2, 3, 7, 16}) {
      for (int k = 1; k < n; ++k) {
        const std::int64_t target = h.num_frames * k / n;
        const std::int64_t boundary = part_range(h, k, n).frame_begin;
        // brute force: the clip start nearest the target
        std::int64_t best = h.clips[0].start;
        for (const ClipInfo& c : h.clips)
          if (std::llabs(c.start - target) < std::llabs(best - target)) best = c.start;
        EXPECT_EQ(std::llabs(boundary - target), std::llabs(best - target)) << "trial " << trial << " " << k << "/" << n;
      }
    }
  }
}

TEST(PartRange, OnePartIsTheWholeFile) {
  const MotionHeader h = clips_of({10, 20, 30}, 2, 7);
  const PartRange r = part_range(h, 0, 1);
  EXPECT_EQ(r.frame_begin, 0);
  EXPECT_EQ(r.frame_end, h.num_frames);
  EXPECT_EQ(r.clip_end, 3);
  // as many parts as clips: one clip each, gaps going to the part before
  for (int k = 0; k < 3; ++k) EXPECT_EQ(part_range(h, k, 3).clip_end - part_range(h, k, 3).clip_begin, 1);
  EXPECT_EQ(part_range(h, 1, 3).frame_begin, h.clips[1].start);
}

}  // namespace
}  // namespace declash::engine
