// Joint-space repair (engine/joint_dof.hpp, engine/joint_constraints_batch.cpp): a hinge's coordinates
// round-trip through its rotation; the batched gradient of a hinge joint is dE/dangle, checked against
// central differences of the double-precision reference energy; fixed joints get none; and a repair
// with either method leaves every hinge on its axis and within its range, fixed joints and the root
// bit for bit as they were.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "datasets/skeletons.hpp"
#include "engine/batch_engine.hpp"
#include "engine/joint_dof.hpp"
#include "engine/scalar_reference.hpp"
#include "engine/segment_distance.hpp"
#include "tests/engine/batch_fixtures.hpp"
#include "tests/reference/hinge_robot.hpp"

namespace declash::engine {
namespace {

using scalar::Quat;
using scalar::Vec4;

using fixtures::colliding_angles;
using fixtures::hinge_robot;
using fixtures::pose_of;
using fixtures::to_float;

TEST(JointDof, HingeAngleComesBackFromItsRotationNearTheHint) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-9.0, 9.0);
  for (int k = 0; k < 200; ++k) {
    JointDof d;
    d.type = DofType::hinge;
    const auto axis = fixtures::random_axis<double>(rng);
    d.axis = {float(axis.x()), float(axis.y()), float(axis.z())};
    const auto f = fixtures::random_unit_quat<double>(rng);
    d.frame = {float(f.w()), float(f.x()), float(f.y()), float(f.z())};
    const double theta = angle(rng);
    const std::array<double, 4> q = joint_local_rotation(d, &theta);
    const float local[4] = {float(q[0]), float(q[1]), float(q[2]), float(q[3])};
    double back = 0.0;
    const double hint = theta + 0.5;  // within pi of the truth: the same turn comes back
    joint_coordinates(d, local, &hint, &back);
    EXPECT_NEAR(back, theta, 1e-5) << "k " << k;
  }
}

TEST(JointSpace, HingeGradientMatchesCentralDifferencesInDouble) {
  std::mt19937 rng(21);
  const float limit = 2.0f;
  const SkeletonSpec spec = hinge_robot(rng, limit);
  const Skeleton skel = build_skeleton(spec, Params{});
  const int frames = 32;
  std::vector<std::vector<double>> angles;
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < frames; ++f) {
    angles.push_back(colliding_angles(spec, skel, rng, limit));
    poses.push_back(to_float(pose_of(spec, angles.back())));
  }
  fixtures::KernelHarness h(skel, Params{}, frames);
  h.gather(fixtures::to_wxyz(poses), frames);
  h.fk();
  h.energy_gradient();
  int compared = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    double scale = 0.0;
    std::vector<double> fd(spec.joint_parent.size(), 0.0);
    for (std::size_t j = 1; j < fd.size(); ++j) {
      if (spec.joint_dof[j].type != DofType::hinge) continue;
      const double step = 1e-6;
      std::vector<double> plus = angles[f], minus = angles[f];
      plus[j] += step;
      minus[j] -= step;
      fd[j] = (fixtures::pose_energy(skel, Params{}, pose_of(spec, plus)).total -
               fixtures::pose_energy(skel, Params{}, pose_of(spec, minus)).total) / (2.0 * step);
      scale = std::max(scale, std::abs(fd[j]));
    }
    for (int j = 1; j < skel.num_joints; ++j) {
      const Vec4<double> g(h.gradient(j, 0, f), h.gradient(j, 1, f), h.gradient(j, 2, f), h.gradient(j, 3, f));
      const JointDof& d = spec.joint_dof[static_cast<std::size_t>(j)];
      if (d.type != DofType::hinge) {
        EXPECT_EQ(g.norm(), 0.0) << "fixed joint " << j << " frame " << f;
        continue;
      }
      // dq/dangle = q * (0, axis) / 2, a tangent of length 1/2
      const Quat<double> q(h.quat(j, 0, f), h.quat(j, 1, f), h.quat(j, 2, f), h.quat(j, 3, f));
      const Quat<double> t = q * Quat<double>(0.0, d.axis[0], d.axis[1], d.axis[2]);
      const Vec4<double> tangent(t.w(), t.x(), t.y(), t.z());
      const double along = 0.5 * g.dot(tangent);
      EXPECT_NEAR(along, fd[static_cast<std::size_t>(j)], 2e-3 * scale + 1e-7) << "joint " << j << " frame " << f;
      // and nothing off the hinge's circle
      EXPECT_LE((g - g.dot(tangent) * tangent).norm(), 1e-5 * (g.norm() + 1e-9) + 1e-9) << "joint " << j;
      ++compared;
    }
  }
  EXPECT_GT(compared, frames * 10);
}

// A batch engine's repair of AoS frames (wxyz) in place with params; their stats
std::vector<FrameStats> repair_in_place(const Skeleton& skel, const Params& params, std::vector<float>& frames) {
  std::vector<FrameStats> stats(frames.size() / (4 * static_cast<std::size_t>(skel.num_joints)));
  BatchEngine engine(params, skel.num_joints, 32);
  std::vector<std::int64_t> before(static_cast<std::size_t>(skel.num_pairs()), 0), after(before);
  engine.repair(skel, frames, stats, before, after);
  return stats;
}

void expect_repair_stays_in_joint_space(Method method) {
  std::mt19937 rng(31 + static_cast<unsigned>(method));
  const float limit = 1.2f;
  const SkeletonSpec spec = hinge_robot(rng, limit);
  Params params;
  params.method = method;
  const Skeleton skel = build_skeleton(spec, params);
  const int frames = 48;
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < frames; ++f) poses.push_back(to_float(pose_of(spec, colliding_angles(spec, skel, rng, limit))));
  const std::vector<float> input = fixtures::to_wxyz(poses);
  std::vector<float> output = input;
  const std::vector<FrameStats> stats = repair_in_place(skel, params, output);
  int repaired = 0, lowered = 0;
  const std::size_t joints = spec.joint_parent.size();
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    repaired += stats[f].status == FrameStatus::repaired ? 1 : 0;
    lowered += stats[f].after.total < stats[f].before.total ? 1 : 0;
    for (std::size_t j = 0; j < joints; ++j) {
      const float* q = &output[(f * joints + j) * 4];
      const float* q0 = &input[(f * joints + j) * 4];
      const JointDof& d = spec.joint_dof[j];
      if (d.type != DofType::hinge) {
        EXPECT_EQ(std::memcmp(q, q0, 4 * sizeof(float)), 0) << "joint " << j << " frame " << f << " moved";
        continue;
      }
      double angle = 0.0;
      joint_coordinates(d, q, nullptr, &angle);
      EXPECT_GE(angle, double(d.lower) - 1e-5) << "joint " << j << " frame " << f;
      EXPECT_LE(angle, double(d.upper) + 1e-5) << "joint " << j << " frame " << f;
      // on the hinge: the rotation of that angle, to float rounding
      const std::array<double, 4> back = joint_local_rotation(d, &angle);
      double diff = 0.0;
      for (int c = 0; c < 4; ++c) diff = std::max(diff, std::abs(back[static_cast<std::size_t>(c)] - double(q[c])));
      EXPECT_LE(diff, 2e-6) << "joint " << j << " frame " << f;
    }
  }
  // the seed's fixed step is slow on a robot's small energies: it lowers them; separate clears them
  if (method == Method::separate) {
    EXPECT_GT(repaired, frames / 2);
  }
  EXPECT_GT(lowered, frames / 2) << method_name(method);
}

// The batched seed repair of `poses` against the scalar reference's (double), a few large steps in, joint by
// joint (only the ball joints when balls_only); returns the largest move of a compared joint.
double expect_batched_seed_matches_scalar(const SkeletonSpec& spec, const std::vector<std::vector<Quat<float>>>& poses,
                                          bool balls_only) {
  Params params;
  params.steps = 6;
  params.step_size = 20.0f;  // the robot's energies are small: a step that moves the joints visibly
  const Skeleton skel = build_skeleton(spec, params);
  const int frames = static_cast<int>(poses.size());
  std::vector<float> output = fixtures::to_wxyz(poses);
  repair_in_place(skel, params, output);
  double largest_move = 0.0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    std::vector<Quat<float>> reference = poses[f];
    scalar::repair_seed(skel, params, reference.data());
    const auto batched = fixtures::from_wxyz(output, skel.num_joints, f);
    for (std::size_t j = 1; j < reference.size(); ++j) {
      if (balls_only && spec.joint_dof[j].type != DofType::ball) continue;
      largest_move = std::max(largest_move, (poses[f][j].coeffs() - batched[j].coeffs()).cast<double>().norm());
      const double sign = reference[j].coeffs().dot(batched[j].coeffs()) < 0.0f ? -1.0 : 1.0;
      EXPECT_LE((sign * reference[j].coeffs().cast<double>() - batched[j].coeffs().cast<double>()).norm(), 1e-3)
          << "frame " << f << " joint " << j;
    }
  }
  return largest_move;
}

// on the hinge robot
TEST(JointSpace, BatchedSeedRepairMatchesTheScalarReference) {
  std::mt19937 rng(41);
  const float limit = 1.5f;
  const SkeletonSpec spec = hinge_robot(rng, limit);
  const Skeleton skel = build_skeleton(spec, Params{});
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < 32; ++f) poses.push_back(to_float(pose_of(spec, colliding_angles(spec, skel, rng, limit))));
  EXPECT_GT(expect_batched_seed_matches_scalar(spec, poses, false), 1e-2);  // the comparison saw real steps
}

TEST(JointSpace, SeedRepairKeepsHingesOnTheirAxesWithinRange) { expect_repair_stays_in_joint_space(Method::seed); }

TEST(JointSpace, SeparateRepairKeepsHingesOnTheirAxesWithinRange) {
  expect_repair_stays_in_joint_space(Method::separate);
}

// ---- ball joints with a range: a cone of largest angle `upper` about the joint's frame ----------------

// the angle a ball joint's local rotation q turns from its frame (double)
double cone_angle(const JointDof& d, const float* q) {
  const Quat<double> frame(d.frame[0], d.frame[1], d.frame[2], d.frame[3]);
  const Quat<double> r = frame.conjugate() * Quat<double>(q[0], q[1], q[2], q[3]).normalized();
  return 2.0 * std::atan2(r.vec().norm(), std::abs(r.w()));
}

// The hinge robot with its shoulder and hip roll joints made ball joints with a cone of `cone` radians.
SkeletonSpec cone_robot(std::mt19937& rng, float limit, float cone) {
  SkeletonSpec spec = hinge_robot(rng, limit);
  for (std::size_t j = 1; j < spec.joint_dof.size(); ++j) {
    if (spec.joint_name[j].find("_roll") == std::string::npos) continue;
    spec.joint_dof[j].type = DofType::ball;
    spec.joint_dof[j].lower = 0.0f;
    spec.joint_dof[j].upper = cone;
  }
  return spec;
}

// a colliding pose of the cone robot: hinges within +-limit, balls turned between 0.7 and 1 of the cone
std::vector<Quat<float>> colliding_cone_pose(const SkeletonSpec& spec, const Skeleton& skel, std::mt19937& rng, float limit) {
  std::uniform_real_distribution<double> angle(-double(limit), double(limit)), share(0.7, 1.0);
  for (;;) {
    std::vector<Quat<double>> pose(spec.joint_parent.size(), Quat<double>::Identity());
    for (std::size_t j = 1; j < pose.size(); ++j) {
      const JointDof& d = spec.joint_dof[j];
      if (d.type == DofType::ball) {
        const Quat<double> turn = fixtures::random_rotation_by<double>(rng, share(rng) * double(d.upper));
        pose[j] = Quat<double>(d.frame[0], d.frame[1], d.frame[2], d.frame[3]) * turn;
      } else {
        const double a = angle(rng);
        const std::array<double, 4> q = joint_local_rotation(d, &a);
        pose[j] = Quat<double>(q[0], q[1], q[2], q[3]);
      }
    }
    if (fixtures::pose_energy(skel, Params{}, pose).total > 0.0) return to_float(pose);
  }
}

TEST(JointSpace, ConeProjectionClipsTheAngleAndKeepsTheAxis) {
  std::mt19937 rng(51);
  int clipped = 0, kept = 0;
  for (int k = 0; k < 2000; ++k) {
    JointDof d;
    d.type = DofType::ball;
    d.lower = 0.0f;
    d.upper = std::uniform_real_distribution<float>(0.05f, 3.0f)(rng);
    const auto f = fixtures::random_unit_quat<double>(rng);
    d.frame = {float(f.w()), float(f.x()), float(f.y()), float(f.z())};
    const std::int32_t motion[2] = {kMotionFree, joint_motion(d)};
    ASSERT_EQ(motion[1], kMotionCone);
    float constants[2 * kJointFloats] = {};
    joint_constants(d, constants + kJointFloats);
    const auto q = (f * fixtures::random_unit_quat<double>(rng)).cast<float>();
    float frame[8] = {1, 0, 0, 0, q.w(), q.x(), q.y(), q.z()};
    const float before[4] = {frame[4], frame[5], frame[6], frame[7]};
    project_frame_to_joints(2, motion, constants, frame);
    const double was = cone_angle(d, before), now = cone_angle(d, frame + 4);
    if (was <= double(d.upper) - 1e-4) {
      EXPECT_EQ(std::memcmp(before, frame + 4, sizeof before), 0) << "k " << k << ": a pose inside the cone moved";
      ++kept;
      continue;
    }
    if (was < double(d.upper) + 1e-4) continue;  // on the edge to rounding: either is right
    ++clipped;
    EXPECT_NEAR(now, double(d.upper), 2e-5) << "k " << k;
    // the same axis of turn, on the same side of the hemisphere
    const Quat<double> fr(d.frame[0], d.frame[1], d.frame[2], d.frame[3]);
    const Quat<double> r0 = fr.conjugate() * Quat<double>(before[0], before[1], before[2], before[3]);
    const Quat<double> r1 = fr.conjugate() * Quat<double>(frame[4], frame[5], frame[6], frame[7]);
    EXPECT_GT(r0.vec().normalized().dot(r1.vec().normalized()), 1.0 - 1e-5) << "k " << k;
    EXPECT_GE(r0.w() * r1.w(), 0.0) << "k " << k;
    EXPECT_NEAR(Quat<double>(frame[4], frame[5], frame[6], frame[7]).norm(), 1.0, 1e-6);
  }
  EXPECT_GT(clipped, 500);
  EXPECT_GT(kept, 300);
}

// Repairs of colliding poses whose balls start near their cones' edges: with the cones every written ball
// stays within its cone; with the same balls unlimited, the same repairs turn some of them past it (so the
// cones were binding, and the first half is not true by accident).
void expect_repair_keeps_balls_in_cones(Method method) {
  std::mt19937 rng(61 + static_cast<unsigned>(method));
  const float limit = 1.2f, cone = 0.3f;
  const SkeletonSpec spec = cone_robot(rng, limit, cone);
  Params params;
  params.method = method;
  const Skeleton skel = build_skeleton(spec, params);
  const int frames = 48;
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < frames; ++f) poses.push_back(colliding_cone_pose(spec, skel, rng, limit));
  const std::vector<float> input = fixtures::to_wxyz(poses);
  SkeletonSpec unlimited = spec;
  for (JointDof& d : unlimited.joint_dof)
    if (d.type == DofType::ball) d.lower = -std::numeric_limits<float>::infinity(), d.upper = std::numeric_limits<float>::infinity();
  double largest_limited = 0.0, largest_unlimited = 0.0;
  int repaired = 0;
  const SkeletonSpec* const specs[] = {&spec, &unlimited};
  for (const SkeletonSpec* s : specs) {
    double& largest = s == &spec ? largest_limited : largest_unlimited;
    const Skeleton k = build_skeleton(*s, params);
    std::vector<float> output = input;
    const std::vector<FrameStats> stats = repair_in_place(k, params, output);
    const std::size_t joints = spec.joint_parent.size();
    for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
      if (s == &spec) repaired += stats[f].status == FrameStatus::repaired ? 1 : 0;
      for (std::size_t j = 1; j < joints; ++j) {
        if (spec.joint_dof[j].type != DofType::ball) continue;
        const double a = cone_angle(spec.joint_dof[j], &output[(f * joints + j) * 4]);
        largest = std::max(largest, a);
        if (s == &spec) {
          EXPECT_LE(a, double(cone) + 1e-5) << method_name(method) << " joint " << j << " frame " << f;
        }
      }
    }
  }
  EXPECT_GT(largest_unlimited, double(cone) + 1e-3) << method_name(method) << ": the cones never bound";
  EXPECT_GT(largest_limited, double(cone) - 1e-3) << method_name(method) << ": no ball reached its cone's edge";
  if (method == Method::separate) {
    EXPECT_GT(repaired, frames / 2);
  }
}

TEST(JointSpace, SeedRepairKeepsBallJointsWithinTheirCones) { expect_repair_keeps_balls_in_cones(Method::seed); }
TEST(JointSpace, SeparateRepairKeepsBallJointsWithinTheirCones) { expect_repair_keeps_balls_in_cones(Method::separate); }

// on the cone robot (the double projection of the scalar reference against the kernels')
TEST(JointSpace, BatchedSeedRepairWithConesMatchesTheScalarReference) {
  std::mt19937 rng(71);
  const float limit = 1.5f;
  const SkeletonSpec spec = cone_robot(rng, limit, 0.3f);
  const Skeleton skel = build_skeleton(spec, Params{});
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < 32; ++f) poses.push_back(colliding_cone_pose(spec, skel, rng, limit));
  EXPECT_GT(expect_batched_seed_matches_scalar(spec, poses, true), 1e-2);  // the balls moved
}

// ---- slide joints: a position along an axis, carried on a hinge-like chart inside the engine ----------

TEST(SlideChart, PositionComesBackFromItsChartQuaternion) {
  std::mt19937 rng(81);
  std::uniform_real_distribution<double> position(-3.0, 3.0);
  for (int k = 0; k < 500; ++k) {
    JointDof d;
    d.type = DofType::slide;
    const auto axis = fixtures::random_axis<double>(rng);
    d.axis = {float(axis.x()), float(axis.y()), float(axis.z())};
    const auto f = fixtures::random_unit_quat<double>(rng);
    d.frame = {float(f.w()), float(f.x()), float(f.y()), float(f.z())};
    const double s = position(rng);
    const std::array<double, 4> q = slide_chart_rotation(d, s);
    const float slot[4] = {float(q[0]), float(q[1]), float(q[2]), float(q[3])};
    EXPECT_NEAR(slide_chart_position(d, slot), s, 1e-6 * (1.0 + s * s)) << "k " << k;
    // q and -q stand for the same position
    const float flipped[4] = {-slot[0], -slot[1], -slot[2], -slot[3]};
    EXPECT_EQ(slide_chart_position(d, flipped), slide_chart_position(d, slot));
  }
  JointDof d;
  d.type = DofType::slide;
  const std::array<double, 4> far = slide_chart_rotation(d, 1e6);
  const float slot[4] = {float(far[0]), float(far[1]), float(far[2]), float(far[3])};
  EXPECT_NEAR(slide_chart_position(d, slot), kSlideChartReach, 1e-3);  // clipped to the chart's reach
}

// The hinge robot with its elbows and torso made slide joints: the forearm telescopes along the elbow's x
// axis within [-0.1, 0.1] m, the torso rises along z within [-0.05, 0.08] m.
SkeletonSpec slide_robot(std::mt19937& rng, float limit) {
  SkeletonSpec spec = hinge_robot(rng, limit);
  for (std::size_t j = 1; j < spec.joint_dof.size(); ++j) {
    JointDof& d = spec.joint_dof[j];
    const std::string& name = spec.joint_name[j];
    if (fixtures::ends_with(name, "elbow")) {
      d.type = DofType::slide, d.axis = {1, 0, 0}, d.lower = -0.1f, d.upper = 0.1f;
    } else if (name == "torso") {
      d.type = DofType::slide, d.axis = {0, 0, 1}, d.lower = -0.05f, d.upper = 0.08f;
    }
  }
  return spec;
}

// the engine's pose of joint coordinates (one per joint: hinge angles, slide positions on their charts)
std::vector<Quat<double>> chart_pose_of(const SkeletonSpec& spec, const std::vector<double>& coordinate) {
  std::vector<Quat<double>> pose = pose_of(spec, coordinate);
  for (std::size_t j = 1; j < pose.size(); ++j) {
    if (spec.joint_dof[j].type != DofType::slide) continue;
    const std::array<double, 4> q = slide_chart_rotation(spec.joint_dof[j], coordinate[j]);
    pose[j] = Quat<double>(q[0], q[1], q[2], q[3]);
  }
  return pose;
}

// random in-range coordinates until the pose collides
std::vector<double> colliding_slide_coordinates(const SkeletonSpec& spec, const Skeleton& skel, std::mt19937& rng,
                                                float limit) {
  std::uniform_real_distribution<double> angle(-double(limit), double(limit)), share(0.0, 1.0);
  for (;;) {
    std::vector<double> a(spec.joint_parent.size(), 0.0);
    for (std::size_t j = 1; j < a.size(); ++j) {
      const JointDof& d = spec.joint_dof[j];
      a[j] = d.type == DofType::slide ? double(d.lower) + share(rng) * double(d.upper - d.lower) : angle(rng);
    }
    if (fixtures::pose_energy(skel, Params{}, chart_pose_of(spec, a)).total > 0.0) return a;
  }
}

// FK written out independently of the engine: x_j = x_p + R_p (t_j + s F axis) and R_j = R_p F for a slide
std::vector<Eigen::Vector3d> slide_fk(const SkeletonSpec& spec, const std::vector<double>& coordinate) {
  const std::size_t J = spec.joint_parent.size();
  std::vector<Eigen::Vector3d> x(J, Eigen::Vector3d::Zero());
  std::vector<Quat<double>> r(J, Quat<double>::Identity());
  for (std::size_t j = 1; j < J; ++j) {
    const std::size_t p = static_cast<std::size_t>(spec.joint_parent[j]);
    const JointDof& d = spec.joint_dof[j];
    Eigen::Vector3d t(spec.joint_offset[3 * j], spec.joint_offset[3 * j + 1], spec.joint_offset[3 * j + 2]);
    const Quat<double> frame = Quat<double>(d.frame[0], d.frame[1], d.frame[2], d.frame[3]).normalized();
    if (d.type == DofType::slide) t += coordinate[j] * (frame * Eigen::Vector3d(d.axis[0], d.axis[1], d.axis[2]));
    const std::array<double, 4> local = joint_local_rotation(d, &coordinate[j]);
    x[j] = x[p] + r[p] * t;
    r[j] = r[p] * Quat<double>(local[0], local[1], local[2], local[3]).normalized();
  }
  return x;
}

// colliding frames of the slide robot: their coordinates and the engine's poses of them
struct SlideFrames {
  SkeletonSpec spec;
  Skeleton skel;
  std::vector<std::vector<double>> coords;
  std::vector<std::vector<Quat<float>>> poses;
};
SlideFrames slide_frames(unsigned seed, int frames) {
  std::mt19937 rng(seed);
  const float limit = 1.2f;
  SlideFrames out{slide_robot(rng, limit), {}, {}, {}};
  out.skel = build_skeleton(out.spec, Params{});
  for (int f = 0; f < frames; ++f) {
    out.coords.push_back(colliding_slide_coordinates(out.spec, out.skel, rng, limit));
    out.poses.push_back(to_float(chart_pose_of(out.spec, out.coords.back())));
  }
  return out;
}

TEST(JointSpace, SlideForwardKinematicsMovesTheChildAlongTheAxis) {
  const int frames = 24;
  const SlideFrames sf = slide_frames(83, frames);
  const SkeletonSpec& spec = sf.spec;
  const Skeleton& skel = sf.skel;
  const std::vector<std::vector<double>>& coords = sf.coords;
  fixtures::KernelHarness h(skel, Params{}, frames);
  h.gather(fixtures::to_wxyz(sf.poses), frames);
  h.fk();
  double largest_slide = 0.0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    const std::vector<Eigen::Vector3d> truth = slide_fk(spec, coords[f]);
    const std::vector<Quat<double>> pose = chart_pose_of(spec, coords[f]);
    std::vector<scalar::Vec3<double>> x(pose.size());
    std::vector<Quat<double>> world(pose.size());
    scalar::forward_kinematics<double>(skel, pose.data(), scalar::Vec3<double>::Zero(), x.data(), world.data());
    for (std::size_t j = 0; j < truth.size(); ++j) {
      EXPECT_LE((x[j] - truth[j]).norm(), 1e-9) << "reference, joint " << j << " frame " << f;
      const Eigen::Vector3d batched(h.position(int(j), 0, f), h.position(int(j), 1, f), h.position(int(j), 2, f));
      EXPECT_LE((batched - truth[j]).norm(), 2e-6) << "batched, joint " << j << " frame " << f;
      if (spec.joint_dof[j].type == DofType::slide) largest_slide = std::max(largest_slide, std::abs(coords[f][j]));
    }
  }
  EXPECT_GT(largest_slide, 0.05);  // the slides were well away from their rest
}

// false when some penetrating pair's centres (or centre lines) are within 1 mm: the push direction
// (c1 - c2) / |c1 - c2| is then ill-conditioned, and float and double gradients part by more than rounding
bool contacts_well_conditioned(const Skeleton& skel, const std::vector<Quat<double>>& pose) {
  std::vector<scalar::Vec3<double>> x(pose.size());
  std::vector<Quat<double>> world(pose.size());
  scalar::forward_kinematics<double>(skel, pose.data(), scalar::Vec3<double>::Zero(), x.data(), world.data());
  std::vector<std::uint8_t> hit;
  scalar::energy<double>(skel, Params{}, x.data(), &hit);
  const std::size_t spheres = skel.sphere_pairs.size();
  for (std::size_t k = 0; k < hit.size(); ++k) {
    if (!hit[k]) continue;
    double centres = 0.0;
    if (k < spheres) {
      centres = (x[skel.sphere_pairs[k].i] - x[skel.sphere_pairs[k].j]).norm();
    } else {
      const BonePair& b = skel.capsule_pairs[k - spheres];
      centres = closest_segment_segment<double>(x[skel.joint_parent[b.m]], x[b.m], x[skel.joint_parent[b.n]], x[b.n]).distance;
    }
    if (centres < 1e-3) return false;
  }
  return true;
}

TEST(JointSpace, SlideGradientMatchesCentralDifferencesInDouble) {
  const int frames = 48;
  const SlideFrames sf = slide_frames(85, frames);
  const SkeletonSpec& spec = sf.spec;
  const Skeleton& skel = sf.skel;
  const std::vector<std::vector<double>>& coords = sf.coords;
  fixtures::KernelHarness h(skel, Params{}, frames);
  h.gather(fixtures::to_wxyz(sf.poses), frames);
  h.fk();
  h.energy_gradient();
  int compared = 0, pulled = 0, conditioned = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    if (!contacts_well_conditioned(skel, chart_pose_of(spec, coords[f]))) continue;
    ++conditioned;
    for (int j = 1; j < skel.num_joints; ++j) {
      const JointDof& d = spec.joint_dof[static_cast<std::size_t>(j)];
      if (d.type != DofType::slide) continue;
      const double step = 1e-6;
      std::vector<double> plus = coords[f], minus = coords[f];
      plus[static_cast<std::size_t>(j)] += step;
      minus[static_cast<std::size_t>(j)] -= step;
      const double fd = (fixtures::pose_energy(skel, Params{}, chart_pose_of(spec, plus)).total -
                         fixtures::pose_energy(skel, Params{}, chart_pose_of(spec, minus)).total) / (2.0 * step);
      // the chart's unit tangent t = c A - s F moves the position L / c^2 per unit
      const Vec4<double> g(h.gradient(j, 0, f), h.gradient(j, 1, f), h.gradient(j, 2, f), h.gradient(j, 3, f));
      const Quat<double> frame(d.frame[0], d.frame[1], d.frame[2], d.frame[3]);
      const Quat<double> along = frame * Quat<double>(0.0, d.axis[0], d.axis[1], d.axis[2]);
      const Vec4<double> F(frame.w(), frame.x(), frame.y(), frame.z()), A(along.w(), along.x(), along.y(), along.z());
      const Vec4<double> q(h.quat(j, 0, f), h.quat(j, 1, f), h.quat(j, 2, f), h.quat(j, 3, f));
      const double c = F.dot(q) / q.norm(), s = A.dot(q) / q.norm();
      const Vec4<double> t = c * A - s * F;
      const double batched = g.dot(t) * c * c / kSlideChartLength;
      EXPECT_NEAR(batched, fd, 2e-3 * std::abs(fd) + 1e-6) << "joint " << j << " frame " << f;
      EXPECT_LE((g - g.dot(t) * t).norm(), 1e-5 * (g.norm() + 1e-9) + 1e-9) << "off the chart, joint " << j;
      // the double reference's gradient is the same
      std::vector<Quat<double>> pose = chart_pose_of(spec, coords[f]);
      std::vector<Vec4<double>> reference(pose.size());
      scalar::energy_and_gradient<double>(skel, Params{}, pose.data(), reference.data());
      EXPECT_NEAR(reference[static_cast<std::size_t>(j)].dot(t) * c * c / kSlideChartLength, fd, 1e-6 * std::abs(fd) + 1e-9);
      ++compared;
      pulled += std::abs(fd) > 1e-4 ? 1 : 0;
    }
  }
  EXPECT_GT(conditioned, frames * 3 / 4);
  EXPECT_EQ(compared, conditioned * 3);
  EXPECT_GT(pulled, frames / 4);  // many slides were on a penetrating subtree
}

void expect_repair_keeps_slides_in_range(Method method) {
  std::mt19937 rng(87 + static_cast<unsigned>(method));
  const float limit = 1.2f;
  const SkeletonSpec spec = slide_robot(rng, limit);
  Params params;
  params.method = method;
  const Skeleton skel = build_skeleton(spec, params);
  const int frames = 48;
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < frames; ++f) poses.push_back(to_float(chart_pose_of(spec, colliding_slide_coordinates(spec, skel, rng, limit))));
  const std::vector<float> input = fixtures::to_wxyz(poses);
  std::vector<float> output = input;
  const std::vector<FrameStats> stats = repair_in_place(skel, params, output);
  const std::size_t joints = spec.joint_parent.size();
  double largest_move = 0.0;
  int lowered = 0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(frames); ++f) {
    lowered += stats[f].after.total < stats[f].before.total ? 1 : 0;
    for (std::size_t j = 1; j < joints; ++j) {
      const JointDof& d = spec.joint_dof[j];
      if (d.type != DofType::slide) continue;
      const float* q = &output[(f * joints + j) * 4];
      const double now = slide_chart_position(d, q), was = slide_chart_position(d, &input[(f * joints + j) * 4]);
      EXPECT_GE(now, double(d.lower) - 1e-6) << "joint " << j << " frame " << f;
      EXPECT_LE(now, double(d.upper) + 1e-6) << "joint " << j << " frame " << f;
      // on the chart: the quaternion of that position, to float rounding
      const std::array<double, 4> back = slide_chart_rotation(d, now);
      const double sign = back[0] * double(q[0]) + back[1] * double(q[1]) + back[2] * double(q[2]) + back[3] * double(q[3]) < 0 ? -1.0 : 1.0;
      for (std::size_t c = 0; c < 4; ++c) EXPECT_NEAR(sign * back[c], double(q[c]), 2e-6) << "joint " << j << " frame " << f;
      largest_move = std::max(largest_move, std::abs(now - was));
    }
    EXPECT_EQ(std::memcmp(&output[f * joints * 4], &input[f * joints * 4], 4 * sizeof(float)), 0) << "the root moved";
  }
  EXPECT_GT(largest_move, 1e-3) << "no slide took part in the repair";
  EXPECT_GT(lowered, frames / 2) << method_name(method);
}

TEST(JointSpace, SeedRepairMovesSlidesWithinTheirRanges) { expect_repair_keeps_slides_in_range(Method::seed); }
TEST(JointSpace, SeparateRepairMovesSlidesWithinTheirRanges) { expect_repair_keeps_slides_in_range(Method::separate); }

TEST(JointSpace, BatchedSeedRepairWithSlidesMatchesTheScalarReference) {
  std::mt19937 rng(89);
  const float limit = 1.5f;
  const SkeletonSpec spec = slide_robot(rng, limit);
  const Skeleton skel = build_skeleton(spec, Params{});
  std::vector<std::vector<Quat<float>>> poses;
  for (int f = 0; f < 32; ++f) poses.push_back(to_float(chart_pose_of(spec, colliding_slide_coordinates(spec, skel, rng, limit))));
  EXPECT_GT(expect_batched_seed_matches_scalar(spec, poses, false), 1e-2);
}

}  // namespace
}  // namespace declash::engine
