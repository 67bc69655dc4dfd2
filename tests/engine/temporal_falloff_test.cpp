// The temporal falloff of method separate (engine/temporal_falloff.cpp) and its use by BatchEngine:
// weights, rotation deltas, blending by hand-computed cases, a crossed-legs clip separated with a
// smooth correction, and locality (a frame depends only on frames within the window).
#include "engine/temporal_falloff.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/batch_engine.hpp"
#include "tests/engine/batch_fixtures.hpp"

namespace declash::engine {
namespace {

using fixtures::Quat;
using fixtures::Vec3;

TEST(TemporalFalloff, WeightIsSmoothstepFromOneToZero) {
  for (int window : {0, 1, 6, 11}) {
    SCOPED_TRACE("window " + std::to_string(window));
    EXPECT_EQ(falloff_weight(0, window), 1.0);
    EXPECT_EQ(falloff_weight(window + 1, window), 0.0);
    EXPECT_EQ(falloff_weight(window + 5, window), 0.0);
    for (int d = 1; d <= window; ++d) {
      const double x = double(d) / double(window + 1);
      EXPECT_NEAR(falloff_weight(d, window), 1.0 - 3.0 * x * x + 2.0 * x * x * x, 1e-15);
      EXPECT_LT(falloff_weight(d, window), falloff_weight(d - 1, window));
      // smoothstep is point-symmetric: w(d) + w(window + 1 - d) = 1
      EXPECT_NEAR(falloff_weight(d, window) + falloff_weight(window + 1 - d, window), 1.0, 1e-15);
    }
  }
  // hand-computed: window 1, distance 1 -> x = 1/2, 1 - 3/4 + 1/4 = 1/2
  EXPECT_DOUBLE_EQ(falloff_weight(1, 1), 0.5);
}

TEST(TemporalFalloff, RotationDeltaMatchesEigenAngleAndAxis) {
  const unsigned seed = 1801;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 200; ++trial) {
    const Quat<double> a = fixtures::random_unit_quat<double>(rng);
    const Quat<double> b = fixtures::random_unit_quat<double>(rng);
    const float fa[4] = {float(a.w()), float(a.x()), float(a.y()), float(a.z())};
    const float fb[4] = {float(b.w()), float(b.x()), float(b.y()), float(b.z())};
    const float nb[4] = {-fb[0], -fb[1], -fb[2], -fb[3]};
    double v[3], w[3];
    rotation_delta(fa, fb, v);
    rotation_delta(fa, nb, w);
    // reference: the angle-axis of conj(a) b from Eigen, in double from the same float inputs
    const Quat<double> qa(fa[0], fa[1], fa[2], fa[3]), qb(fb[0], fb[1], fb[2], fb[3]);
    const Eigen::AngleAxisd ref(qa.normalized().conjugate() * qb.normalized());
    double angle = ref.angle();
    Eigen::Vector3d axis = ref.axis();
    if (angle > fixtures::kPi) {
      angle = 2.0 * fixtures::kPi - angle;
      axis = -axis;
    }
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(v[c], angle * axis[c], 1e-9) << "trial " << trial;
      EXPECT_NEAR(w[c], v[c], 1e-12) << "q and -q differ, trial " << trial;
    }
    EXPECT_NEAR(largest_rotation_change(fa, fb, 1), angle, 1e-6);
  }
}

// n frames of `joints` identity joints, every joint of frame `source` turned about z by `angle`
std::vector<float> turned_clip(int n, int joints, int source, double angle) {
  std::vector<float> frames(static_cast<std::size_t>(n * joints) * 4, 0.0f);
  for (int f = 0; f < n; ++f)
    for (int j = 0; j < joints; ++j) {
      float* q = &frames[static_cast<std::size_t>(f * joints + j) * 4];
      const double a = (f == source && j > 0) ? angle : 0.0;
      q[0] = float(std::cos(0.5 * a));
      q[3] = float(std::sin(0.5 * a));
    }
  return frames;
}

TEST(TemporalFalloff, BlendSpreadsTheCorrectionWithTheWeights) {
  const int n = 21, joints = 3, source = 10, window = 4;
  const double angle = 0.2;
  const std::vector<float> original = turned_clip(n, joints, -1, 0.0);
  std::vector<float> result = turned_clip(n, joints, source, angle);
  std::vector<FalloffRole> role(n, FalloffRole::target);
  role[source] = FalloffRole::source;
  role[source + 2] = FalloffRole::fixed;  // an invalid frame is never moved
  std::vector<std::uint8_t> moved(n);
  blend_corrections(joints, window, original, result, role, moved);
  for (int f = 0; f < n; ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const int d = std::abs(f - source);
    const double expected = f == source ? angle : (f == source + 2 || d > window) ? 0.0 : angle * falloff_weight(d, window);
    EXPECT_EQ(moved[f], (f != source && expected > 0.0) ? 1 : 0);
    for (int j = 0; j < joints; ++j) {
      const float* q = &result[static_cast<std::size_t>(f * joints + j) * 4];
      const double turned = 2.0 * std::atan2(double(q[3]), double(q[0]));
      EXPECT_NEAR(turned, j == 0 ? 0.0 : expected, 1e-6) << "joint " << j;
    }
    // frames the blend does not reach keep their bits
    if (expected == 0.0) {
      EXPECT_EQ(0, std::memcmp(&result[static_cast<std::size_t>(f * joints) * 4],
                               &original[static_cast<std::size_t>(f * joints) * 4], 4 * joints * sizeof(float)));
    }
  }
}

TEST(TemporalFalloff, CloseSourcesAreInterpolatedNotAdded) {
  // two sources 2 frames apart with the same correction: the frame between takes exactly it, not twice it
  const int n = 9, joints = 2, window = 6;
  std::vector<float> original = turned_clip(n, joints, -1, 0.0);
  std::vector<float> result = turned_clip(n, joints, 3, 0.1);
  const std::vector<float> second = turned_clip(n, joints, 5, 0.1);
  std::copy_n(second.begin() + 5 * joints * 4, joints * 4, result.begin() + 5 * joints * 4);
  std::vector<FalloffRole> role(n, FalloffRole::target);
  role[3] = role[5] = FalloffRole::source;
  std::vector<std::uint8_t> moved(n);
  blend_corrections(joints, window, original, result, role, moved);
  const float* q = &result[static_cast<std::size_t>(4 * joints + 1) * 4];
  EXPECT_NEAR(2.0 * std::atan2(double(q[3]), double(q[0])), 0.1, 1e-6);
}

// ---- the engine on a hand-built clip -------------------------------------------------------------

constexpr int kLHip = 1, kRHip = 2;

Quat<float> about(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).cast<float>() * Quat<float>::Identity();
}

// legs adduct towards each other over the clip (a smooth bump), the left one a little forward, so the
// shins cross and penetrate in the middle of the clip
std::vector<float> crossed_legs_clip(const Skeleton& skel, int n) {
  std::vector<std::vector<Quat<float>>> frames;
  for (int f = 0; f < n; ++f) {
    std::vector<Quat<float>> pose(static_cast<std::size_t>(skel.num_joints), Quat<float>::Identity());
    const double bump = std::pow(std::sin(fixtures::kPi * double(f) / double(n - 1)), 2.0);
    const double adduct = 0.25 * bump;
    pose[kLHip] = about(-adduct, Eigen::Vector3d::UnitZ()) * about(0.03, Eigen::Vector3d::UnitX());
    pose[kRHip] = about(adduct, Eigen::Vector3d::UnitZ());
    frames.push_back(pose);
  }
  return fixtures::to_wxyz(frames);
}

// world joint positions of every frame, double
std::vector<Vec3<double>> positions(const Skeleton& skel, const std::vector<float>& rotations, int n) {
  std::vector<Vec3<double>> out;
  for (int f = 0; f < n; ++f) {
    const auto pose = fixtures::cast_pose<double>(fixtures::from_wxyz(rotations, skel.num_joints, static_cast<std::size_t>(f)));
    std::vector<Vec3<double>> x(pose.size());
    std::vector<Quat<double>> world(pose.size());
    scalar::forward_kinematics<double>(skel, pose.data(), Vec3<double>::Zero(), x.data(), world.data());
    out.insert(out.end(), x.begin(), x.end());
  }
  return out;
}

struct ClipRun {
  std::vector<float> output;
  std::vector<FrameStats> stats;
};

ClipRun repair_clip(const Skeleton& skel, const std::vector<float>& input, int falloff, int batch = 16) {
  Params params;
  params.method = Method::separate;
  params.falloff_frames = falloff;
  ClipRun r{input, std::vector<FrameStats>(input.size() / (static_cast<std::size_t>(skel.num_joints) * 4))};
  BatchEngine engine(params, skel.num_joints, batch, Isa::baseline);
  std::vector<std::int64_t> before(static_cast<std::size_t>(skel.num_pairs()), 0), after(before);
  engine.repair(skel, r.output, r.stats, before, after);
  return r;
}

// largest second difference over time of the correction (after - before) of any joint, and the
// largest correction itself, in meters
std::pair<double, double> correction_roughness(const Skeleton& skel, const std::vector<float>& input,
                                               const std::vector<float>& output, int n, int from, int to) {
  const auto a = positions(skel, input, n), b = positions(skel, output, n);
  const auto J = static_cast<std::size_t>(skel.num_joints);
  double rough = 0.0, largest = 0.0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(n); ++f)
    for (std::size_t j = 0; j < J; ++j) {
      largest = std::max(largest, (b[f * J + j] - a[f * J + j]).norm());
      if (f < 2 || static_cast<int>(f) - 1 < from || static_cast<int>(f) - 1 > to) continue;
      const Vec3<double> c2 = (b[f * J + j] - a[f * J + j]) - 2.0 * (b[(f - 1) * J + j] - a[(f - 1) * J + j]) +
                              (b[(f - 2) * J + j] - a[(f - 2) * J + j]);
      rough = std::max(rough, c2.norm());
    }
  return {rough, largest};
}

TEST(TemporalFalloff, CrossedLegsAreSeparatedWithASmoothCorrection) {
  const Skeleton skel = fixtures::smpl24();
  const int n = 61, window = 6;
  const std::vector<float> input = crossed_legs_clip(skel, n);
  // the fixture is representative: the middle collides, the ends are clean
  int colliding = 0, first = n, last = -1;
  for (int f = 0; f < n; ++f) {
    if (fixtures::pose_energy(skel, Params{}, fixtures::from_wxyz(input, skel.num_joints, static_cast<std::size_t>(f))).total > 0.0) {
      ++colliding;
      first = std::min(first, f);
      last = std::max(last, f);
    }
  }
  ASSERT_GT(colliding, n / 5);
  ASSERT_LT(colliding, 4 * n / 5);

  const ClipRun r = repair_clip(skel, input, window);
  int smoothed = 0;
  for (int f = 0; f < n; ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const std::size_t frame = static_cast<std::size_t>(f);
    // every frame ends exactly clean (independent double energy of the written frame)
    EXPECT_EQ(fixtures::pose_energy(skel, Params{}, fixtures::from_wxyz(r.output, skel.num_joints, frame)).total, 0.0);
    const int reach = window + kSmoothingRadius;
    const bool near = f >= first - reach && f <= last + reach;
    const std::size_t per = static_cast<std::size_t>(skel.num_joints) * 4;
    if (!near) {
      EXPECT_EQ(r.stats[frame].status, FrameStatus::clean);
      EXPECT_EQ(0, std::memcmp(&r.output[frame * per], &input[frame * per], per * sizeof(float)));
    }
    if (r.stats[frame].status == FrameStatus::smoothed) {
      ++smoothed;
      EXPECT_EQ(r.stats[frame].before.total, 0.0f);
      EXPECT_GT(r.stats[frame].rotation_change, 0.0f);
    }
  }
  EXPECT_EQ(smoothed, 2 * (window + kSmoothingRadius));

  // the correction fades in and out without a pop: around the clean frames it moved (centred second
  // differences at frames [first - reach, first - 1] and [last + 1, last + reach]) it stays a small share of
  // its size, and under what the same repair gives without the falloff. Inside the colliding stretch
  // this fixture switches contacts (knees side by side, then shins crossed) after its first frame, where
  // the optimal correction changes direction: that jump is not smoothed away (see the report of issue 7).
  const int reach = window + kSmoothingRadius;
  const ClipRun hard = repair_clip(skel, input, 0);
  const auto [rough_in, largest] = correction_roughness(skel, input, r.output, n, first - reach, first - 1);
  const auto [rough_out, largest_out] = correction_roughness(skel, input, r.output, n, last + 1, last + reach);
  const auto [hard_in, hard_largest] = correction_roughness(skel, input, hard.output, n, first - reach, first - 1);
  const double rough = std::max(rough_in, rough_out);
  const double hard_rough = hard_in;
  ASSERT_GT(largest_out, 1e-3);
  ASSERT_GT(largest, 1e-3);
  EXPECT_LT(rough, 0.25 * largest) << "largest correction " << largest;
  EXPECT_LT(rough, hard_rough);
}

TEST(TemporalFalloff, FrameDependsOnlyOnFramesWithinTheWindow) {
  // what the pipeline's context relies on: repairing frames [f - C, f + C] alone, C = W + the smoothing
  // radius (context_frames), gives frame f's bytes
  const Skeleton skel = fixtures::smpl24();
  const int n = 61, window = 6;
  const std::vector<float> input = crossed_legs_clip(skel, n);
  const ClipRun whole = repair_clip(skel, input, window, 64);
  const std::size_t per = static_cast<std::size_t>(skel.num_joints) * 4;
  for (int f = 0; f < n; ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const int context = window + kSmoothingRadius;
    const int begin = std::max(0, f - context), end = std::min(n, f + context + 1);
    const std::vector<float> part(input.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(begin) * per),
                                  input.begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(end) * per));
    const ClipRun r = repair_clip(skel, part, window, 5);
    const std::size_t at = static_cast<std::size_t>(f - begin);
    EXPECT_EQ(0, std::memcmp(&r.output[at * per], &whole.output[static_cast<std::size_t>(f) * per], per * sizeof(float)));
    EXPECT_EQ(r.stats[at].status, whole.stats[static_cast<std::size_t>(f)].status);
    EXPECT_EQ(r.stats[at].after.total, whole.stats[static_cast<std::size_t>(f)].after.total);
  }
}

}  // namespace
}  // namespace declash::engine
