// report/frame_pass.hpp: the pass over the per-frame columns gives the same result whatever the blocks
// it is fed in (a run's shards or `declash report`'s 64 Ki-frame reads), against one whole-file block,
// and its counts against a plain loop over the frames.
#include "report/frame_pass.hpp"

#include <gtest/gtest.h>

#include <random>

#include "engine/frame_stats.hpp"

namespace declash::report {
namespace {

engine::MotionHeader header_of(const std::vector<std::int64_t>& lengths) {
  engine::MotionHeader h;
  for (const std::int64_t n : lengths) {
    engine::ClipInfo c;
    c.name = "clip" + std::to_string(h.clips.size());
    c.start = h.num_frames;
    c.length = n;
    h.num_frames += n;
    h.clips.push_back(c);
  }
  return h;
}

io::FrameStatsBlock random_frames(std::int64_t n, std::mt19937& rng) {
  io::FrameStatsBlock b;
  b.count = n;
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (std::int64_t f = 0; f < n; ++f) {
    const bool colliding = u(rng) < 0.3f;
    const auto status = static_cast<std::uint8_t>(colliding ? 1 + rng() % 3 : (u(rng) < 0.1f ? 5 : 0));
    b.energy_before.push_back(colliding ? u(rng) * 1e-4f : 0.0f);
    b.penetration_before.push_back(colliding ? u(rng) * 0.02f : 0.0f);
    b.penetration_after.push_back(colliding ? u(rng) * 2e-3f : 0.0f);
    b.energy_after.push_back(colliding && u(rng) < 0.5f ? u(rng) * 1e-6f : 0.0f);
    b.rotation_change.push_back(status == 0 ? 0.0f : u(rng) * 0.3f);
    b.status.push_back(status);
  }
  return b;
}

io::FrameStatsBlock slice(const io::FrameStatsBlock& all, std::int64_t begin, std::int64_t count) {
  io::FrameStatsBlock b;
  b.begin = begin;
  b.count = count;
  const auto from = static_cast<std::ptrdiff_t>(begin), to = static_cast<std::ptrdiff_t>(begin + count);
  b.energy_before.assign(all.energy_before.begin() + from, all.energy_before.begin() + to);
  b.energy_after.assign(all.energy_after.begin() + from, all.energy_after.begin() + to);
  b.penetration_before.assign(all.penetration_before.begin() + from, all.penetration_before.begin() + to);
  b.penetration_after.assign(all.penetration_after.begin() + from, all.penetration_after.begin() + to);
  b.rotation_change.assign(all.rotation_change.begin() + from, all.rotation_change.begin() + to);
  b.status.assign(all.status.begin() + from, all.status.begin() + to);
  return b;
}

void expect_same(const FramePass& a, const FramePass& b) {
  EXPECT_EQ(a.within_0p1, b.within_0p1);
  EXPECT_EQ(a.within_1, b.within_1);
  EXPECT_EQ(a.zero, b.zero);
  EXPECT_EQ(a.deepest, b.deepest);
  EXPECT_EQ(a.colliding.frame, b.colliding.frame);
  EXPECT_EQ(a.colliding.before, b.colliding.before);
  EXPECT_EQ(a.colliding.status, b.colliding.status);
  EXPECT_EQ(a.rotation_change, b.rotation_change);
  EXPECT_EQ(a.largest_rotation_change, b.largest_rotation_change);
  ASSERT_EQ(a.stretches.size(), b.stretches.size());
  for (std::size_t k = 0; k < a.stretches.size(); ++k) {
    ASSERT_EQ(a.stretches[k].size(), b.stretches[k].size()) << k;
    for (std::size_t i = 0; i < a.stretches[k].size(); ++i) {
      EXPECT_EQ(a.stretches[k][i].begin, b.stretches[k][i].begin);
      EXPECT_EQ(a.stretches[k][i].end, b.stretches[k][i].end);
    }
    const auto& ea = a.before[k].envelope();
    const auto& eb = b.before[k].envelope();
    ASSERT_EQ(ea.size(), eb.size());
    for (std::size_t i = 0; i < ea.size(); ++i) {
      EXPECT_EQ(ea[i].first, eb[i].first);
      EXPECT_EQ(ea[i].max, eb[i].max);
      EXPECT_EQ(ea[i].min, eb[i].min);
    }
    EXPECT_EQ(a.status[k].masks(), b.status[k].masks());
  }
}

TEST(FramePass, BlocksOfAnyLengthGiveTheWholeFilesPass) {
  std::mt19937 rng(5);
  const engine::MotionHeader h = header_of({700, 1, 0, 2500, 333, 1024});
  const io::FrameStatsBlock all = random_frames(h.num_frames, rng);
  FramePassBuilder whole(h, 240);
  whole.add(all);
  const FramePass reference = whole.finish();
  for (const std::int64_t length : {std::int64_t{1}, std::int64_t{7}, std::int64_t{1024}, std::int64_t{-1}}) {
    SCOPED_TRACE(length);
    FramePassBuilder pieces(h, 240);
    for (std::int64_t begin = 0; begin < h.num_frames;) {
      const std::int64_t n = length > 0 ? std::min(length, h.num_frames - begin)
                                        : std::min<std::int64_t>(1 + rng() % 900, h.num_frames - begin);
      pieces.add(slice(all, begin, n));
      begin += n;
    }
    expect_same(pieces.finish(), reference);
  }
  // the counts against a plain loop
  std::int64_t colliding = 0, within_1 = 0, deepest_of_clip3 = 0;
  for (std::int64_t f = 0; f < h.num_frames; ++f) {
    const auto i = static_cast<std::size_t>(f);
    colliding += all.penetration_before[i] > 0.0f;
    within_1 += all.energy_before[i] > 0.0f && all.penetration_after[i] <= 1e-3f;
  }
  for (std::int64_t f = 1; f < h.clips[3].length; ++f) {
    const auto at = [&](std::int64_t g) { return all.penetration_before[static_cast<std::size_t>(h.clips[3].start + g)]; };
    if (at(f) > at(deepest_of_clip3)) deepest_of_clip3 = f;
  }
  EXPECT_EQ(static_cast<std::int64_t>(reference.colliding.frame.size()), colliding);
  EXPECT_EQ(reference.within_1, within_1);
  EXPECT_EQ(reference.deepest[3], deepest_of_clip3);
  EXPECT_GT(colliding, 0);
}

TEST(FramePass, RefusesBlocksOutOfOrderAndAnUnfinishedPass) {
  std::mt19937 rng(6);
  const engine::MotionHeader h = header_of({100});
  const io::FrameStatsBlock all = random_frames(100, rng);
  FramePassBuilder skipping(h, 240);
  EXPECT_THROW(skipping.add(slice(all, 10, 20)), std::logic_error);
  FramePassBuilder short_of_frames(h, 240);
  short_of_frames.add(slice(all, 0, 50));
  EXPECT_THROW((void)short_of_frames.finish(), std::logic_error);
}

}  // namespace
}  // namespace declash::report
