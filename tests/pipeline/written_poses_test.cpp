// What the pipeline writes, checked frame by frame over whole generated corpora against the energy of the
// written pose recomputed independently with the scalar reference path in double
// (engine/scalar_reference.hpp): every status says what the written pose is, clean frames keep their
// bits, a restored frame has its original bits, and /stats/pairs/*_after counts the written poses.
//
// Ties. The engine decides in float, the reference in double, so a pair within float rounding of
// touching (or a penetration within rounding of the tolerance) may be judged either way. The reference
// therefore also runs with every radius shrunk and grown by the float FK's rounding bound of a distance
// (fixtures::fk_distance_rounding): a pair that penetrates
// with shrunk radii penetrates for sure, one that penetrates only with grown radii is a tie.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "engine/frame_stats.hpp"
#include "engine/scalar_reference.hpp"
#include "tests/engine/batch_fixtures.hpp"
#include "tests/pipeline/pipeline_fixtures.hpp"

namespace declash::engine {
namespace {

Skeleton with_radii_grown(Skeleton skel, double by) {
  for (float& r : skel.joint_radius) r = static_cast<float>(double(r) + by);
  for (float& r : skel.bone_radius) r = static_cast<float>(double(r) + by);
  return skel;
}

// double energy of one wxyz frame, and which pairs penetrate
scalar::Energy<double> reference_energy(const Skeleton& skel, const Params& params, const float* frame,
                                        std::vector<std::uint8_t>& pairs) {
  std::vector<scalar::Quat<double>> q;
  for (int j = 0; j < skel.num_joints; ++j) {
    scalar::Quat<double> r(frame[4 * j], frame[4 * j + 1], frame[4 * j + 2], frame[4 * j + 3]);
    r.normalize();
    q.push_back(r);
  }
  std::vector<scalar::Vec3<double>> x(static_cast<std::size_t>(skel.num_joints));
  std::vector<scalar::Quat<double>> world(static_cast<std::size_t>(skel.num_joints));
  scalar::forward_kinematics<double>(skel, q.data(), scalar::Vec3<double>::Zero(), x.data(), world.data());
  return scalar::energy<double>(skel, params, x.data(), &pairs);
}

struct Case {
  std::string name;
  datasets::SkeletonKind skeleton;
  Params params;
};

Params method_params(Method method, int falloff = 6, int steps = 120) {
  Params p;
  p.method = method;
  p.falloff_frames = falloff;
  p.steps = steps;
  // a starved optimiser is one descent of `steps` steps: no joint-cap levels to go on with
  if (steps < 10) p.max_joint_change = 0.0f;
  return p;
}

std::vector<Case> cases() {
  using datasets::SkeletonKind;
  return {
      {"smpl24 seed", SkeletonKind::smpl24, method_params(Method::seed)},
      {"smpl24 separate", SkeletonKind::smpl24, method_params(Method::separate)},
      {"smpl24 separate, no falloff", SkeletonKind::smpl24, method_params(Method::separate, 0)},
      // a starved optimiser: many repairs and polishes fail, so restoring is exercised on every path
      {"smpl24 separate, 1 step", SkeletonKind::smpl24, method_params(Method::separate, 6, 1)},
      {"smpl24 seed, 5 steps", SkeletonKind::smpl24, method_params(Method::seed, 6, 5)},
      {"robot seed", SkeletonKind::robot, method_params(Method::seed)},
      {"robot separate", SkeletonKind::robot, method_params(Method::separate)},
  };
}

TEST(WrittenPoses, EveryStatusAgreesWithTheEnergyOfThePoseWritten) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name + ", generator seed 23");
    const MotionData data = fixtures::generated(9000, 5, 0.3, c.skeleton, 23);
    const fixtures::PipelineRun run = fixtures::run_all(data, true, 2, 64, 1024, 128, c.params);
    ASSERT_EQ(run.sink.frame_stats.size(), 9000u);
    const Skeleton skel = build_skeleton(data.header.skeleton, c.params);
    const double rounding = ::declash::fixtures::fk_distance_rounding(skel);
    const Skeleton shrunk = with_radii_grown(skel, -rounding), grown = with_radii_grown(skel, rounding);
    const std::size_t frame_floats = static_cast<std::size_t>(skel.num_joints) * 4;
    const bool separate = c.params.method == Method::separate;

    std::vector<std::int64_t> sure_after(static_cast<std::size_t>(skel.num_pairs())), maybe_after(sure_after);
    std::vector<std::uint8_t> pairs;
    int status_count[kFrameStatusCount] = {};
    int restored_or_kept = 0;
    for (std::size_t f = 0; f < run.sink.frame_stats.size(); ++f) {
      const FrameStats& s = run.sink.frame_stats[f];
      const float* written = &run.sink.rotations[f * frame_floats];
      const float* input = &data.frames.local_rotation[f * frame_floats];
      const bool same_bits = std::memcmp(written, input, frame_floats * sizeof(float)) == 0;
      ++status_count[static_cast<int>(s.status)];
      ASSERT_NE(s.status, FrameStatus::invalid) << "frame " << f;
      const scalar::Energy<double> e = reference_energy(skel, c.params, written, pairs);
      const scalar::Energy<double> sure = reference_energy(shrunk, c.params, written, pairs);
      for (std::size_t k = 0; k < pairs.size(); ++k) sure_after[k] += pairs[k];
      reference_energy(grown, c.params, written, pairs);
      for (std::size_t k = 0; k < pairs.size(); ++k) maybe_after[k] += pairs[k];
      // the reported energy is the written pose's
      EXPECT_NEAR(double(s.after.penetration), e.penetration, rounding) << "frame " << f;
      switch (s.status) {
        case FrameStatus::clean:
          EXPECT_TRUE(same_bits) << "clean frame " << f << " was moved";
          EXPECT_EQ(sure.total, 0.0) << "clean frame " << f << " collides, deepest " << e.penetration;
          break;
        case FrameStatus::smoothed:
          EXPECT_TRUE(separate);
          EXPECT_FALSE(same_bits) << "smoothed frame " << f << " was not moved";
          EXPECT_EQ(sure.total, 0.0) << "smoothed frame " << f << " collides, deepest " << e.penetration;
          break;
        case FrameStatus::repaired:
          EXPECT_GT(s.before.total, 0.0f);
          EXPECT_LE(e.penetration, double(c.params.tolerance) + rounding) << "repaired frame " << f;
          break;
        case FrameStatus::reduced:
        case FrameStatus::unchanged:
          EXPECT_GT(s.before.total, 0.0f);
          EXPECT_GT(e.penetration, double(c.params.tolerance) - rounding) << "frame " << f;
          // separate never writes a pose it did not repair: the frame has its original bits
          if (separate) {
            EXPECT_TRUE(same_bits && s.status == FrameStatus::unchanged) << "frame " << f;
          }
          break;
        case FrameStatus::invalid:
          break;
      }
      restored_or_kept += same_bits && s.before.total > 0.0f ? 1 : 0;
    }
    // the pair statistics count the written poses: every sure pair-frame, and no more than the ties
    std::int64_t ties = 0, counted = 0;
    for (std::size_t k = 0; k < sure_after.size(); ++k) {
      const std::int64_t after = run.summary.pairs[k].frames_after;
      EXPECT_LE(sure_after[k], after) << run.summary.pairs[k].name;
      EXPECT_GE(maybe_after[k], after) << run.summary.pairs[k].name;
      ties += maybe_after[k] - sure_after[k];
      counted += after;
    }
    // representative: collisions were there to repair, and the case did what it is meant to exercise
    EXPECT_GT(run.summary.total.colliding_before, 1500);
    if (separate) {
      EXPECT_GT(status_count[static_cast<int>(FrameStatus::smoothed)], c.params.falloff_frames > 0 ? 100 : -1);
      EXPECT_EQ(status_count[static_cast<int>(FrameStatus::reduced)], 0);
    }
    if (separate && c.params.steps < 10) {
      EXPECT_GT(restored_or_kept, 100) << "the starved optimiser should fail often";
    }
    RecordProperty(c.name + " ties", static_cast<int>(ties));
    std::printf("%s: statuses clean %d repaired %d reduced %d unchanged %d smoothed %d; pair-frames after %lld, ties %lld\n",
                c.name.c_str(), status_count[0], status_count[1], status_count[2], status_count[3], status_count[5],
                static_cast<long long>(counted), static_cast<long long>(ties));
  }
}

}  // namespace
}  // namespace declash::engine
