#include "engine/scalar_reference.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "tests/engine/batch_fixtures.hpp"
#include "tests/reference/dense_segment_distance.hpp"
#include "tests/reference/test_bodies.hpp"

namespace declash::engine::scalar {
namespace {

using fixtures::cast_pose;
using fixtures::chain_spec;
using fixtures::colliding_pose;
using fixtures::kPi;
using fixtures::plausible_pose;
using fixtures::pose_energy;

Quat<double> about(double angle, const Vec3<double>& axis) {
  return Quat<double>(Eigen::AngleAxisd(angle, axis.normalized()));
}

// ---- forward kinematics --------------------------------------------------------------------------

// root at (1,2,3) turned 90 deg about z; joint 1 offset (1,0,0) turned 90 deg about x; joint 2 offset
// (0,1,0) turned 90 deg about y; joint 3 offset (0,0,1). By hand:
//   x1 = (1,2,3) + Rz (1,0,0) = (1,3,3)
//   x2 = x1 + Rz Rx (0,1,0) = x1 + Rz (0,0,1) = (1,3,4)
//   x3 = x2 + Rz Rx Ry (0,0,1) = x2 + Rz Rx (1,0,0) = x2 + Rz (1,0,0) = (1,4,4)
template <class T>
void check_hand_computed_arm() {
  const Skeleton skel = build_skeleton(
      chain_spec({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {0.1f, 0.1f, 0.1f, 0.1f}), Params{});
  const T half = T(std::sqrt(0.5));
  const Quat<T> q[4] = {Quat<T>(half, 0, 0, half), Quat<T>(half, half, 0, 0), Quat<T>(half, 0, half, 0),
                        Quat<T>(T(1), 0, 0, 0)};
  Vec3<T> x[4];
  Quat<T> world[4];
  forward_kinematics<T>(skel, q, Vec3<T>(1, 2, 3), x, world);
  const T tol = T(8) * std::numeric_limits<T>::epsilon() * T(4);
  const Vec3<T> want[4] = {{1, 2, 3}, {1, 3, 3}, {1, 3, 4}, {1, 4, 4}};
  for (int j = 0; j < 4; ++j) {
    SCOPED_TRACE(::testing::Message() << "joint " << j);
    EXPECT_LT((x[j] - want[j]).norm(), tol);
  }
  // joint 2's frame maps its local axes as Rz Rx Ry: x -> (0,1,0), y -> (-1,0,0), z -> (0,0,-1)... by hand:
  // Ry: x->-z, y->y, z->x; Rx: y->z, z->-y; Rz: x->y, y->-x
  // local x: Ry -> (0,0,-1), Rx -> (0,1,0), Rz -> (-1,0,0)
  // local y: Ry -> (0,1,0), Rx -> (0,0,1), Rz -> (0,0,1)
  EXPECT_LT((world[2] * Vec3<T>(1, 0, 0) - Vec3<T>(-1, 0, 0)).norm(), tol);
  EXPECT_LT((world[2] * Vec3<T>(0, 1, 0) - Vec3<T>(0, 0, 1)).norm(), tol);
}

TEST(ScalarFk, MatchesHandComputedArmFloat) { check_hand_computed_arm<float>(); }
TEST(ScalarFk, MatchesHandComputedArmDouble) { check_hand_computed_arm<double>(); }

TEST(ScalarFk, SlightlyNonUnitQuaternionsRotateRigidly) {
  // a quaternion scaled by 1.0005 (inside the validity tolerance) must not stretch the bone
  const Skeleton skel = build_skeleton(chain_spec({{0, 0, 0}, {0.5f, 0, 0}, {0, 0.4f, 0}}), Params{});
  const Quat<double> unit = about(0.7, {1, 2, 3});
  Quat<double> q[3] = {unit, unit, unit};
  for (Quat<double>& r : q) r.coeffs() *= 1.0005;
  Vec3<double> x[3];
  Quat<double> world[3];
  forward_kinematics<double>(skel, q, Vec3<double>::Zero(), x, world);
  EXPECT_NEAR((x[1] - x[0]).norm(), double(0.5f), 1e-15);
  EXPECT_NEAR((x[2] - x[1]).norm(), double(0.4f), 1e-15);
}

// ---- energies ------------------------------------------------------------------------------------

// chain 0 -(1,0,0)- 1 -(0,1,0)- 2 -(-1,0,0)- 3: joint 3 sits 1 m from joint 0, the only sphere pair.
// Turning joint 1 by theta about z puts joint 3 at (1 - sin - cos, cos - sin, 0), so
// |x3 - x0|^2 = 3 - 2 (sin theta + cos theta). Up to theta = 0.6 bone 3 stays clear of bone 1.
Skeleton hinge_skeleton(float r0, float r3) {
  return build_skeleton(chain_spec({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}}, {r0, 0.0f, 0.1f, r3}),
                        Params{});
}

std::vector<Quat<double>> hinge_pose(double theta) {
  return {Quat<double>::Identity(), about(theta, {0, 0, 1}), Quat<double>::Identity(), Quat<double>::Identity()};
}

TEST(ScalarEnergy, SpherePairHasKnownPenetration) {
  const Skeleton skel = hinge_skeleton(0.3f, 0.8f);
  ASSERT_EQ(skel.sphere_pairs.size(), 1u);
  const double r = double(0.3f) + double(0.8f);
  for (double theta : {0.0, 0.2, 0.4, 0.6}) {
    SCOPED_TRACE(::testing::Message() << "theta " << theta);
    const double dist = std::sqrt(3.0 - 2.0 * (std::sin(theta) + std::cos(theta)));
    std::vector<Vec3<double>> x(4);
    std::vector<Quat<double>> world(4);
    // any root translation: the energy only sees relative positions
    forward_kinematics<double>(skel, hinge_pose(theta).data(), Vec3<double>(5, -2, 7), x.data(), world.data());
    std::vector<std::uint8_t> hit;
    const Energy<double> e = energy<double>(skel, Params{}, x.data(), &hit);
    const double pen = std::max(0.0, r - dist);
    EXPECT_NEAR(e.sphere, pen * pen, 1e-14);
    EXPECT_NEAR(e.penetration, pen, 1e-14);
    EXPECT_EQ(e.capsule, 0.0);  // bones 1 and 3 stay >= 0.4 apart (radii 0.3 + 0.1)
    EXPECT_NEAR(e.total, pen * pen, 1e-14);
    ASSERT_EQ(hit.size(), static_cast<std::size_t>(skel.num_pairs()));
    EXPECT_EQ(hit[0], pen > 0 ? 1 : 0);
  }
}

// root 0 at the origin; bone 3 = [(-0.5,-0.5,1), (0.5,-0.5,1)] along x, radius r2 = 0.05; bone 5 =
// [(0,1,1+h), (0,-1,1+h)] along y, radius r4 = 0.07. They cross h = 0.1 apart at s = 0.5, t = 0.75, so the
// only penetrating pair is (3, 5), 0.05 + 0.07 - 0.1 = 0.02 deep. Every other radius is 0.
Skeleton crossing_skeleton(float h) {
  engine::SkeletonSpec spec;
  spec.joint_name = {"root", "stem", "bar_a", "bar_b", "arm_a", "arm_b"};
  spec.joint_parent = {-1, 0, 1, 2, 0, 4};
  spec.joint_offset = {0, 0, 0, 0, 0, 1, -0.5f, -0.5f, 0, 1, 0, 0, 0, 1, 1 + h, 0, -2, 0};
  spec.joint_radius = {0, 0, 0.05f, 0, 0.07f, 0};
  return build_skeleton(spec, Params{});
}

TEST(ScalarEnergy, CrossingCapsulesHaveKnownPenetration) {
  const Skeleton skel = crossing_skeleton(0.1f);
  std::vector<Quat<double>> q(6, Quat<double>::Identity());
  std::vector<Vec3<double>> x(6);
  std::vector<Quat<double>> world(6);
  forward_kinematics<double>(skel, q.data(), Vec3<double>::Zero(), x.data(), world.data());
  std::vector<std::uint8_t> hit;
  Params params;
  params.lambda = 2.0f;
  const Energy<double> e = energy<double>(skel, params, x.data(), &hit);
  const double pen = double(0.05f) + double(0.07f) - (double(1.0f + 0.1f) - 1.0);
  EXPECT_NEAR(e.capsule, pen * pen, 1e-15);
  EXPECT_EQ(e.sphere, 0.0);
  EXPECT_NEAR(e.total, 2.0 * pen * pen, 1e-15);
  EXPECT_NEAR(e.penetration, pen, 1e-15);
  // exactly one flag, on capsule pair (3, 5)
  int flagged = 0;
  for (int k = 0; k < skel.num_pairs(); ++k) {
    if (!hit[k]) continue;
    ++flagged;
    ASSERT_GE(k, static_cast<int>(skel.sphere_pairs.size()));
    const BonePair p = skel.capsule_pairs[k - skel.sphere_pairs.size()];
    EXPECT_EQ(std::min(p.m, p.n), 3);
    EXPECT_EQ(std::max(p.m, p.n), 5);
  }
  EXPECT_EQ(flagged, 1);
}

// independent energy: every pair from scratch, capsules by the dense search, in long double
Energy<long double> brute_energy(const Skeleton& skel, const Params& params, const std::vector<Vec3<double>>& xd,
                                 std::vector<std::uint8_t>& hit) {
  using V = Eigen::Matrix<long double, 3, 1>;
  std::vector<V> x(xd.size());
  for (std::size_t j = 0; j < xd.size(); ++j) x[j] = xd[j].cast<long double>();
  Energy<long double> e;
  hit.clear();
  auto add = [&](long double pen, long double& part) {
    hit.push_back(pen > 0 ? 1 : 0);
    if (pen <= 0) return;
    part += pen * pen;
    e.penetration = std::max(e.penetration, pen);
  };
  for (const JointPair& p : skel.sphere_pairs)
    add((long double)skel.joint_radius[p.i] + skel.joint_radius[p.j] - (x[p.i] - x[p.j]).norm(), e.sphere);
  for (const BonePair& p : skel.capsule_pairs) {
    const auto d = fixtures::dense_segment_distance<long double>(x[skel.joint_parent[p.m]], x[p.m],
                                                                 x[skel.joint_parent[p.n]], x[p.n], 64);
    add((long double)skel.capsule_radius(p.m) + skel.capsule_radius(p.n) - d.distance, e.capsule);
  }
  e.total = e.sphere + (long double)params.lambda * e.capsule;
  return e;
}

TEST(ScalarEnergy, MatchesBruteForcePairSumsOnRandomPoses) {
  const unsigned seed = 31u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  const Params params;
  // the robot's links overlap at rest (hips, shoulders, head): drop those pairs, as a user would
  Params robot_params = params;
  robot_params.exclude_rest_overlaps = true;
  for (const Skeleton& skel : {fixtures::smpl24(params), fixtures::robot(robot_params)}) {
    int colliding = 0;
    for (int i = 0; i < 40; ++i) {
      const auto pose = i % 2 ? fixtures::random_pose<double>(skel.num_joints, rng)
                              : plausible_pose<double>(skel.num_joints, rng, 0.3);
      std::vector<Vec3<double>> x(pose.size());
      std::vector<Quat<double>> world(pose.size());
      forward_kinematics<double>(skel, pose.data(), Vec3<double>::Zero(), x.data(), world.data());
      std::vector<std::uint8_t> hit, want_hit;
      const Energy<double> e = energy<double>(skel, params, x.data(), &hit);
      const Energy<long double> want = brute_energy(skel, params, x, want_hit);
      // a pair within rounding of contact may legitimately flip; none does on these seeds
      EXPECT_EQ(hit, want_hit);
      const double tol = 1e-13 * (1.0 + skel.num_pairs());
      EXPECT_NEAR(e.sphere, double(want.sphere), tol);
      EXPECT_NEAR(e.capsule, double(want.capsule), tol);
      EXPECT_NEAR(e.total, double(want.total), tol);
      EXPECT_NEAR(e.penetration, double(want.penetration), 1e-13);
      colliding += e.total > 0;
    }
    // representative: both clean and colliding poses
    EXPECT_GT(colliding, 10);
    EXPECT_LT(colliding, 40);
  }
}

TEST(ScalarEnergy, InvariantUnderRootRotationAndTranslation) {
  const unsigned seed = 7u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  const Skeleton skel = fixtures::smpl24();
  const Params params;
  std::uniform_real_distribution<double> far(-100.0, 100.0);
  for (int i = 0; i < 30; ++i) {
    auto pose = colliding_pose<double>(skel, params, rng);
    std::vector<Vec3<double>> x(pose.size());
    std::vector<Quat<double>> world(pose.size());
    forward_kinematics<double>(skel, pose.data(), Vec3<double>::Zero(), x.data(), world.data());
    const Energy<double> e0 = energy<double>(skel, params, x.data());
    ASSERT_GT(e0.total, 0.0);
    pose[0] = fixtures::random_unit_quat<double>(rng);
    forward_kinematics<double>(skel, pose.data(), Vec3<double>(far(rng), far(rng), far(rng)), x.data(),
                               world.data());
    const Energy<double> e1 = energy<double>(skel, params, x.data());
    // positions near 100 m carry 1e-14 m of rounding; penetrations of ~1 cm turn that into ~1e-15 m^2
    EXPECT_NEAR(e1.total, e0.total, 1e-12);
    EXPECT_NEAR(e1.penetration, e0.penetration, 1e-12);
  }
}

TEST(ScalarEnergy, FloatAgreesWithDoubleToRoundingAtMeterScale) {
  const unsigned seed = 8u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  const Skeleton skel = fixtures::smpl24();
  const Params params;
  for (int i = 0; i < 30; ++i) {
    const auto pose_f = colliding_pose<float>(skel, params, rng);
    const auto pose_d = cast_pose<double>(pose_f);
    std::vector<Vec3<float>> xf(pose_f.size());
    std::vector<Quat<float>> wf(pose_f.size());
    std::vector<Vec3<double>> xd(pose_f.size());
    std::vector<Quat<double>> wd(pose_f.size());
    forward_kinematics<float>(skel, pose_f.data(), Vec3<float>(0, 0.93f, 0), xf.data(), wf.data());
    forward_kinematics<double>(skel, pose_d.data(), Vec3<double>(0, double(0.93f), 0), xd.data(), wd.data());
    // the float FK's rounding bound (fixtures::fk_distance_rounding, with the root 0.93 m out): a distance
    // is off by at most delta, a position by half of it
    const double delta = fixtures::fk_distance_rounding(skel, double(0.93f));
    for (std::size_t j = 0; j < xf.size(); ++j) EXPECT_LT((xf[j].cast<double>() - xd[j]).norm(), 0.5 * delta);
    const Energy<float> ef = energy<float>(skel, params, xf.data());
    const Energy<double> ed = energy<double>(skel, params, xd.data());
    // sqrt(E) is a length, off by at most the norm bound of the penetrations (fixtures::energy_norm_rounding);
    // the deepest penetration by at most delta
    EXPECT_NEAR(std::sqrt(double(ef.total)), std::sqrt(ed.total), fixtures::energy_norm_rounding(skel, params, pose_d, delta));
    EXPECT_NEAR(double(ef.penetration), ed.penetration, delta);
  }
}

// ---- gradient ------------------------------------------------------------------------------------

Vec4<double> wxyz(const Quat<double>& q) { return {q.w(), q.x(), q.y(), q.z()}; }

double energy_at(const Skeleton& skel, const Params& params, std::vector<Quat<double>> pose, int k,
                 const Vec4<double>& value) {
  const Vec4<double> n = value.normalized();
  pose[k] = Quat<double>(n[0], n[1], n[2], n[3]);
  return pose_energy(skel, params, pose).total;
}

struct GradientCheck {
  double worst_relative = 0.0;  // largest (|g.v - fd| - noise) / max(|g.v|, |fd|)
  double worst_raw = 0.0;       // largest |g.v - fd| / |g.v| where |g.v| > 1e-3 max |g| (for the report)
  int compared = 0;
};

// For every non-root joint and a few random unit tangent directions v, compares g.v with the central
// difference of E(normalize(q +- h v)); also checks g is tangent and the root's gradient is 0.
// The central difference carries rounding noise: E = sum pen^2 is off by about 2 sqrt(E) dpen + eps E,
// with dpen ~ eps times the coordinates (~2 m), so allow 64 eps (E + 2 m sqrt(E)) / h; truncation is
// O(h^2) and negligible at h = 1e-6. Beyond that noise, the relative error must stay under 1e-6.
void check_gradient(const Skeleton& skel, const Params& params, const std::vector<Quat<double>>& pose,
                    std::mt19937& rng, GradientCheck& out) {
  std::vector<Vec4<double>> g(pose.size());
  const Energy<double> e = energy_and_gradient<double>(skel, params, pose.data(), g.data());
  ASSERT_NEAR(e.total, pose_energy(skel, params, pose).total, 1e-15);
  EXPECT_EQ(g[0], Vec4<double>::Zero());
  double g_scale = 0.0;
  for (const Vec4<double>& gk : g) g_scale = std::max(g_scale, gk.norm());
  std::normal_distribution<double> normal(0.0, 1.0);
  const double h = 1e-6;
  const double eps = std::numeric_limits<double>::epsilon();
  for (int k = 1; k < skel.num_joints; ++k) {
    const Vec4<double> q = wxyz(pose[k]);
    EXPECT_LE(std::abs(g[k].dot(q)), 1e-14 * (g_scale + 1e-300)) << "gradient of joint " << k << " not tangent";
    for (int trial = 0; trial < 2; ++trial) {
      Vec4<double> v(normal(rng), normal(rng), normal(rng), normal(rng));
      v -= v.dot(q) * q;
      v.normalize();
      const double analytic = g[k].dot(v);
      const double e_plus = energy_at(skel, params, pose, k, q + h * v);
      const double e_minus = energy_at(skel, params, pose, k, q - h * v);
      const double fd = (e_plus - e_minus) / (2.0 * h);
      const double e_max = std::max({e_plus, e_minus, e.total});
      const double noise = 64.0 * eps * (e_max + 2.0 * std::sqrt(e_max)) / h;
      const double error = std::max(0.0, std::abs(analytic - fd) - noise);
      const double rel = error / std::max({std::abs(analytic), std::abs(fd), 1e-300});
      out.worst_relative = std::max(out.worst_relative, rel);
      if (std::abs(analytic) > 1e-3 * g_scale)
        out.worst_raw = std::max(out.worst_raw, std::abs(analytic - fd) / std::abs(analytic));
      ++out.compared;
      EXPECT_LT(rel, 1e-6) << "joint " << k << ": analytic " << analytic << " vs central difference " << fd
                           << " (noise " << noise << ")";
    }
  }
}

TEST(ScalarGradient, MatchesCentralDifferencesOnRandomCollidingPoses) {
  const unsigned seed = 99u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  Params params;
  params.lambda = 1.5f;  // a lambda other than 1 catches a missing factor
  GradientCheck check;
  // the robot's links overlap at rest (hips, shoulders, head): drop those pairs, as a user would
  Params robot_params = params;
  robot_params.exclude_rest_overlaps = true;
  const Skeleton skeletons[] = {fixtures::smpl24(params), fixtures::robot(robot_params),
                                build_skeleton(fixtures::small_body_spec(), params)};
  for (const Skeleton& skel : skeletons) {
    for (int i = 0; i < 12; ++i) {
      const auto pose = colliding_pose<double>(skel, params, rng, 0.35, 2);
      ASSERT_GT(pose_energy(skel, params, pose).total, 0.0);
      check_gradient(skel, params, pose, rng, check);
      if (HasFailure()) return;
    }
  }
  std::printf("gradient check: %d directions, worst relative error beyond noise %.3g, raw %.3g\n", check.compared,
              check.worst_relative, check.worst_raw);
  EXPECT_GT(check.compared, 500);
}

TEST(ScalarGradient, MatchesCentralDifferencesAtRotationAnglesNearZeroAndPi) {
  // a folded chain with fat spheres collides in almost any pose, whatever the joint angles
  const unsigned seed = 5u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  const Params params;
  const Skeleton skel = build_skeleton(
      // offsets off the axes, so that no bones are parallel or meet exactly at angle 0 (kinks of E)
      chain_spec({{0, 0, 0}, {0.3f, 0.05f, 0.02f}, {0.04f, 0.28f, -0.03f}, {-0.27f, 0.06f, 0.08f},
                  {0.05f, -0.31f, 0.02f}, {0.26f, 0.03f, -0.07f}},
                 {0.25f, 0.2f, 0.25f, 0.2f, 0.25f, 0.2f}),
      params);
  GradientCheck check;
  int colliding = 0;
  for (double angle : {0.0, 1e-7, 1e-3, 1.0, kPi - 1e-3, kPi - 1e-7, kPi}) {
    SCOPED_TRACE(::testing::Message() << "angle " << angle);
    for (int trial = 0; trial < 6; ++trial) {
      std::vector<Quat<double>> pose(skel.num_joints);
      pose[0] = fixtures::random_unit_quat<double>(rng);
      for (int j = 1; j < skel.num_joints; ++j) pose[j] = fixtures::random_rotation_by<double>(rng, angle);
      if (pose_energy(skel, params, pose).total == 0.0) continue;
      ++colliding;
      check_gradient(skel, params, pose, rng, check);
      if (HasFailure()) return;
    }
  }
  EXPECT_GT(colliding, 30);
  std::printf("gradient check near 0 and pi: %d directions, worst relative error beyond noise %.3g, raw %.3g\n",
              check.compared, check.worst_relative, check.worst_raw);
}

TEST(ScalarGradient, HingeGradientMatchesClosedForm) {
  // E(theta) = (r - sqrt(3 - 2 (sin + cos)))^2 for the hinge; dq/dtheta = (-sin(theta/2), 0, 0, cos(theta/2)) / 2
  const Skeleton skel = hinge_skeleton(0.3f, 0.8f);
  const double r = double(0.3f) + double(0.8f);
  for (double theta : {0.1, 0.3, 0.5, 0.6}) {
    SCOPED_TRACE(::testing::Message() << "theta " << theta);
    const auto pose = hinge_pose(theta);
    std::vector<Vec4<double>> g(4);
    energy_and_gradient<double>(skel, Params{}, pose.data(), g.data());
    const double dist = std::sqrt(3.0 - 2.0 * (std::sin(theta) + std::cos(theta)));
    const double ddist = -(std::cos(theta) - std::sin(theta)) / dist;
    const double want = -2.0 * (r - dist) * ddist;
    const Vec4<double> dq = 0.5 * Vec4<double>(-std::sin(theta / 2), 0, 0, std::cos(theta / 2));
    EXPECT_NEAR(g[1].dot(dq), want, 1e-13);
    // joint 3 is a leaf: turning it moves nothing
    EXPECT_EQ(g[3].norm(), 0.0);
  }
}

TEST(ScalarGradient, CoincidentCentresContributeNoGradient) {
  // joint 3 lands exactly on joint 0 and both bones pass through it: distance 0, no push direction
  const Skeleton skel = build_skeleton(chain_spec({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, -1, 0}}, {0.3f, 0, 0.1f, 0.3f}),
                                       Params{});
  std::vector<Quat<double>> pose(4, Quat<double>::Identity());
  std::vector<Vec4<double>> g(4);
  const Energy<double> e = energy_and_gradient<double>(skel, Params{}, pose.data(), g.data());
  EXPECT_GT(e.total, 0.0);
  for (const Vec4<double>& gk : g) {
    EXPECT_TRUE(gk.allFinite());
    EXPECT_EQ(gk.norm(), 0.0);
  }
}

// ---- repair --------------------------------------------------------------------------------------

bool same_bits(const Quat<float>& a, const Quat<float>& b) {
  return std::memcmp(a.coeffs().data(), b.coeffs().data(), 4 * sizeof(float)) == 0;
}

TEST(ScalarRepair, CleanFramesAreBitIdentical) {
  const unsigned seed = 11u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  const Skeleton skel = fixtures::smpl24();
  const Params params;
  int clean = 0;
  for (int i = 0; i < 100; ++i) {
    auto pose = plausible_pose<float>(skel.num_joints, rng, 0.2);
    // perturb the norms slightly: a clean frame keeps even its rounding
    for (auto& q : pose) q.coeffs() *= 1.0f + 3e-7f;
    if (pose_energy(skel, params, pose).total > 0.0) continue;
    ++clean;
    const auto original = pose;
    const FrameStats stats = repair_seed(skel, params, pose.data());
    EXPECT_EQ(stats.status, FrameStatus::clean);
    EXPECT_EQ(stats.steps, 0);
    EXPECT_EQ(stats.before.total, 0.0f);
    EXPECT_EQ(stats.after.total, 0.0f);
    for (std::size_t j = 0; j < pose.size(); ++j) EXPECT_TRUE(same_bits(pose[j], original[j])) << "joint " << j;
  }
  EXPECT_GT(clean, 30);
}

TEST(ScalarRepair, LowersEnergyKeepsRootAndUnitQuaternionsOnSmplCorpus) {
  const unsigned seed = 12u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  const Skeleton skel = fixtures::smpl24();
  const Params params;
  int repaired = 0;
  const int frames = 40;
  for (int i = 0; i < frames; ++i) {
    auto pose = colliding_pose<float>(skel, params, rng, 0.35, 2);
    const auto original = pose;
    const double before = pose_energy(skel, params, pose).total;
    ASSERT_GT(before, 0.0);
    const FrameStats stats = repair_seed(skel, params, pose.data());
    const auto after = pose_energy(skel, params, pose);
    EXPECT_LT(after.total, before);
    EXPECT_TRUE(same_bits(pose[0], original[0])) << "root changed";
    for (const auto& q : pose) EXPECT_NEAR(double(q.norm()), 1.0, 4e-7);
    // the stats describe the returned frame, in float: repair_seed computes them in double and narrows
    // them once (relative error <= 2^-24); doubling that covers the two double paths' own differences
    // (energy_and_gradient against energy, a few hundred roundings of 2^-53 at most)
    constexpr double kNarrowed = 0x1p-23;
    EXPECT_NEAR(double(stats.before.total), before, kNarrowed * before);
    EXPECT_NEAR(double(stats.after.total), after.total, kNarrowed * after.total);
    EXPECT_NEAR(double(stats.after.penetration), after.penetration, kNarrowed * after.penetration);
    EXPECT_LE(stats.steps, params.steps);
    // an early stop means E reached exactly 0 in double; rounding the frame to float may leave a
    // penetration of rounding size only
    if (stats.steps < params.steps) {
      EXPECT_LE(stats.after.penetration, 1e-6f);
    }
    EXPECT_EQ(stats.status, classify(stats.before, stats.after, params.tolerance));
    EXPECT_NE(stats.status, FrameStatus::clean);
    repaired += stats.status == FrameStatus::repaired;
  }
  // DESIGN §1.6 measured ~91% under 0.1 mm; demand a clear majority on this small corpus
  EXPECT_GT(repaired, frames / 2);
}

TEST(ScalarRepair, OneStepIsANormalizedGradientStepOnNonRootJoints) {
  const unsigned seed = 13u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  const Skeleton skel = fixtures::smpl24();
  Params params;
  params.steps = 1;
  params.step_size = 0.2f;
  for (int i = 0; i < 10; ++i) {
    auto pose = colliding_pose<float>(skel, params, rng);
    const auto pose_d = cast_pose<double>(pose);
    std::vector<Vec4<double>> g(pose.size());
    energy_and_gradient<double>(skel, params, pose_d.data(), g.data());
    const FrameStats stats = repair_seed(skel, params, pose.data());
    EXPECT_EQ(stats.steps, 1);
    for (std::size_t j = 1; j < pose.size(); ++j) {
      const Vec4<double> want = (wxyz(pose_d[j]) - double(params.step_size) * g[j]).normalized();
      const Vec4<double> got = wxyz(pose[j].cast<double>());
      EXPECT_LT((got - want).norm(), 2e-7) << "joint " << j;
    }
  }
}

TEST(ScalarRepair, StopsAtTheFirstStepWhereEnergyIsZero) {
  const unsigned seed = 14u;
  SCOPED_TRACE(::testing::Message() << "seed " << seed);
  std::mt19937 rng(seed);
  const Skeleton skel = fixtures::smpl24();
  const Params params;
  int early = 0;
  for (int i = 0; i < 60 && early < 5; ++i) {
    const auto start = colliding_pose<float>(skel, params, rng);
    auto pose = start;
    const FrameStats stats = repair_seed(skel, params, pose.data());
    if (stats.steps >= params.steps) continue;
    ++early;
    // it stopped because E hit 0 (up to the final rounding to float)
    EXPECT_LE(stats.after.penetration, 1e-6f);
    // one step fewer still collides
    Params fewer = params;
    fewer.steps = stats.steps - 1;
    auto again = start;
    const FrameStats shorter = repair_seed(skel, fewer, again.data());
    EXPECT_EQ(shorter.steps, stats.steps - 1);
    EXPECT_GT(shorter.after.total, 0.0f);
  }
  EXPECT_GT(early, 0) << "no frame reached E = 0: the early stop is untested";
}

TEST(ScalarRepair, StatusFollowsOutcome) {
  const Params params;
  // unchanged: coincident centres give no descent direction, E stays
  {
    const Skeleton skel = build_skeleton(
        chain_spec({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, -1, 0}}, {0.3f, 0, 0.1f, 0.3f}), params);
    std::vector<Quat<float>> pose(4, Quat<float>::Identity());
    const FrameStats stats = repair_seed(skel, params, pose.data());
    EXPECT_EQ(stats.status, FrameStatus::unchanged);
    EXPECT_EQ(stats.steps, params.steps);
    EXPECT_EQ(stats.after.total, stats.before.total);
  }
  // reduced: one small step on a deep sphere contact; repaired: the full budget on the same contact
  {
    const Skeleton skel = hinge_skeleton(0.3f, 0.8f);
    Params one = params;
    one.steps = 1;
    auto pose = cast_pose<float>(hinge_pose(0.3));
    const FrameStats reduced = repair_seed(skel, one, pose.data());
    EXPECT_EQ(reduced.status, FrameStatus::reduced);
    EXPECT_LT(reduced.after.total, reduced.before.total);
    EXPECT_GT(reduced.after.penetration, params.tolerance);
    auto full = cast_pose<float>(hinge_pose(0.3));
    const FrameStats repaired = repair_seed(skel, params, full.data());
    EXPECT_EQ(repaired.status, FrameStatus::repaired);
    EXPECT_LE(repaired.after.penetration, params.tolerance);
  }
}

TEST(ScalarClassify, FollowsDesignRules) {
  const float tol = 1e-4f;
  EnergyParts zero;
  EnergyParts deep{0.01f, 0.0f, 0.01f, 0.1f};
  EnergyParts shallow{1e-9f, 0.0f, 1e-9f, 3e-5f};
  EnergyParts at_tol{1e-8f, 0.0f, 1e-8f, tol};
  EnergyParts less{0.001f, 0.0f, 0.001f, 0.03f};
  EXPECT_EQ(classify(zero, zero, tol), FrameStatus::clean);
  EXPECT_EQ(classify(zero, deep, tol), FrameStatus::clean);  // before decides clean
  EXPECT_EQ(classify(deep, zero, tol), FrameStatus::repaired);
  EXPECT_EQ(classify(deep, shallow, tol), FrameStatus::repaired);
  EXPECT_EQ(classify(deep, at_tol, tol), FrameStatus::repaired);  // at the tolerance counts
  EXPECT_EQ(classify(deep, less, tol), FrameStatus::reduced);
  EXPECT_EQ(classify(deep, deep, tol), FrameStatus::unchanged);
  EXPECT_EQ(classify(less, deep, tol), FrameStatus::unchanged);
  // a within-tolerance frame is repaired even if E did not fall
  EXPECT_EQ(classify(shallow, shallow, tol), FrameStatus::repaired);
}

}  // namespace
}  // namespace declash::engine::scalar
