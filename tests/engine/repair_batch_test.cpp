#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <cstring>
#include <random>

#include "datasets/generator.hpp"
#include "engine/batch_engine.hpp"
#include "engine/scalar_reference.hpp"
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
      // float kernels against double: the rounding bound of sqrt(E) (fixtures::energy_norm_rounding)
      const double tol = fixtures::energy_norm_rounding(skel, Params{}, fixtures::cast_pose<double>(pose),
                                                        fixtures::fk_distance_rounding(skel));
      EXPECT_NEAR(std::sqrt(double(s.after.total)), std::sqrt(e), tol) << "frame " << f;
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

TEST(RepairBatch, OneSeedStepAgreesWithTheScalarStepToFloatRounding) {
  // One step q1 = normalize(q - eta g) in float (batched) against the same step in double (scalar
  // reference, energy_and_gradient). The bound on each component of q1, derived per frame:
  //   |dq1| <= eta |dg| + 8u,  u = 2^-24:
  //   8u covers the float roundings of q - eta g (one each, |q| = 1) and of the normalisation (a square
  //   root, a division and a product, each relative u) plus rounding the double reference to float;
  //   |dg| sums over the P penetrating pairs the error of 2 w pen d(dist)/dq, where the distance of
  //   two float joints is off by at most delta (fixtures::fk_distance_rounding), the lever d(dist)/dq
  //   is at most 2L (L the body's largest reach, 2 for the quaternion's half angle), and the contact
  //   normal turns by at most delta / d, d >= r_a + r_b - pen_max the smallest penetrating distance:
  //     |dg| <= P * 2w * (delta * 2L + pen_max * (2 delta + 2L delta / d)),  w = max(1, lambda).
  const Skeleton skel = fixtures::smpl24();
  const unsigned seed = 703;
  SCOPED_TRACE("seed " + std::to_string(seed));
  Params params;
  params.steps = 1;
  const Repaired r = repair_colliding(skel, seed, 64, 1);
  const double u = std::ldexp(1.0, -24);
  const double delta = fixtures::fk_distance_rounding(skel);
  const double reach = fixtures::largest_reach(skel);
  const double w = std::max(1.0, double(params.lambda));
  int checked = 0;
  double worst_ratio = 0.0;
  for (std::size_t f = 0; f < r.stats.size(); ++f) {
    std::vector<Quat<double>> q = fixtures::cast_pose<double>(fixtures::from_wxyz(r.input, skel.num_joints, f));
    std::vector<scalar::Vec4<double>> g(q.size());
    const scalar::Energy<double> e = scalar::energy_and_gradient<double>(skel, params, q.data(), g.data());
    std::vector<scalar::Vec3<double>> x(q.size());
    std::vector<Quat<double>> world(q.size());
    std::vector<std::uint8_t> penetrating;
    scalar::forward_kinematics<double>(skel, q.data(), scalar::Vec3<double>::Zero(), x.data(), world.data());
    scalar::energy<double>(skel, params, x.data(), &penetrating);
    const double pairs = double(std::count(penetrating.begin(), penetrating.end(), 1));
    // reach sums of the penetrating pairs (sphere pairs first, then capsule pairs, as pair indices run)
    double d = std::numeric_limits<double>::infinity();
    const std::size_t spheres = skel.sphere_pairs.size();
    for (std::size_t k = 0; k < penetrating.size(); ++k) {
      if (!penetrating[k]) continue;
      const double reach_sum = k < spheres ? double(skel.joint_radius[static_cast<std::size_t>(skel.sphere_pairs[k].i)]) +
                                                 double(skel.joint_radius[static_cast<std::size_t>(skel.sphere_pairs[k].j)])
                                           : double(skel.capsule_radius(skel.capsule_pairs[k - spheres].m)) +
                                                 double(skel.capsule_radius(skel.capsule_pairs[k - spheres].n));
      d = std::min(d, reach_sum - e.penetration);
    }
    if (!(d > 0.0)) continue;  // a contact deeper than the smallest radius: its normal is ill-conditioned
    const double dg = pairs * 2.0 * w * (delta * 2.0 * reach + e.penetration * (2.0 * delta + 2.0 * reach * delta / d));
    const double bound = double(params.step_size) * dg + 8.0 * u;
    const std::vector<Quat<float>> stepped = fixtures::from_wxyz(r.output, skel.num_joints, f);
    for (std::size_t j = 1; j < q.size(); ++j) {
      const scalar::Vec4<double> qj(q[j].w(), q[j].x(), q[j].y(), q[j].z());
      const scalar::Vec4<double> ref = (qj - double(params.step_size) * g[j]).normalized();
      const double got[4] = {stepped[j].w(), stepped[j].x(), stepped[j].y(), stepped[j].z()};
      for (int c = 0; c < 4; ++c) {
        EXPECT_NEAR(got[c], ref[c], bound) << "frame " << f << " joint " << j;
        worst_ratio = std::max(worst_ratio, std::abs(got[c] - ref[c]) / bound);
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 48) << "of 64";
  std::printf("one seed step: largest error %.3g of the bound\n", worst_ratio);
}

TEST(RepairBatch, WholeSeedRepairsAgreeWithTheScalarOnesButForTies) {
  // Every colliding frame of a generated corpus through the batched (float) and the scalar (double)
  // seed repair: equal statuses on at least 99.9 % of frames, and wherever the step counts or the
  // statuses differ the frame must be a tie. (Equal step counts on 99.9 % are out of reach: the seed
  // descent stops only at E exactly 0, and about half the frames spend their last steps at penetrations
  // of 1e-9 m, far below float resolution, where float and double reach 0 at different steps.) A tie: one side stopped at E = 0 before the budget while both end within float
  // rounding of E = 0 (deepest penetration <= delta, fixtures::fk_distance_rounding: the descent's last
  // steps are below what float can resolve, so where exactly it reaches 0 is rounding), or a deepest
  // penetration ends within delta of the tolerance, where float and double may fall on either side.
  datasets::GeneratorOptions g;
  g.frames = 6000;
  g.clips = 3;
  g.seed = 704;
  g.colliding_fraction = 0.5;
  SCOPED_TRACE("generator seed 704");
  datasets::GeneratedSource source(g);
  engine::FrameBlock block;
  source.read(0, g.frames, block);
  const Skeleton skel = build_skeleton(source.header().skeleton, Params{});
  std::vector<float> output = block.local_rotation;
  std::vector<FrameStats> stats(static_cast<std::size_t>(g.frames));
  BatchEngine engine(Params{}, skel.num_joints, 64);
  std::vector<std::int64_t> before(static_cast<std::size_t>(skel.num_pairs()), 0), after(before);
  engine.repair(skel, output, stats, before, after);
  const double delta = fixtures::fk_distance_rounding(skel);
  const float tolerance = Params{}.tolerance;
  int colliding = 0, agree = 0, same_status = 0;
  for (std::size_t f = 0; f < stats.size(); ++f) {
    if (stats[f].before.total == 0.0f) continue;
    ++colliding;
    std::vector<Quat<float>> pose = fixtures::from_wxyz(block.local_rotation, skel.num_joints, f);
    const FrameStats ref = scalar::repair_seed(skel, Params{}, pose.data());
    same_status += ref.status == stats[f].status ? 1 : 0;
    if (ref.steps == stats[f].steps && ref.status == stats[f].status) {
      ++agree;
      continue;
    }
    const FrameStats& got = stats[f];
    const bool zero_tie = (got.steps < Params{}.steps || ref.steps < Params{}.steps) &&
                          double(got.after.penetration) <= delta && double(ref.after.penetration) <= delta;
    const bool tolerance_tie = std::abs(double(ref.after.penetration) - double(tolerance)) <= delta ||
                               std::abs(double(got.after.penetration) - double(tolerance)) <= delta;
    EXPECT_TRUE(zero_tie || tolerance_tie)
        << "frame " << f << ": batched " << got.steps << " steps, " << status_name(got.status) << ", deepest "
        << got.after.penetration << "; scalar " << ref.steps << " steps, " << status_name(ref.status)
        << ", deepest " << ref.after.penetration << " (rounding bound " << delta << ")";
  }
  EXPECT_GT(colliding, 2000);
  EXPECT_GE(same_status, colliding - colliding / 1000) << same_status << " of " << colliding << " agree in status";
  std::printf("whole seed repairs: %d of %d frames agree, %d in status\n", agree, colliding, same_status);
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
