// engine/motion_metrics.cpp against hand-computed cases: counts, rotation changes and jitter.
#include "engine/motion_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tests/engine/batch_fixtures.hpp"

namespace declash::engine {
namespace {

// a two-joint chain: root, and one joint 1 m above it (radius 0)
Skeleton stick() {
  return build_skeleton(fixtures::chain_spec({{0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 1.0f}}, {0.0f, 0.0f}), Params{});
}

std::vector<float> identity_frames(int n) {
  std::vector<float> out;
  for (int f = 0; f < 2 * n; ++f) out.insert(out.end(), {1.0f, 0.0f, 0.0f, 0.0f});
  return out;
}

TEST(MotionMetrics, MedianOfOddAndEvenCounts) {
  std::vector<double> odd = {5.0, 1.0, 3.0};
  EXPECT_EQ(median_of(odd), 3.0);
  std::vector<double> even = {4.0, 1.0, 3.0, 2.0};
  EXPECT_EQ(median_of(even), 2.5);
  std::vector<double> none;
  EXPECT_EQ(median_of(none), 0.0);
}

TEST(MotionMetrics, CountsAndRotationChangesByHand) {
  const Skeleton skel = stick();
  const int n = 4;
  const std::vector<float> original = identity_frames(n);
  std::vector<float> repaired = original;
  // frame 1: joint 1 turned by 0.2 rad about x; frame 3 (clean before): by 0.05 rad
  auto turn = [&](int f, double a) {
    float* q = &repaired[static_cast<std::size_t>(f * 2 + 1) * 4];
    q[0] = float(std::cos(a / 2));
    q[1] = float(std::sin(a / 2));
  };
  turn(1, 0.2);
  turn(3, 0.05);
  const std::vector<float> root(static_cast<std::size_t>(n) * 3, 0.0f);
  // frames 0 and 1 collide before; frame 0 stays at 0.5 mm, frame 1 ends at E = 0
  std::vector<EnergyParts> before(n), after(n);
  before[0] = {1e-6f, 0.0f, 1e-6f, 1e-3f};
  before[1] = {4e-6f, 0.0f, 4e-6f, 2e-3f};
  after[0] = {2.5e-7f, 0.0f, 2.5e-7f, 5e-4f};
  const ClipRange clip{&skel, 0, n};
  const MotionMetrics m = compare_motion(std::span(&clip, 1), 2, original, repaired, root, before, after);
  EXPECT_EQ(m.frames, 4);
  EXPECT_EQ(m.frames_changed, 2);
  EXPECT_EQ(m.colliding_before, 2);
  EXPECT_EQ(m.colliding_after, 1);
  EXPECT_EQ(m.within_0p1mm, 1);
  EXPECT_EQ(m.within_1mm, 2);
  EXPECT_EQ(m.zero_energy, 1);
  EXPECT_NEAR(m.median_rotation_change, 0.1, 1e-6);  // of {0, 0.2}
  EXPECT_NEAR(m.max_rotation_change, 0.2, 1e-6);
  EXPECT_NEAR(m.max_clean_rotation_change, 0.05, 1e-6);
}

TEST(MotionMetrics, JitterOfABumpByHand) {
  // the root moves at constant velocity (no second difference); after repair, frame 2 of 5 has its
  // root turned by a about x: the tip moves by (0, -sin a, cos a - 1)
  const Skeleton skel = stick();
  const int n = 5;
  const std::vector<float> original = identity_frames(n);
  std::vector<float> repaired = original;
  const double a = 0.1;
  repaired[(2 * 2) * 4 + 0] = float(std::cos(a / 2));
  repaired[(2 * 2) * 4 + 1] = float(std::sin(a / 2));
  std::vector<float> root;
  for (int f = 0; f < n; ++f) root.insert(root.end(), {0.1f * float(f), 0.0f, 0.0f});
  const std::vector<EnergyParts> zero(n);
  const ClipRange clip{&skel, 0, n};
  const MotionMetrics m = compare_motion(std::span(&clip, 1), 2, original, repaired, root, zero, zero);
  EXPECT_NEAR(m.jitter_before, 0.0, 1e-12);  // float root steps of 0.1 are not exact, hence the slack
  // the tip's displacement e enters the second differences at frames 1, 2, 3 as e, -2 e, e:
  // sum of squares 6 |e|^2 over 3 interior frames x 2 joints
  const float qa = float(std::cos(a / 2)), qb = float(std::sin(a / 2));
  const double ang = 2.0 * std::atan2(double(qb), double(qa));
  const double e2 = std::pow(std::sin(ang), 2) + std::pow(std::cos(ang) - 1.0, 2);
  EXPECT_NEAR(m.jitter_after, 6.0 * e2 / 6.0, 1e-9);
}

TEST(MotionMetrics, JitterNeverCrossesClipBoundaries) {
  // two clips, each standing still, the second one 1 m away: no jitter within either clip
  const Skeleton skel = stick();
  const int n = 8;
  const std::vector<float> frames = identity_frames(n);
  std::vector<float> root(static_cast<std::size_t>(n) * 3, 0.0f);
  for (int f = 4; f < n; ++f) root[static_cast<std::size_t>(f) * 3] = 1.0f;
  const std::vector<EnergyParts> zero(n);
  const ClipRange clips[2] = {{&skel, 0, 4}, {&skel, 4, 4}};
  const MotionMetrics m = compare_motion(clips, 2, frames, frames, root, zero, zero);
  EXPECT_EQ(m.jitter_before, 0.0);
  const ClipRange one{&skel, 0, n};
  EXPECT_GT(compare_motion(std::span(&one, 1), 2, frames, frames, root, zero, zero).jitter_before, 0.1);
}

}  // namespace
}  // namespace declash::engine
