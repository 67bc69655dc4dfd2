// PairDistanceRange with moving_after (the CLI's rigid-pair sample, cli::add_rigid_pairs) against the
// same range measuring every pair in every frame: the same rigid pairs (names and the recorded ranges in
// their reasons) and the same count of moving pairs at every tolerance up to moving_after, on a generated
// motion with both kinds of pair, sampled spread out (as the CLI samples a long file) and frame after
// frame (a short clip, where pairs take longer to show that they move), with invalid frames among them.

#include "engine/rigid_pairs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <limits>
#include <string>
#include <vector>

#include "datasets/generator.hpp"
#include "engine/params.hpp"
#include "engine/skeleton.hpp"

namespace declash::engine {
namespace {

struct Sample {
  SkeletonSpec spec;
  std::vector<float> rotations;  // [frames][J][4] wxyz
  std::int64_t frames = 0;
};

int index_of(const SkeletonSpec& s, const std::string& name) {
  for (std::size_t j = 0; j < s.joint_name.size(); ++j)
    if (s.joint_name[j] == name) return static_cast<int>(j);
  return -1;
}

// the generated 24-joint motion with an eye, a brow and a lid under it riding on the head (identity
// local rotations): the lid and the eye overlap at a fixed distance, a rigid pair
Sample generated(std::int64_t frames) {
  datasets::GeneratorOptions o;
  o.frames = frames;
  o.clips = 4;
  o.seed = 41;
  o.colliding_fraction = 0.2;
  datasets::GeneratedSource source(o);
  FrameBlock block;
  source.read(0, frames, block);
  Sample s{source.header().skeleton, {}, frames};
  const std::size_t body = s.spec.joint_name.size();
  struct Helper {
    const char* name;
    const char* parent;
    float x, y, z;
  };
  for (const Helper h : {Helper{"L_Eye", "Head", 0.03f, 0.04f, 0.08f}, Helper{"L_Brow", "Head", 0.03f, 0.06f, 0.08f},
                         Helper{"L_EyeLid", "L_Brow", 0.0f, -0.015f, 0.002f}}) {
    const int parent = index_of(s.spec, h.parent);
    EXPECT_GE(parent, 0) << h.parent;
    s.spec.joint_name.emplace_back(h.name);
    s.spec.joint_parent.push_back(parent);
    for (const float c : {h.x, h.y, h.z}) s.spec.joint_offset.push_back(c);
  }
  if (!s.spec.joint_radius.empty()) s.spec.joint_radius.resize(s.spec.joint_name.size(), 0.0f);
  if (!s.spec.bone_radius.empty()) s.spec.bone_radius.resize(s.spec.joint_name.size(), 0.0f);
  const std::size_t joints = s.spec.joint_name.size();
  s.rotations.assign(static_cast<std::size_t>(frames) * joints * 4, 0.0f);
  for (std::int64_t f = 0; f < frames; ++f) {
    const auto i = static_cast<std::size_t>(f);
    std::copy_n(block.local_rotation.data() + i * body * 4, body * 4, s.rotations.data() + i * joints * 4);
    for (std::size_t j = body; j < joints; ++j) s.rotations[(i * joints + j) * 4] = 1.0f;  // identity
  }
  return s;
}

void expect_same_decisions(const Sample& s, const std::vector<std::int64_t>& picked, double moving_after) {
  const Skeleton skel = build_skeleton(s.spec, Params{}, PairRules{});
  PairDistanceRange full(skel);
  PairDistanceRange skipping(skel, moving_after);
  const std::size_t per_frame = s.spec.joint_parent.size() * 4;
  std::vector<float> bad(per_frame, 0.0f);  // zero quaternions: not a rotation, skipped by both
  for (std::size_t k = 0; k < picked.size(); ++k) {
    const float* q = k % 50 == 7 ? bad.data() : s.rotations.data() + static_cast<std::size_t>(picked[k]) * per_frame;
    full.add_frame(q);
    skipping.add_frame(q);
  }
  ASSERT_EQ(skipping.frames(), full.frames());
  ASSERT_LT(full.frames(), static_cast<std::int64_t>(picked.size()));  // the invalid frames said nothing
  // not vacuous: some pairs move, some keep their distance and overlap
  ASSERT_GT(full.moving_pairs(moving_after), 0);
  ASSERT_FALSE(full.rigid_pairs(moving_after).empty());
  for (const double t : {moving_after, moving_after / 2, moving_after / 10, 0.0}) {
    EXPECT_EQ(skipping.moving_pairs(t), full.moving_pairs(t)) << "tolerance " << t;
    const std::vector<PairPattern> a = skipping.rigid_pairs(t), b = full.rigid_pairs(t);
    ASSERT_EQ(a.size(), b.size()) << "tolerance " << t;
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].a, b[k].a);
      EXPECT_EQ(a[k].b, b[k].b);
      EXPECT_EQ(a[k].why, b[k].why);  // the range it records, exactly
    }
  }
}

TEST(PairDistanceRange, SkippingMovingPairsKeepsTheDecisionsOnASpreadSample) {
  const Sample s = generated(20000);
  std::vector<std::int64_t> picked;
  for (std::int64_t i = 0; i < 256; ++i) picked.push_back(i * s.frames / 256);
  expect_same_decisions(s, picked, 1e-3);
  expect_same_decisions(s, picked, 1e-2);
}

TEST(PairDistanceRange, SkippingMovingPairsKeepsTheDecisionsFrameAfterFrame) {
  const Sample s = generated(300);
  std::vector<std::int64_t> picked;
  for (std::int64_t i = 0; i < 256; ++i) picked.push_back(i);
  expect_same_decisions(s, picked, 1e-3);
}

TEST(PairDistanceRange, WithoutMovingAfterEveryPairIsMeasured) {
  // infinity (the one-argument constructor) measures everything: the moving pairs' ranges stay whole, so
  // a tolerance above any range finds no pair moving
  const Sample s = generated(2000);
  const Skeleton skel = build_skeleton(s.spec, Params{}, PairRules{});
  PairDistanceRange full(skel);
  const std::size_t per_frame = s.spec.joint_parent.size() * 4;
  for (std::int64_t i = 0; i < 64; ++i) full.add_frame(s.rotations.data() + static_cast<std::size_t>(i * 31) * per_frame);
  EXPECT_GT(full.moving_pairs(1e-3), 0);
  EXPECT_EQ(full.moving_pairs(100.0), 0);
  PairDistanceRange skipping(skel, std::numeric_limits<double>::infinity());
  for (std::int64_t i = 0; i < 64; ++i) skipping.add_frame(s.rotations.data() + static_cast<std::size_t>(i * 31) * per_frame);
  EXPECT_EQ(skipping.moving_pairs(1e-3), full.moving_pairs(1e-3));
}

}  // namespace
}  // namespace declash::engine
