#include <gtest/gtest.h>

#include <random>

#include "tests/engine/batch_fixtures.hpp"

namespace declash::engine {
namespace {

using fixtures::KernelHarness;
using fixtures::Quat;
using fixtures::Vec3;

// every capsule pair-frame that penetrates (double reference, all pairs tested) lies in a live chunk,
// and live chunks are exactly those with a lane whose bounding spheres overlap (brute force in double)
void expect_candidates_cover_all_pairs(const Skeleton& skel, unsigned seed) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const Params params;
  const int frames = 96;
  const auto poses = fixtures::mixed_frames(skel, params, rng, frames);
  KernelHarness h(skel, params, frames);
  h.gather(fixtures::to_wxyz(poses), frames);
  h.fk();
  h.kernels.cull_capsule_pairs(h.model, h.state(), h.state().valid, true);
  const std::size_t chunks = h.lanes() / kChunkLanes;
  const std::size_t spheres = skel.sphere_pairs.size();
  std::int64_t penetrating = 0, overlapping = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    std::vector<Quat<double>> q = fixtures::cast_pose<double>(poses[f]);
    std::vector<Vec3<double>> x(q.size());
    std::vector<Quat<double>> rot(q.size());
    scalar::forward_kinematics<double>(skel, q.data(), Vec3<double>::Zero(), x.data(), rot.data());
    std::vector<std::uint8_t> pen;
    scalar::energy<double>(skel, params, x.data(), &pen);
    for (std::size_t k = 0; k < skel.capsule_pairs.size(); ++k) {
      const std::size_t live = h.state().capsule_live[k * chunks + f / kChunkLanes];
      if (pen[spheres + k]) {
        ++penetrating;
        EXPECT_EQ(live, 1u) << "frame " << f << " " << pair_name(skel, static_cast<int>(spheres + k));
      }
      // bounding spheres in double, with a margin on both sides of float rounding
      const int m = skel.capsule_pairs[k].m, n = skel.capsule_pairs[k].n;
      const auto xm = x[static_cast<std::size_t>(m)], pm = x[static_cast<std::size_t>(skel.joint_parent[m])];
      const auto xn = x[static_cast<std::size_t>(n)], pn = x[static_cast<std::size_t>(skel.joint_parent[n])];
      const double gap = (0.5 * (xm + pm) - 0.5 * (xn + pn)).norm() - 0.5 * (xm - pm).norm() - 0.5 * (xn - pn).norm() -
                         double(skel.capsule_radius(m)) - double(skel.capsule_radius(n));
      if (gap < -1e-4) {
        ++overlapping;
        EXPECT_EQ(live, 1u) << "frame " << f << " pair " << k;
      }
    }
  }
  EXPECT_GT(penetrating, 10);
  // it culls: far fewer pair-frames reach the exact test than exist
  EXPECT_GT(h.state().pairs_culled, h.state().pairs_tested);
  EXPECT_EQ(h.state().pairs_tested + h.state().pairs_culled,
            static_cast<std::int64_t>(frames) * static_cast<std::int64_t>(skel.capsule_pairs.size()));
  // the tested count is exactly the number of overlapping bounding-sphere pair-frames, up to lanes
  // within float rounding of the bound
  EXPECT_NEAR(double(h.state().pairs_tested), double(overlapping), 0.01 * double(overlapping) + 2.0);
}

TEST(BroadphaseBatch, BroadphaseFindsSameCandidatesAsAllPairs) {
  expect_candidates_cover_all_pairs(fixtures::smpl24(), 801);
  expect_candidates_cover_all_pairs(fixtures::robot(), 802);
}

TEST(BroadphaseBatch, ChunksWithoutSurvivorsAreSkippedAndPaddingIsNotCounted) {
  // every frame is the rest pose of the robot: a chunk's liveness is the rest pose's, per pair
  const Skeleton skel = fixtures::robot();
  std::vector<std::vector<Quat<float>>> poses(5, std::vector<Quat<float>>(static_cast<std::size_t>(skel.num_joints),
                                                                          Quat<float>::Identity()));
  KernelHarness h(skel, Params{}, 40);
  h.gather(fixtures::to_wxyz(poses), 5);
  h.fk();
  h.kernels.cull_capsule_pairs(h.model, h.state(), h.state().valid, true);
  const std::size_t chunks = h.lanes() / kChunkLanes;
  ASSERT_EQ(chunks, 3u);
  std::int64_t live_pairs = 0;
  for (std::size_t k = 0; k < skel.capsule_pairs.size(); ++k) {
    // chunks 1 and 2 hold only padding: never live
    EXPECT_EQ(h.state().capsule_live[k * chunks + 1], 0);
    EXPECT_EQ(h.state().capsule_live[k * chunks + 2], 0);
    live_pairs += h.state().capsule_live[k * chunks];
  }
  EXPECT_EQ(h.state().pairs_tested, 5 * live_pairs);
  EXPECT_EQ(h.state().pairs_tested + h.state().pairs_culled, 5 * static_cast<std::int64_t>(skel.capsule_pairs.size()));
}

}  // namespace
}  // namespace declash::engine
