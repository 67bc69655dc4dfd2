// Numerical safety of the batched engine: seeded random (mostly heavily colliding) poses, extreme
// poses and degenerate skeletons (a single joint, zero-length bones, every joint at one point with
// explicit radii, tiny and huge bodies, huge step sizes) go through engine::BatchEngine::check and
// ::repair. Whatever the input, every result is finite, every output quaternion is unit, the root
// rotation and clean frames come back bit-identical, and no frame becomes `invalid` that was valid.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>

#include "datasets/skeletons.hpp"
#include "engine/batch_engine.hpp"
#include "engine/skeleton.hpp"

namespace declash::reliability {
namespace {

using engine::FrameStats;
using engine::FrameStatus;

double norm4(const float* q) {
  double sum = 0.0;
  for (int c = 0; c < 4; ++c) sum += static_cast<double>(q[c]) * static_cast<double>(q[c]);
  return std::sqrt(sum);
}

// a uniformly random unit quaternion (w, x, y, z) from normalised Gaussians
void random_quat(std::mt19937& rng, float* q) {
  std::normal_distribution<float> normal(0.0f, 1.0f);
  double n = 0.0;
  do {
    for (int c = 0; c < 4; ++c) q[c] = normal(rng);
    n = norm4(q);
  } while (n < 1e-3);
  for (int c = 0; c < 4; ++c) q[c] = static_cast<float>(static_cast<double>(q[c]) / n);
}


bool finite_parts(const engine::EnergyParts& e) {
  return std::isfinite(e.sphere) && std::isfinite(e.capsule) && std::isfinite(e.total) && std::isfinite(e.penetration) &&
         e.sphere >= 0.0f && e.capsule >= 0.0f && e.total >= 0.0f && e.penetration >= 0.0f;
}

struct RunCounts {
  int colliding = 0;
  int modified = 0;
};

// Repairs rotations [n][J][4] (unit wxyz) with params and checks every promise; returns what happened.
RunCounts repair_and_check(const engine::SkeletonSpec& spec, const engine::Params& params, std::vector<float> rotations,
                           int batch_frames = 64) {
  const engine::Skeleton skel = engine::build_skeleton(spec, params);
  const int joints = skel.num_joints;
  const std::size_t frames = rotations.size() / (4 * static_cast<std::size_t>(joints));
  const std::vector<float> input = rotations;
  std::vector<FrameStats> stats(frames);
  std::vector<std::int64_t> before(static_cast<std::size_t>(skel.num_pairs())), after(before.size());
  engine::BatchEngine batch(params, joints, batch_frames);
  batch.repair(skel, rotations, stats, before, after);

  std::vector<FrameStats> check_stats(frames);
  std::vector<std::int64_t> hits(before.size());
  batch.check(skel, input, check_stats, hits);

  RunCounts counts;
  const std::size_t frame_values = 4 * static_cast<std::size_t>(joints);
  for (std::size_t f = 0; f < frames; ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    const FrameStats& s = stats[f];
    EXPECT_NE(s.status, FrameStatus::invalid) << "a valid frame was marked invalid";
    EXPECT_TRUE(finite_parts(s.before) && finite_parts(s.after)) << "energies " << s.before.total << " -> " << s.after.total;
    EXPECT_TRUE(std::isfinite(s.rotation_change));
    EXPECT_TRUE(finite_parts(check_stats[f].before));
    // detection alone sees the same energy as repair's first pass
    EXPECT_EQ(check_stats[f].before.total, s.before.total);
    const float* out = &rotations[f * frame_values];
    const float* in = &input[f * frame_values];
    EXPECT_EQ(std::memcmp(out, in, 4 * sizeof(float)), 0) << "the root rotation changed";
    if (s.status == FrameStatus::clean) {
      EXPECT_EQ(std::memcmp(out, in, frame_values * sizeof(float)), 0) << "a clean frame changed";
    } else {
      ++counts.colliding;
    }
    counts.modified += std::memcmp(out, in, frame_values * sizeof(float)) != 0;
    for (int j = 0; j < joints; ++j) {
      const float* q = out + 4 * j;
      const bool finite = std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(q[3]);
      EXPECT_TRUE(finite) << "joint " << j << " quaternion is not finite";
      // renormalised in float: a few ulp; inputs within tolerance are passed through where untouched
      if (std::memcmp(q, in + 4 * j, 4 * sizeof(float)) != 0) {
        EXPECT_NEAR(norm4(q), 1.0, 1e-5) << "joint " << j << " left the unit sphere";
      }
    }
  }
  for (std::size_t k = 0; k < before.size(); ++k) {
    EXPECT_GE(before[k], 0);
    EXPECT_GE(after[k], 0);
    EXPECT_EQ(hits[k], before[k]) << "pair " << k;
  }
  return counts;
}

std::vector<float> random_poses(std::mt19937& rng, int frames, int joints) {
  std::vector<float> q(static_cast<std::size_t>(frames) * static_cast<std::size_t>(joints) * 4);
  for (std::size_t i = 0; i < q.size(); i += 4) random_quat(rng, &q[i]);
  return q;
}

TEST(NumericalSafety, RandomPosesRepairToFiniteUnitQuaternions) {
  const std::pair<const char*, engine::SkeletonSpec> skeletons[] = {{"smpl24", datasets::smpl24_skeleton()},
                                                                    {"robot", datasets::robot_skeleton()}};
  for (const auto& [name, spec] : skeletons) {
    for (const std::uint32_t seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
      std::mt19937 rng(seed);
      const int joints = static_cast<int>(spec.joint_parent.size());
      constexpr int kFrames = 200;
      const RunCounts counts = repair_and_check(spec, engine::Params{}, random_poses(rng, kFrames, joints));
      // representative: uniformly random poses mostly collide, and repair moves them
      EXPECT_GE(counts.colliding, kFrames / 3);
      EXPECT_GE(counts.modified, counts.colliding / 2);
    }
  }
}

// Rotations by pi (w = 0), -identity, tiny angles, components at +-1, norms at the edge of the
// tolerance: nothing special for the optimiser, so it must stay finite and unit.
TEST(NumericalSafety, ExtremePosesStayFiniteAndUnit) {
  const engine::SkeletonSpec spec = datasets::smpl24_skeleton();
  const int joints = static_cast<int>(spec.joint_parent.size());
  constexpr std::uint32_t kSeed = 9;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  std::mt19937 rng(kSeed);
  const float s = std::sqrt(0.5f);
  const std::vector<std::array<float, 4>> special = {
      {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}, {-1, 0, 0, 0}, {0, s, s, 0},
      {1, 1e-7f, 0, 0}, {s, -s, 0, 0}, {0, -s, 0, s}, {1.0009f, 0, 0, 0}, {0, 0, 0.9991f, 0},
  };
  constexpr int kFrames = 160;
  std::vector<float> rotations(static_cast<std::size_t>(kFrames) * joints * 4);
  std::uniform_int_distribution<std::size_t> pick(0, special.size() - 1);
  for (std::size_t i = 0; i < rotations.size(); i += 4) {
    const std::array<float, 4>& q = special[pick(rng)];
    std::copy(q.begin(), q.end(), rotations.begin() + static_cast<std::ptrdiff_t>(i));
  }
  const RunCounts counts = repair_and_check(spec, engine::Params{}, rotations);
  EXPECT_GT(counts.colliding, 0);
}

engine::SkeletonSpec chain(int joints, float bone, std::vector<float> radius = {}) {
  engine::SkeletonSpec spec;
  for (int j = 0; j < joints; ++j) {
    spec.joint_name.push_back("j" + std::to_string(j));
    spec.joint_parent.push_back(j - 1);
    spec.joint_offset.insert(spec.joint_offset.end(), {0.0f, j == 0 ? 1.0f : bone, 0.0f});
  }
  spec.joint_radius = std::move(radius);
  return spec;
}

TEST(NumericalSafety, DegenerateSkeletonsGiveFiniteResults) {
  constexpr std::uint32_t kSeed = 21;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  std::mt19937 rng(kSeed);
  struct Case {
    const char* name;
    engine::SkeletonSpec spec;
  };
  // a branching body where some bones have zero length (coincident joints)
  engine::SkeletonSpec mixed = datasets::smpl24_skeleton();
  for (const int j : {3, 6, 9, 13, 16, 20}) std::fill_n(mixed.joint_offset.begin() + 3 * j, 3, 0.0f);
  // every joint at one point, but with explicit radii: every tested pair penetrates at distance 0
  engine::SkeletonSpec collapsed = datasets::smpl24_skeleton();
  std::fill(collapsed.joint_offset.begin() + 3, collapsed.joint_offset.end(), 0.0f);
  collapsed.joint_radius.assign(collapsed.joint_parent.size(), 0.05f);
  engine::SkeletonSpec tiny = datasets::smpl24_skeleton();
  for (float& v : tiny.joint_offset) v *= 1e-4f;
  engine::SkeletonSpec huge = datasets::smpl24_skeleton();
  for (float& v : huge.joint_offset) v *= 1e3f;
  const Case cases[] = {
      {"single joint", chain(1, 0.0f)},
      {"two joints", chain(2, 0.3f)},
      {"zero-length chain", chain(12, 0.0f)},
      {"zero-length chain with radii", chain(12, 0.0f, std::vector<float>(12, 0.1f))},
      {"mixed zero-length bones", mixed},
      {"all joints at one point with radii", collapsed},
      {"tiny body", tiny},
      {"huge body", huge},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const int joints = static_cast<int>(c.spec.joint_parent.size());
    ASSERT_EQ(engine::validate_skeleton(c.spec), "");
    repair_and_check(c.spec, engine::Params{}, random_poses(rng, 48, joints), 16);
  }
}

// A step size a thousand times the default and many steps: the projection and normalisation keep q unit.
TEST(NumericalSafety, HugeStepSizeKeepsQuaternionsUnit) {
  constexpr std::uint32_t kSeed = 5;
  SCOPED_TRACE("seed " + std::to_string(kSeed));
  std::mt19937 rng(kSeed);
  const engine::SkeletonSpec spec = datasets::smpl24_skeleton();
  for (const float step : {5.0f, 50.0f, 1e6f}) {
    SCOPED_TRACE("step " + std::to_string(step));
    engine::Params params;
    params.step_size = step;
    params.steps = 200;
    repair_and_check(spec, params, random_poses(rng, 32, static_cast<int>(spec.joint_parent.size())), 32);
  }
}

}  // namespace
}  // namespace declash::reliability
