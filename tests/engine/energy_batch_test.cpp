#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "engine/segment_distance.hpp"
#include "tests/engine/batch_fixtures.hpp"
#include "tests/reference/hinge_robot.hpp"

namespace declash::engine {
namespace {

using fixtures::KernelHarness;
using fixtures::Quat;
using fixtures::Vec3;
using scalar::Vec4;

void expect_energy_matches(const Skeleton& skel, unsigned seed) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const Params params;
  const int frames = 120;
  const auto poses = fixtures::mixed_frames(skel, params, rng, frames);
  KernelHarness h(skel, params, frames);
  std::vector<std::int64_t> hits(static_cast<std::size_t>(skel.num_pairs()), 0);
  h.gather(fixtures::to_wxyz(poses), frames);
  h.fk();
  h.energy(hits.data());

  // Tolerances from float rounding: a distance of the float FK is off by at most delta
  // (fixtures::fk_distance_rounding), so each penetration is; sqrt(E) is the Euclidean norm of the vector
  // of penetrations (times sqrt(lambda) = 1 for capsules), so it is off by at most sqrt(P) delta for P
  // pairs that may penetrate. A pair penetrating even with every radius shrunk by delta penetrates in
  // float too; one that penetrates only with radii grown by delta is a tie and may go either way.
  const double delta = fixtures::fk_distance_rounding(skel);
  Skeleton shrunk = skel, grown = skel;
  for (float& r : shrunk.joint_radius) r = static_cast<float>(double(r) - delta);
  for (float& r : grown.joint_radius) r = static_cast<float>(double(r) + delta);
  for (float& r : shrunk.bone_radius) r = static_cast<float>(double(r) - delta);
  for (float& r : grown.bone_radius) r = static_cast<float>(double(r) + delta);
  int colliding = 0;
  std::vector<std::int64_t> sure_hits(hits.size(), 0), maybe_hits(hits.size(), 0);
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    std::vector<Quat<double>> q = fixtures::cast_pose<double>(poses[f]);
    std::vector<Vec3<double>> x(q.size());
    std::vector<Quat<double>> rot(q.size());
    scalar::forward_kinematics<double>(skel, q.data(), Vec3<double>::Zero(), x.data(), rot.data());
    std::vector<std::uint8_t> penetrating;
    const scalar::Energy<double> sure = scalar::energy<double>(shrunk, params, x.data(), &penetrating);
    for (std::size_t k = 0; k < hits.size(); ++k) sure_hits[k] += penetrating[k];
    const scalar::Energy<double> maybe = scalar::energy<double>(grown, params, x.data(), &penetrating);
    for (std::size_t k = 0; k < hits.size(); ++k) maybe_hits[k] += penetrating[k];
    const double candidates = double(std::count(penetrating.begin(), penetrating.end(), 1));
    const scalar::Energy<double> ref = scalar::energy<double>(skel, params, x.data());
    const double total = h.state().energy_total[f];
    const double pen = h.state().penetration[f];
    const double norm_tol = std::sqrt(candidates) * delta;
    EXPECT_NEAR(std::sqrt(total), std::sqrt(ref.total), norm_tol) << "frame " << f;
    EXPECT_NEAR(std::sqrt(double(h.state().energy_sphere[f])), std::sqrt(ref.sphere), norm_tol) << "frame " << f;
    EXPECT_NEAR(std::sqrt(double(h.state().energy_capsule[f])), std::sqrt(ref.capsule), norm_tol) << "frame " << f;
    EXPECT_NEAR(pen, ref.penetration, delta) << "frame " << f;
    // same classification unless the frame is a tie
    if (sure.total > 0.0) {
      EXPECT_GT(total, 0.0) << "frame " << f;
    }
    if (maybe.total == 0.0) {
      EXPECT_EQ(total, 0.0) << "frame " << f;
    }
    colliding += ref.total > 0.0 ? 1 : 0;
  }
  // representative: both clean and colliding frames
  EXPECT_GT(colliding, frames / 4);
  EXPECT_LT(colliding, frames);
  // pair hit counts: every sure pair-frame, and no more than the ties
  for (std::size_t k = 0; k < hits.size(); ++k) {
    EXPECT_GE(hits[k], sure_hits[k]) << pair_name(skel, int(k));
    EXPECT_LE(hits[k], maybe_hits[k]) << pair_name(skel, int(k));
  }
}

TEST(EnergyBatch, BatchedEnergyMatchesScalarReference) {
  expect_energy_matches(fixtures::smpl24(), 201);
  expect_energy_matches(fixtures::robot(), 202);
}

TEST(EnergyBatch, CapsuleDistanceMatchesSegmentDistanceOnDegenerateBones) {
  // two-bone bodies whose single capsule pair is parallel, collinear, crossing, touching or zero-length;
  // the batched lane must give the scalar segment distance of engine/segment_distance.hpp
  struct Case {
    const char* name;
    Eigen::Vector3f a1, b1, a2, b2;
  };
  const Case cases[] = {
      {"parallel", {0, 0, 0}, {1, 0, 0}, {0.2f, 0.05f, 0}, {1.2f, 0.05f, 0}},
      {"collinear", {0, 0, 0}, {1, 0, 0}, {1.03f, 0, 0}, {2, 0, 0}},
      {"crossing", {0, 0, 0}, {1, 0, 0}, {0.5f, -0.5f, 0.01f}, {0.5f, 0.5f, 0.01f}},
      {"zero length", {0.3f, 0.02f, 0}, {0.3f, 0.02f, 0}, {0, 0, 0}, {1, 0, 0}},
      {"both zero", {0, 0, 0}, {0, 0, 0}, {0.01f, 0.01f, 0}, {0.01f, 0.01f, 0}},
      {"skew", {0, 0, 0}, {1, 0.1f, 0}, {0.4f, 1, 0.04f}, {0.5f, -1, 0.03f}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    // root -> A1 -> B1 and root -> A2 -> B2 with far-away, fixed offsets; root at origin, bones A and B
    SkeletonSpec spec;
    spec.joint_name = {"root", "a1", "b1", "a2", "b2", "far1", "far2"};
    spec.joint_parent = {-1, 0, 1, 0, 3, 2, 4};
    const Eigen::Vector3f o[] = {{0, 0, 0}, c.a1, c.b1 - c.a1, c.a2, c.b2 - c.a2, {0, 0, 5}, {0, 0, -5}};
    for (const auto& v : o) spec.joint_offset.insert(spec.joint_offset.end(), {v.x(), v.y(), v.z()});
    spec.joint_radius = {0.0f, 0.05f, 0.05f, 0.05f, 0.05f, 0.0f, 0.0f};
    const Skeleton skel = build_skeleton(spec, Params{});
    // bones 2 = [a1, b1] and 4 = [a2, b2] carry radii r(a1) = r(a2) = 0.05
    int k = -1;
    for (std::size_t i = 0; i < skel.capsule_pairs.size(); ++i)
      if (skel.capsule_pairs[i].m == 2 && skel.capsule_pairs[i].n == 4) k = static_cast<int>(i);
    ASSERT_GE(k, 0);
    std::vector<Quat<float>> identity(7, Quat<float>::Identity());
    KernelHarness h(skel, Params{}, 1);
    h.gather(fixtures::to_wxyz({identity}), 1);
    h.fk();
    h.energy();
    // every capsule pair of this body against the scalar float path (engine/segment_distance.hpp)
    std::vector<Vec3<float>> x(7);
    std::vector<Quat<float>> rot(7);
    scalar::forward_kinematics<float>(skel, identity.data(), Vec3<float>::Zero(), x.data(), rot.data());
    const scalar::Energy<float> ref = scalar::energy<float>(skel, Params{}, x.data());
    EXPECT_NEAR(h.state().energy_capsule[0], ref.capsule, 1e-6f * ref.capsule + 1e-9f);
    EXPECT_NEAR(h.state().penetration[0], ref.penetration, 1e-6f);
    // and the degenerate pair itself penetrates as its scalar distance says
    const auto closest = closest_segment_segment<float>(c.a1, c.b1, c.a2, c.b2);
    ASSERT_LT(closest.distance, 0.1f);
    std::vector<std::int64_t> hits(static_cast<std::size_t>(skel.num_pairs()), 0);
    h.energy(hits.data());
    EXPECT_EQ(hits[skel.sphere_pairs.size() + static_cast<std::size_t>(k)], 1);
  }
}

// gradients of every lane against the scalar reference's analytic gradient in double
void expect_gradient_matches(const Skeleton& skel, unsigned seed) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const Params params;
  const int frames = 64;
  const auto poses = fixtures::mixed_frames(skel, params, rng, frames);
  KernelHarness h(skel, params, frames);
  h.gather(fixtures::to_wxyz(poses), frames);
  h.fk();
  h.energy_gradient();
  int nonzero = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    const std::vector<Quat<double>> q = fixtures::cast_pose<double>(poses[f]);
    std::vector<Vec4<double>> g(q.size());
    scalar::energy_and_gradient<double>(skel, params, q.data(), g.data());
    double scale = 0.0;
    for (const auto& gj : g) scale = std::max(scale, gj.norm());
    nonzero += scale > 0.0 ? 1 : 0;
    for (int j = 0; j < skel.num_joints; ++j) {
      const Vec4<double> batched(h.gradient(j, 0, f), h.gradient(j, 1, f), h.gradient(j, 2, f), h.gradient(j, 3, f));
      // float forces of O(pen) summed over a few dozen pairs: relative 1e-3 of the largest entry
      EXPECT_LE((batched - g[static_cast<std::size_t>(j)]).norm(), 1e-3 * scale + 1e-7)
          << "frame " << f << " joint " << j << " ref " << g[static_cast<std::size_t>(j)].transpose() << " got "
          << batched.transpose();
    }
  }
  EXPECT_GT(nonzero, frames / 4);
}

TEST(EnergyBatch, BatchedGradientMatchesScalarReference) {
  expect_gradient_matches(fixtures::smpl24(), 301);
  expect_gradient_matches(fixtures::robot(), 302);
  // joint-space gradients of a hinge-jointed robot: both keep the part each hinge can follow
  std::mt19937 rng(304);
  expect_gradient_matches(build_skeleton(fixtures::hinge_robot(rng, 2.0f), Params{}), 304);
}

// capsule radii of their own (not the parent's sphere) reach every kernel as the reference sees them
TEST(EnergyBatch, OwnCapsuleRadiiMatchScalarReference) {
  expect_energy_matches(fixtures::smpl24_own_capsules(203), 203);
  expect_gradient_matches(fixtures::smpl24_own_capsules(303), 303);
}

TEST(EnergyBatch, BatchedGradientMatchesCentralDifferencesInFloat) {
  // lane 2i holds normalize(q + h v) and lane 2i+1 normalize(q - h v) for one joint and one tangent v;
  // (E+ - E-) / 2h from the batched float energy must match g . v from the batched float gradient
  const Skeleton skel = fixtures::smpl24();
  const Params params;
  const unsigned seed = 401;
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const int probes = 48;
  const double step = 5e-4;
  std::vector<std::vector<Quat<float>>> base, shifted;
  std::vector<int> joint;
  std::vector<Vec4<double>> direction;
  std::uniform_int_distribution<int> pick(1, skel.num_joints - 1);
  while (static_cast<int>(base.size()) < probes) {
    auto pose = fixtures::colliding_pose<float>(skel, params, rng, 0.35, 4);
    // probe the joint that moves E most (by the double reference), or a random one every other time
    const std::vector<Quat<double>> qd = fixtures::cast_pose<double>(pose);
    std::vector<Vec4<double>> gd(qd.size());
    scalar::energy_and_gradient<double>(skel, params, qd.data(), gd.data());
    int j = pick(rng);
    if (base.size() % 2 == 0)
      for (int k = 1; k < skel.num_joints; ++k)
        if (gd[static_cast<std::size_t>(k)].norm() > gd[static_cast<std::size_t>(j)].norm()) j = k;
    const auto jj = static_cast<std::size_t>(j);
    const Vec4<double> q(pose[jj].w(), pose[jj].x(), pose[jj].y(), pose[jj].z());
    Vec4<double> v = Vec4<double>::Random();
    v -= v.dot(q) * q;
    v.normalize();
    for (double sign : {1.0, -1.0}) {
      auto p = pose;
      const Vec4<double> moved = (q + sign * step * v).normalized();
      p[jj] = Quat<float>(float(moved[0]), float(moved[1]), float(moved[2]), float(moved[3]));
      shifted.push_back(p);
    }
    base.push_back(pose);
    joint.push_back(j);
    direction.push_back(v);
  }
  KernelHarness at(skel, params, probes);
  at.gather(fixtures::to_wxyz(base), probes);
  at.fk();
  at.energy_gradient();
  KernelHarness around(skel, params, 2 * probes);
  around.gather(fixtures::to_wxyz(shifted), 2 * probes);
  around.fk();
  around.energy();
  int checked = 0;
  for (std::size_t i = 0; i < static_cast<std::size_t>(probes); ++i) {
    const double fd = (double(around.state().energy_total[2 * i]) - double(around.state().energy_total[2 * i + 1])) /
                      (2.0 * step);
    Vec4<double> g;
    for (int c = 0; c < 4; ++c) g[c] = at.gradient(joint[i], c, i);
    const double analytic = g.dot(direction[i]);
    // float energies (~1e-3 m^2, rounding ~1e-10) over 2h = 1e-3, plus O(h^2) curvature
    EXPECT_NEAR(fd, analytic, 0.05 * std::abs(analytic) + 2e-5) << "probe " << i << " joint " << joint[i];
    checked += std::abs(analytic) > 1e-4 ? 1 : 0;
  }
  EXPECT_GT(checked, probes / 3);
}

TEST(EnergyBatch, GradientOfTheRootIsZeroAndOthersAreTangent) {
  const Skeleton skel = fixtures::robot();
  std::mt19937 rng(501);
  SCOPED_TRACE("seed 501");
  const auto poses = fixtures::mixed_frames(skel, Params{}, rng, 16);
  KernelHarness h(skel, Params{}, 16);
  h.gather(fixtures::to_wxyz(poses), 16);
  h.fk();
  h.energy_gradient();
  for (std::size_t f = 0; f < 16; ++f) {
    for (int c = 0; c < 4; ++c) EXPECT_EQ(h.gradient(0, c, f), 0.0f);
    for (int j = 1; j < skel.num_joints; ++j) {
      double dot = 0.0, gn = 0.0;
      for (int c = 0; c < 4; ++c) {
        dot += double(h.gradient(j, c, f)) * double(h.quat(j, c, f));
        gn += double(h.gradient(j, c, f)) * double(h.gradient(j, c, f));
      }
      EXPECT_LE(std::abs(dot), 1e-6 * std::sqrt(gn) + 1e-12);
    }
  }
}

}  // namespace
}  // namespace declash::engine
