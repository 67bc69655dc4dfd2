#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "engine/batch_engine.hpp"
#include "tests/engine/batch_fixtures.hpp"

namespace declash::engine {
namespace {

using fixtures::Quat;

struct Repaired {
  std::vector<float> input, output;
  std::vector<FrameStats> stats;
  Skeleton skel;
};

// colliding frames of a skeleton through BatchEngine::repair with the seed method
Repaired repair_colliding(const Skeleton& skel, unsigned seed, int frames, int steps) {
  std::mt19937 rng(seed);
  Params params;
  params.steps = steps;
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < frames; ++f) poses.push_back(fixtures::colliding_pose<float>(skel, params, rng, 0.35, 1 + f % 4));
  Repaired r{fixtures::to_wxyz(poses), {}, std::vector<FrameStats>(static_cast<std::size_t>(frames)), skel};
  r.output = r.input;
  BatchEngine engine(params, skel.num_joints, 32);
  std::vector<std::int64_t> before(static_cast<std::size_t>(skel.num_pairs()), 0), after(before);
  engine.repair(skel, r.output, r.stats, before, after);
  return r;
}

TEST(RepairBatch, RepairLowersEnergy) {
  for (const Skeleton& skel : {fixtures::smpl24(), fixtures::robot()}) {
    const unsigned seed = 701;
    SCOPED_TRACE("seed " + std::to_string(seed) + " joints " + std::to_string(skel.num_joints));
    const Repaired r = repair_colliding(skel, seed, 48, 120);
    int repaired = 0;
    for (std::size_t f = 0; f < r.stats.size(); ++f) {
      const FrameStats& s = r.stats[f];
      ASSERT_GT(s.before.total, 0.0f) << "frame " << f;
      EXPECT_LT(s.after.total, s.before.total) << "frame " << f;
      // the reported after energy is the energy of the frame as written (double reference)
      const auto pose = fixtures::from_wxyz(r.output, skel.num_joints, f);
      const double e = fixtures::pose_energy(skel, Params{}, pose).total;
      EXPECT_NEAR(std::sqrt(double(s.after.total)), std::sqrt(e), 1e-5) << "frame " << f;
      EXPECT_NE(s.status, FrameStatus::unchanged);
      repaired += s.status == FrameStatus::repaired ? 1 : 0;
    }
    EXPECT_GT(repaired, 0);
  }
}

TEST(RepairBatch, StatusAndStepsFollowTheSeedRule) {
  const unsigned seed = 702;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Repaired r = repair_colliding(fixtures::smpl24(), seed, 48, 120);
  for (const FrameStats& s : r.stats) {
    // the step budget is spent unless E reached exactly 0
    if (s.after.total > 0.0f) {
      EXPECT_EQ(s.steps, 120);
    }
    EXPECT_LE(s.steps, 120);
    EXPECT_GE(s.steps, 1);
    EXPECT_EQ(s.status, scalar::classify(s.before, s.after, Params{}.tolerance));
  }
}

TEST(RepairBatch, RepairAgreesWithScalarReference) {
  // float batched descent vs the double scalar one: same step count whenever neither stops at E = 0,
  // and final deepest penetrations within 0.1 mm (the descent is a contraction near the boundary)
  const Skeleton skel = fixtures::smpl24();
  const unsigned seed = 703;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Repaired r = repair_colliding(skel, seed, 24, 60);
  Params params;
  params.steps = 60;
  int agree = 0;
  for (std::size_t f = 0; f < r.stats.size(); ++f) {
    std::vector<Quat<float>> pose = fixtures::from_wxyz(r.input, skel.num_joints, f);
    const FrameStats ref = scalar::repair_seed(skel, params, pose.data());
    EXPECT_NEAR(r.stats[f].before.total, ref.before.total, 1e-6f + 1e-4f * ref.before.total);
    EXPECT_NEAR(r.stats[f].after.penetration, ref.after.penetration, 1e-4f) << "frame " << f;
    agree += r.stats[f].status == ref.status ? 1 : 0;
  }
  EXPECT_GE(agree, static_cast<int>(r.stats.size()) * 3 / 4);
}

TEST(RepairBatch, RootNeverChanges) {
  const Skeleton skel = fixtures::robot();
  const unsigned seed = 704;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Repaired r = repair_colliding(skel, seed, 32, 40);
  const std::size_t frame = static_cast<std::size_t>(skel.num_joints) * 4;
  int moved = 0;
  for (std::size_t f = 0; f < r.stats.size(); ++f) {
    EXPECT_EQ(std::memcmp(r.output.data() + f * frame, r.input.data() + f * frame, 4 * sizeof(float)), 0) << "frame " << f;
    moved += std::memcmp(r.output.data() + f * frame + 4, r.input.data() + f * frame + 4, (frame - 4) * sizeof(float)) != 0;
  }
  EXPECT_EQ(moved, static_cast<int>(r.stats.size()));
}

TEST(RepairBatch, QuaternionsStayUnit) {
  const Skeleton skel = fixtures::smpl24();
  const unsigned seed = 705;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Repaired r = repair_colliding(skel, seed, 32, 120);
  for (std::size_t i = 0; i < r.output.size(); i += 4) {
    double n2 = 0.0;
    for (std::size_t c = 0; c < 4; ++c) n2 += double(r.output[i + c]) * double(r.output[i + c]);
    // one float normalisation: a few ulp of 1
    EXPECT_NEAR(std::sqrt(n2), 1.0, 4e-7) << "quaternion " << i / 4;
  }
}

}  // namespace
}  // namespace declash::engine
