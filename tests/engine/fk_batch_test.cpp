#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tests/engine/batch_fixtures.hpp"

namespace declash::engine {
namespace {

using fixtures::KernelHarness;
using fixtures::Quat;
using fixtures::Vec3;

// root-relative world positions by a direct Eigen transform chain in double (no engine code involved)
std::vector<Eigen::Vector3d> eigen_fk_root_relative(const Skeleton& skel, const std::vector<Quat<float>>& pose) {
  std::vector<Eigen::Isometry3d> world(pose.size());
  std::vector<Eigen::Vector3d> x(pose.size());
  world[0] = Eigen::Isometry3d::Identity();
  x[0] = Eigen::Vector3d::Zero();
  for (int j = 1; j < skel.num_joints; ++j) {
    const Eigen::Vector3d t(skel.joint_offset[3 * j], skel.joint_offset[3 * j + 1], skel.joint_offset[3 * j + 2]);
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.linear() = pose[static_cast<std::size_t>(j)].cast<double>().normalized().toRotationMatrix();
    local.translation() = t;
    world[static_cast<std::size_t>(j)] = world[static_cast<std::size_t>(skel.joint_parent[j])] * local;
    x[static_cast<std::size_t>(j)] = world[static_cast<std::size_t>(j)].translation();
  }
  return x;
}

void expect_fk_matches(const Skeleton& skel, unsigned seed) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const int frames = 37;  // not a multiple of the chunk: the last lanes are padding
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < frames; ++f) poses.push_back(fixtures::random_pose<float>(skel.num_joints, rng));
  KernelHarness h(skel, Params{}, frames);
  h.gather(fixtures::to_wxyz(poses), frames);
  h.fk();

  double worst = 0.0;
  for (int f = 0; f < frames; ++f) {
    const auto& pose = poses[static_cast<std::size_t>(f)];
    const std::vector<Eigen::Vector3d> direct = eigen_fk_root_relative(skel, pose);
    // the scalar reference with the root at the origin and unrotated, in double
    std::vector<Quat<double>> q = fixtures::cast_pose<double>(pose);
    q[0] = Quat<double>::Identity();
    std::vector<Vec3<double>> x(q.size());
    std::vector<Quat<double>> rot(q.size());
    scalar::forward_kinematics<double>(skel, q.data(), Vec3<double>::Zero(), x.data(), rot.data());
    for (int j = 0; j < skel.num_joints; ++j) {
      const Eigen::Vector3d batched(h.position(j, 0, static_cast<std::size_t>(f)), h.position(j, 1, static_cast<std::size_t>(f)),
                                    h.position(j, 2, static_cast<std::size_t>(f)));
      worst = std::max(worst, (batched - x[static_cast<std::size_t>(j)]).norm());
      EXPECT_LT((batched - x[static_cast<std::size_t>(j)]).norm(), 1e-5) << "frame " << f << " joint " << j;
      EXPECT_LT((batched - direct[static_cast<std::size_t>(j)]).norm(), 1e-5) << "frame " << f << " joint " << j;
    }
  }
  EXPECT_GT(worst, 0.0);  // float really differs from double somewhere: the comparison is not vacuous
}

TEST(FkBatch, FkSimdMatchesScalarReference) {
  expect_fk_matches(fixtures::smpl24(), 101);
  expect_fk_matches(fixtures::robot(), 102);
}

TEST(FkBatch, RootPoseDoesNotMovePositionsRelativeToIt) {
  // two frames equal but for the root quaternion give identical root-relative positions
  const Skeleton skel = fixtures::smpl24();
  std::mt19937 rng(7);
  SCOPED_TRACE("seed 7");
  std::vector<Quat<float>> a = fixtures::random_pose<float>(skel.num_joints, rng);
  std::vector<Quat<float>> b = a;
  b[0] = fixtures::random_unit_quat<float>(rng);
  KernelHarness h(skel, Params{}, 2);
  h.gather(fixtures::to_wxyz({a, b}), 2);
  h.fk();
  for (int j = 0; j < skel.num_joints; ++j)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(h.position(j, c, 0), h.position(j, c, 1));
}

TEST(FkBatch, GatherMarksInvalidFramesAndReplacesThemByIdentity) {
  const Skeleton skel = fixtures::smpl24();
  std::mt19937 rng(11);
  SCOPED_TRACE("seed 11");
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < 6; ++f) poses.push_back(fixtures::random_pose<float>(skel.num_joints, rng));
  std::vector<float> flat = fixtures::to_wxyz(poses);
  const std::size_t frame = static_cast<std::size_t>(skel.num_joints) * 4;
  flat[1 * frame + 4 * 3 + 2] = std::numeric_limits<float>::quiet_NaN();   // frame 1: NaN
  flat[2 * frame + 4 * 5 + 0] = std::numeric_limits<float>::infinity();    // frame 2: inf
  for (int c = 0; c < 4; ++c) flat[3 * frame + 4 * 7 + c] = 0.0f;           // frame 3: zero quaternion
  for (int c = 0; c < 4; ++c) flat[4 * frame + 4 * 2 + c] *= 1.01f;         // frame 4: |q| = 1.01
  for (int c = 0; c < 4; ++c) flat[5 * frame + 4 * 2 + c] *= 1.0005f;       // frame 5: inside the tolerance
  KernelHarness h(skel, Params{}, 6);
  h.gather(flat, 6);
  const std::int32_t expected_valid[] = {1, 0, 0, 0, 0, 1};
  for (std::size_t f = 0; f < 6; ++f) {
    EXPECT_EQ(h.state().valid[f], expected_valid[f]) << "frame " << f;
    if (!expected_valid[f]) {
      for (int j = 0; j < skel.num_joints; ++j) {
        EXPECT_EQ(h.quat(j, 0, f), 1.0f);
        for (int c = 1; c < 4; ++c) EXPECT_EQ(h.quat(j, c, f), 0.0f);
      }
    }
  }
  // padding lanes are invalid identity frames too
  for (std::size_t f = 6; f < h.lanes(); ++f) EXPECT_EQ(h.state().valid[f], 0);
}

TEST(FkBatch, RenormalizeNormalisesOnlyFiniteNonzeroQuaternions) {
  const Skeleton skel = fixtures::smpl24();
  std::mt19937 rng(12);
  SCOPED_TRACE("seed 12");
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < 2; ++f) poses.push_back(fixtures::random_pose<float>(skel.num_joints, rng));
  std::vector<float> flat = fixtures::to_wxyz(poses);
  const std::size_t frame = static_cast<std::size_t>(skel.num_joints) * 4;
  for (int c = 0; c < 4; ++c) flat[4 * 2 + c] *= 3.0f;           // frame 0: |q| = 3, normalisable
  for (int c = 0; c < 4; ++c) flat[frame + 4 * 2 + c] = 0.0f;    // frame 1: zero, never valid
  Params params;
  params.renormalize = true;
  KernelHarness h(skel, params, 2);
  h.gather(flat, 2);
  EXPECT_EQ(h.state().valid[0], 1);
  EXPECT_EQ(h.state().renormalized[0], 1);
  EXPECT_EQ(h.state().valid[1], 0);
  double norm2 = 0.0;
  for (int c = 0; c < 4; ++c) norm2 += double(h.quat(2, c, 0)) * double(h.quat(2, c, 0));
  EXPECT_NEAR(std::sqrt(norm2), 1.0, 1e-6);
  EXPECT_NEAR(h.quat(2, 1, 0), flat[4 * 2 + 1] / 3.0f, 1e-6f);
}

}  // namespace
}  // namespace declash::engine
