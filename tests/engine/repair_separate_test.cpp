// Method separate of engine/repair_batch.cpp: its descent gradient (on the margin-inflated energy)
// against central differences in double, full separation, unit-free steps, determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/batch_engine.hpp"
#include "engine/temporal_falloff.hpp"
#include "tests/engine/batch_fixtures.hpp"

namespace declash::engine {
namespace {

using fixtures::Quat;

Params separate_params(int falloff = 0) {
  Params p;
  p.method = Method::separate;
  p.falloff_frames = falloff;
  return p;
}

// the skeleton whose plain energy is the optimiser's: every radius grown by margin / 2
Skeleton inflated_skeleton(Skeleton skel, float margin) {
  for (float& r : skel.joint_radius) r += 0.5f * margin;
  for (float& r : skel.bone_radius) r += 0.5f * margin;
  return skel;
}

struct Repair {
  std::vector<float> input, output;
  std::vector<FrameStats> stats;
};

Repair run_engine(const Skeleton& skel, const Params& params, const std::vector<float>& input, int batch,
               Isa isa = Isa::baseline) {
  Repair r{input, input, std::vector<FrameStats>(input.size() / (static_cast<std::size_t>(skel.num_joints) * 4))};
  BatchEngine engine(params, skel.num_joints, batch, isa);
  std::vector<std::int64_t> before(static_cast<std::size_t>(skel.num_pairs()), 0), after(before);
  engine.repair(skel, r.output, r.stats, before, after);
  return r;
}

std::vector<float> colliding_frames(const Skeleton& skel, unsigned seed, int frames) {
  std::mt19937 rng(seed);
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < frames; ++f) poses.push_back(fixtures::colliding_pose<float>(skel, Params{}, rng, 0.35, 1 + f % 4));
  return fixtures::to_wxyz(poses);
}

TEST(RepairSeparate, InflatedGradientMatchesCentralDifferences) {
  const unsigned seed = 1701;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const float margin = 0.01f;  // large, so that the inflated pairs differ visibly from the plain ones
  const Skeleton skel = fixtures::smpl24();
  const Skeleton big = inflated_skeleton(skel, margin);
  Params params = separate_params();
  params.margin = margin;
  std::mt19937 rng(seed);
  const int frames = 16;
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < frames; ++f) poses.push_back(fixtures::colliding_pose<float>(skel, Params{}, rng, 0.35, 2));

  // the batched gradient of the inflated model (float)
  BatchModelStore store(skel.num_joints);
  BatchStateStore states(skel.num_joints, frames);
  const BatchModel& model = store.bind_inflated(skel, params, true, 0.5f * margin);
  const BatchKernels& k = batch_kernels_baseline();
  BatchState& s = states.state();
  const std::vector<float> rotations = fixtures::to_wxyz(poses);
  k.gather(model, s, rotations.data(), nullptr, frames);
  k.forward_kinematics(model, s);
  k.cull_pairs(model, s, s.valid, false);
  k.energy_gradient(model, s);
  const std::size_t n = static_cast<std::size_t>(s.lanes);

  int checked = 0;
  for (int f = 0; f < frames; ++f) {
    std::vector<Quat<double>> q = fixtures::cast_pose<double>(poses[static_cast<std::size_t>(f)]);
    for (auto& x : q) x.normalize();
    // inflated energy in double agrees with the batch's float energy to the rounding bound of sqrt(E)
    // (fixtures::energy_norm_rounding; the kernel's reach r_a + r_b + margin is the same sum in float)
    const double e = fixtures::pose_energy(big, params, q).total;
    EXPECT_NEAR(std::sqrt(double(s.energy_total[f])), std::sqrt(e),
                fixtures::energy_norm_rounding(big, params, q, fixtures::fk_distance_rounding(big)))
        << "frame " << f;
    for (int j = 1; j < skel.num_joints; ++j) {
      // a random tangent direction v _|_ q_j, central difference of E(normalize(q_j + h v))
      scalar::Vec4<double> qj(q[j].w(), q[j].x(), q[j].y(), q[j].z());
      scalar::Vec4<double> v = scalar::Vec4<double>::NullaryExpr([&] { return std::normal_distribution<double>()(rng); });
      v -= v.dot(qj) * qj;
      v.normalize();
      const double h = 1e-6;
      auto energy_at = [&](double sign) {
        std::vector<Quat<double>> moved = q;
        const scalar::Vec4<double> p = (qj + sign * h * v).normalized();
        moved[j] = Quat<double>(p[0], p[1], p[2], p[3]);
        return fixtures::pose_energy(big, params, moved).total;
      };
      const double fd = (energy_at(1.0) - energy_at(-1.0)) / (2.0 * h);
      double analytic = 0.0;
      for (int c = 0; c < 4; ++c)
        analytic += double(s.gradient[(static_cast<std::size_t>(j) * 4 + static_cast<std::size_t>(c)) * n +
                                      static_cast<std::size_t>(f)]) * v[c];
      // float gradient against a double difference: relative to the frame's gradient scale
      const double scale = std::sqrt(e) * 2.0 + 1e-9;
      EXPECT_NEAR(analytic, fd, 2e-3 * scale) << "frame " << f << " joint " << j;
      checked += std::abs(fd) > 1e-4 * scale ? 1 : 0;
    }
  }
  EXPECT_GT(checked, frames * 3);  // the directions were not all trivially flat
}

TEST(RepairSeparate, BindWithoutGrowthEqualsBind) {
  const Skeleton skel = fixtures::robot();
  BatchModelStore a(skel.num_joints), b(skel.num_joints);
  const BatchModel& plain = a.bind(skel, Params{}, true);
  const BatchModel& grown = b.bind_inflated(skel, Params{}, true, 0.0f);
  ASSERT_EQ(plain.num_sphere_pairs, grown.num_sphere_pairs);
  for (int k = 0; k < plain.num_sphere_pairs; ++k) EXPECT_EQ(plain.sphere_reach[k], grown.sphere_reach[k]);
  for (int k = 0; k < plain.num_capsule_pairs; ++k) EXPECT_EQ(plain.capsule_reach[k], grown.capsule_reach[k]);
  const BatchModel& wide = b.bind_inflated(skel, Params{}, true, 0.002f);
  for (int k = 0; k < plain.num_sphere_pairs; ++k) EXPECT_NEAR(wide.sphere_reach[k], plain.sphere_reach[k] + 0.004f, 1e-6f);
  EXPECT_FLOAT_EQ(wide.margin, 0.004f);
}

TEST(RepairSeparate, CollidingFramesEndAtExactlyZeroEnergy) {
  for (const Skeleton& skel : {fixtures::smpl24(), fixtures::robot()}) {
    const unsigned seed = 1702;
    SCOPED_TRACE("seed " + std::to_string(seed) + " joints " + std::to_string(skel.num_joints));
    const Repair r = run_engine(skel, separate_params(), colliding_frames(skel, seed, 64), 32);
    int zero = 0;
    for (std::size_t f = 0; f < r.stats.size(); ++f) {
      const FrameStats& s = r.stats[f];
      ASSERT_GT(s.before.total, 0.0f);
      // the reported energy is the written frame's, recomputed independently in double
      const auto written = fixtures::cast_pose<double>(fixtures::from_wxyz(r.output, skel.num_joints, f));
      const double e = fixtures::pose_energy(skel, Params{}, written).total;
      EXPECT_NEAR(std::sqrt(double(s.after.total)), std::sqrt(e),
                  fixtures::energy_norm_rounding(skel, Params{}, written, fixtures::fk_distance_rounding(skel)))
          << "frame " << f;
      zero += e == 0.0 ? 1 : 0;
      // the budget: params.steps per cap level, and once more without a cap (engine/methods/separate_kernel.cpp)
      EXPECT_LT(s.steps, Params{}.steps * (BatchModel::kJointCapLevels + 1)) << "frame " << f << " used the whole budget";
      EXPECT_NEAR(s.rotation_change,
                  largest_rotation_change(&r.input[f * static_cast<std::size_t>(skel.num_joints) * 4],
                                          &r.output[f * static_cast<std::size_t>(skel.num_joints) * 4], skel.num_joints),
                  1e-6f);
      // the root keeps its bits; every other quaternion stays unit
      for (int c = 0; c < 4; ++c)
        EXPECT_EQ(r.output[f * static_cast<std::size_t>(skel.num_joints) * 4 + static_cast<std::size_t>(c)],
                  r.input[f * static_cast<std::size_t>(skel.num_joints) * 4 + static_cast<std::size_t>(c)]);
      for (const auto& q : fixtures::from_wxyz(r.output, skel.num_joints, f)) EXPECT_NEAR(q.norm(), 1.0f, 1e-5f);
    }
    EXPECT_GE(zero, 63) << "of 64";
  }
}

TEST(RepairSeparate, StepsDoNotDependOnUnits) {
  // the same body in millimetres: offsets, radii and margin times 1000 give the same rotations
  const unsigned seed = 1703;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Skeleton skel = fixtures::smpl24();
  SkeletonSpec spec = datasets::smpl24_skeleton();
  for (float& t : spec.joint_offset) t *= 1000.0f;
  Skeleton mm = build_skeleton(spec, Params{});
  const std::vector<float> input = colliding_frames(skel, seed, 32);
  // the joint cap is an angle, unit-free by construction; without it the descent's steps must agree
  // exactly (with it, a joint's cap test can round differently at the two scales and the paths part)
  Params p_m = separate_params();
  p_m.max_joint_change = 0.0f;
  Params p_mm = p_m;
  p_mm.margin *= 1000.0f;
  p_mm.tolerance *= 1000.0f;
  const Repair a = run_engine(skel, p_m, input, 32);
  const Repair b = run_engine(mm, p_mm, input, 32);
  double largest = 0.0;
  for (std::size_t f = 0; f < a.stats.size(); ++f) {
    // same outcome at both scales: same status, same steps, and E = 0 wherever repaired
    EXPECT_EQ(b.stats[f].status, a.stats[f].status) << "frame " << f;
    EXPECT_EQ(b.stats[f].steps, a.stats[f].steps) << "frame " << f;
    if (a.stats[f].status == FrameStatus::repaired) {
      EXPECT_EQ(b.stats[f].after.total, 0.0f) << "frame " << f;
    }
    largest = std::max(largest, double(largest_rotation_change(&a.output[f * 96], &b.output[f * 96], 24)));
  }
  // float rounding differs at the two scales; a unit-dependent step would differ by far more
  EXPECT_LT(largest, 1e-3);
}

TEST(RepairSeparate, IdenticalBytesForAnyBatchSizeAndIsa) {
  const unsigned seed = 1704;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Skeleton skel = fixtures::smpl24();
  std::mt19937 rng(seed);
  const std::vector<float> input = fixtures::to_wxyz(fixtures::mixed_frames(skel, Params{}, rng, 120));
  const Params params = separate_params(4);
  const Repair one = run_engine(skel, params, input, 1);
  std::vector<Isa> isas = {Isa::baseline};
  if (cpu_has_avx2()) isas.push_back(Isa::avx2);
  for (Isa isa : isas) {
    for (int batch : {1, 7, 64, 500}) {
      SCOPED_TRACE("batch " + std::to_string(batch) + (isa == Isa::avx2 ? " avx2" : " baseline"));
      const Repair r = run_engine(skel, params, input, batch, isa);
      EXPECT_EQ(fixtures::bytes_of(r.output), fixtures::bytes_of(one.output));
      EXPECT_EQ(fixtures::stats_bytes(r.stats), fixtures::stats_bytes(one.stats));
    }
  }
}

TEST(RepairSeparate, PriorPullKeepsRotationChangeAtMostTheUnpulledOne) {
  // the pull back acts only where it leaves E unchanged to first order: separation is kept, the pose
  // ends no further from the original on the median
  const unsigned seed = 1705;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Skeleton skel = fixtures::smpl24();
  const std::vector<float> input = colliding_frames(skel, seed, 64);
  Params free = separate_params();
  free.prior_weight = 0.0f;
  Params pulled = free;
  pulled.prior_weight = 0.05f;
  const Repair a = run_engine(skel, free, input, 32);
  const Repair b = run_engine(skel, pulled, input, 32);
  std::vector<double> ca, cb;
  for (std::size_t f = 0; f < a.stats.size(); ++f) {
    EXPECT_EQ(b.stats[f].after.total, 0.0f) << "frame " << f;
    ca.push_back(a.stats[f].rotation_change);
    cb.push_back(b.stats[f].rotation_change);
  }
  std::sort(ca.begin(), ca.end());
  std::sort(cb.begin(), cb.end());
  EXPECT_LE(cb[cb.size() / 2], ca[ca.size() / 2] * 1.02);
}

TEST(RepairSeparate, JointCapRepairsEveryFrameTheUncappedDescentDoesAndTurnsJointsLess) {
  // least change (issue 12): with a cap on each joint's turn the descent spreads a correction over more
  // joints; a frame no cap clears gets the uncapped descent, so nothing the uncapped one repairs is lost
  for (const Skeleton& skel : {fixtures::smpl24(), fixtures::robot()}) {
    const unsigned seed = 1707;
    SCOPED_TRACE("seed " + std::to_string(seed) + " joints " + std::to_string(skel.num_joints));
    const std::vector<float> input = colliding_frames(skel, seed, 96);
    Params free = separate_params();
    free.max_joint_change = 0.0f;
    Params capped = free;
    capped.max_joint_change = 1.5f;
    const Repair a = run_engine(skel, free, input, 32);
    const Repair b = run_engine(skel, capped, input, 32);
    const float cap = 1.5f * 3.14159265f / 180.0f;
    double sum_a = 0.0, sum_b = 0.0;
    int within_cap_a = 0, within_cap_b = 0;
    for (std::size_t f = 0; f < a.stats.size(); ++f) {
      if (a.stats[f].status == FrameStatus::repaired) {
        EXPECT_EQ(b.stats[f].status, FrameStatus::repaired) << "frame " << f;
      }
      if (b.stats[f].status != FrameStatus::repaired) continue;
      // E = 0 of the written pose, independently in double
      const double e = fixtures::pose_energy(skel, Params{}, fixtures::from_wxyz(b.output, skel.num_joints, f)).total;
      EXPECT_LT(e, 1e-12) << "frame " << f;
      sum_a += double(a.stats[f].rotation_change);
      sum_b += double(b.stats[f].rotation_change);
      within_cap_a += a.stats[f].rotation_change <= cap * 1.0001f ? 1 : 0;
      within_cap_b += b.stats[f].rotation_change <= cap * 1.0001f ? 1 : 0;
    }
    // the cap binds: more frames keep every joint within it, and the joints turn less in all (these
    // fixture contacts are deep: the frames no cap level clears get the uncapped descent's pose)
    EXPECT_GT(within_cap_b, within_cap_a);
    EXPECT_LT(sum_b, sum_a);
  }
}

TEST(RepairSeparate, JointCapOfHalfATurnChangesNothing) {
  // no rotation is further than 180 degrees from another: the cap never binds, and every frame the
  // uncapped descent clears gets its output bit for bit (the cap's tests and projections are inert where
  // they do not bind; a frame it does not clear goes on to the next levels, so it may differ)
  const Skeleton skel = fixtures::smpl24();
  const std::vector<float> input = colliding_frames(skel, 1708, 64);
  Params free = separate_params();
  free.max_joint_change = 0.0f;
  Params wide = free;
  wide.max_joint_change = 180.0f;
  const Repair a = run_engine(skel, free, input, 32);
  const Repair b = run_engine(skel, wide, input, 32);
  const std::size_t per_frame = static_cast<std::size_t>(skel.num_joints) * 4;
  int compared = 0;
  for (std::size_t f = 0; f < a.stats.size(); ++f) {
    if (a.stats[f].status != FrameStatus::repaired) continue;
    ++compared;
    for (std::size_t k = 0; k < per_frame; ++k)
      ASSERT_EQ(a.output[f * per_frame + k], b.output[f * per_frame + k]) << "frame " << f << " float " << k;
    EXPECT_EQ(a.stats[f].steps, b.stats[f].steps) << "frame " << f;
  }
  EXPECT_GE(compared, 60);
}

TEST(RepairSeparate, RelaxingMovesEachFrameLessAndKeepsItClear) {
  // the final bisection back towards the original: every frame still at E = 0 (in double, independently),
  // each one's largest joint change at most the unrelaxed one's, and clearly less motion overall
  for (const Skeleton& skel : {fixtures::smpl24(), fixtures::robot()}) {
    const unsigned seed = 1706;
    SCOPED_TRACE("seed " + std::to_string(seed) + " joints " + std::to_string(skel.num_joints));
    const std::vector<float> input = colliding_frames(skel, seed, 64);
    Params plain = separate_params();
    plain.relax_steps = 0;
    Params relaxed = plain;
    relaxed.relax_steps = 12;
    const Repair a = run_engine(skel, plain, input, 32);
    const Repair b = run_engine(skel, relaxed, input, 32);
    const std::size_t per_frame = static_cast<std::size_t>(skel.num_joints) * 4;
    double sum_a = 0.0, sum_b = 0.0;
    int closer = 0;
    for (std::size_t f = 0; f < a.stats.size(); ++f) {
      if (a.stats[f].status != FrameStatus::repaired) continue;
      ASSERT_EQ(b.stats[f].status, FrameStatus::repaired) << "frame " << f;
      const double e = fixtures::pose_energy(skel, Params{}, fixtures::from_wxyz(b.output, skel.num_joints, f)).total;
      EXPECT_LT(e, 1e-12) << "frame " << f;
      EXPECT_EQ(b.stats[f].after.total, 0.0f) << "frame " << f;
      EXPECT_LE(b.stats[f].rotation_change, a.stats[f].rotation_change * (1.0f + 1e-4f) + 1e-6f) << "frame " << f;
      sum_a += double(a.stats[f].rotation_change);
      sum_b += double(b.stats[f].rotation_change);
      // the relaxed pose lies on the straight path from the input to the unrelaxed one
      const float change = largest_rotation_change(&input[f * per_frame], &b.output[f * per_frame], skel.num_joints);
      EXPECT_NEAR(change, b.stats[f].rotation_change, 1e-6f);
      closer += b.stats[f].rotation_change < 0.95f * a.stats[f].rotation_change ? 1 : 0;
    }
    // the margin's clearance is given back: less motion overall (these fixture contacts are deep, so the
    // 1 mm margin is a small part of their correction: 8 % here, 21 % of the median on shallow corpora)
    EXPECT_LT(sum_b, 0.97 * sum_a);
    EXPECT_GT(closer, 16);
  }
}

}  // namespace
}  // namespace declash::engine
