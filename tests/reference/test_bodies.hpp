#pragma once
// Shared fixtures for engine tests: skeletons built from readable numbers, seeded random poses
// (uniform, plausible, forced to collide) and conversions between Quat<T> arrays and the flat AoS
// [frame][joint][4] (w, x, y, z) float layout of engine/batch_engine.hpp.
//
// Randomness comes only from a caller-owned std::mt19937, so a test that prints its seed can be replayed.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstddef>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "datasets/skeletons.hpp"
#include "engine/params.hpp"
#include "engine/scalar_reference.hpp"
#include "engine/skeleton.hpp"

namespace declash::fixtures {

using engine::scalar::Quat;
using engine::scalar::Vec3;

inline constexpr double kPi = 3.14159265358979323846;

// ---- skeletons -----------------------------------------------------------------------------------

// A serial chain: joint j's parent is j - 1, offsets[j] its rest local translation (offsets[0] is the
// rest root offset), radii explicit (empty: rho rule).
inline engine::SkeletonSpec chain_spec(const std::vector<Eigen::Vector3f>& offsets,
                                       const std::vector<float>& radii = {}) {
  engine::SkeletonSpec spec;
  for (std::size_t j = 0; j < offsets.size(); ++j) {
    std::string name = std::to_string(j);
    spec.joint_name.push_back(name.insert(0, 1, 'j'));
    spec.joint_parent.push_back(static_cast<std::int32_t>(j) - 1);
    spec.joint_offset.insert(spec.joint_offset.end(), {offsets[j].x(), offsets[j].y(), offsets[j].z()});
  }
  spec.joint_radius = radii;
  return spec;
}

// A small branching body (Z up, meters, rho rule): pelvis, spine, head, two 3-joint arms, two 2-joint legs.
// Big enough for every pair kind, small enough to reason about.
inline engine::SkeletonSpec small_body_spec() {
  engine::SkeletonSpec spec;
  struct Joint {
    const char* name;
    int parent;
    float x, y, z;
  };
  const Joint joints[] = {
      {"pelvis", -1, 0.0f, 0.0f, 1.0f},    {"spine", 0, 0.0f, 0.0f, 0.25f},
      {"chest", 1, 0.0f, 0.0f, 0.25f},     {"head", 2, 0.0f, 0.0f, 0.25f},
      {"l_shoulder", 2, 0.0f, 0.18f, 0.15f}, {"l_elbow", 4, 0.0f, 0.28f, 0.0f},
      {"l_hand", 5, 0.0f, 0.25f, 0.0f},    {"r_shoulder", 2, 0.0f, -0.18f, 0.15f},
      {"r_elbow", 7, 0.0f, -0.28f, 0.0f},  {"r_hand", 8, 0.0f, -0.25f, 0.0f},
      {"l_hip", 0, 0.0f, 0.1f, -0.08f},    {"l_knee", 10, 0.0f, 0.0f, -0.42f},
      {"l_foot", 11, 0.0f, 0.0f, -0.42f},  {"r_hip", 0, 0.0f, -0.1f, -0.08f},
      {"r_knee", 13, 0.0f, 0.0f, -0.42f},  {"r_foot", 14, 0.0f, 0.0f, -0.42f},
  };
  for (const Joint& j : joints) {
    spec.joint_name.emplace_back(j.name);
    spec.joint_parent.push_back(j.parent);
    spec.joint_offset.insert(spec.joint_offset.end(), {j.x, j.y, j.z});
  }
  return spec;
}

inline engine::Skeleton smpl24(const engine::Params& params = {}) {
  return engine::build_skeleton(datasets::smpl24_skeleton(), params);
}
inline engine::Skeleton robot(const engine::Params& params = {}) {
  return engine::build_skeleton(datasets::robot_skeleton(), params);
}
// The SMPL-like body with seeded radii of its own for every sphere and every capsule (not the parent's
// sphere), so that a kernel still tying a capsule to its parent's sphere disagrees with the reference.
inline engine::Skeleton smpl24_own_capsules(unsigned seed, const engine::Params& params = {}) {
  engine::SkeletonSpec spec = datasets::smpl24_skeleton();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> radius(0.003f, 0.03f);
  const std::size_t joints = spec.joint_parent.size();
  spec.joint_radius.resize(joints);
  spec.bone_radius.assign(joints, 0.0f);
  for (std::size_t j = 0; j < joints; ++j) spec.joint_radius[j] = radius(rng);
  for (std::size_t j = 1; j < joints; ++j) spec.bone_radius[j] = radius(rng);
  return engine::build_skeleton(spec, params);
}

// ---- random rotations ----------------------------------------------------------------------------

// Uniform on SO(3) (Shoemake's subgroup algorithm), w >= 0 not enforced.
template <class T>
Quat<T> random_unit_quat(std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double u1 = uniform(rng), u2 = uniform(rng), u3 = uniform(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  const Eigen::Quaterniond q(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
                             b * std::sin(2 * kPi * u3));
  return q.normalized().cast<T>();
}

// Uniformly random unit axis.
template <class T>
Vec3<T> random_axis(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Vector3d axis;
  do {
    axis = {normal(rng), normal(rng), normal(rng)};
  } while (axis.norm() < 1e-6);
  return axis.normalized().cast<T>();
}

// Rotation by exactly `angle` radians about a random axis.
template <class T>
Quat<T> random_rotation_by(std::mt19937& rng, double angle) {
  const Eigen::Vector3d axis = random_axis<double>(rng);
  return Quat<T>(Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)).cast<T>());
}

// Rotation by a uniform angle in [0, max_angle] radians about a random axis.
template <class T>
Quat<T> random_small_rotation(std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> uniform(0.0, max_angle);
  return random_rotation_by<T>(rng, uniform(rng));
}

// ---- poses ---------------------------------------------------------------------------------------

// Every joint (root included) uniformly random: mostly heavy self-collision.
template <class T>
std::vector<Quat<T>> random_pose(int joints, std::mt19937& rng) {
  std::vector<Quat<T>> pose(static_cast<std::size_t>(joints));
  for (Quat<T>& q : pose) q = random_unit_quat<T>(rng);
  return pose;
}

// Small random rotations (<= max_angle radians each) around the rest pose; the root is uniformly random.
template <class T>
std::vector<Quat<T>> plausible_pose(int joints, std::mt19937& rng, double max_angle = 0.35) {
  std::vector<Quat<T>> pose(static_cast<std::size_t>(joints));
  pose[0] = random_unit_quat<T>(rng);
  for (std::size_t j = 1; j < pose.size(); ++j) pose[j] = random_small_rotation<T>(rng, max_angle);
  return pose;
}

// Energy of a pose in double (root translation irrelevant, DESIGN §1.6).
template <class T>
engine::scalar::Energy<double> pose_energy(const engine::Skeleton& skel, const engine::Params& params,
                                           const std::vector<Quat<T>>& pose) {
  std::vector<Quat<double>> q(pose.size());
  for (std::size_t j = 0; j < pose.size(); ++j) q[j] = pose[j].template cast<double>();
  std::vector<Vec3<double>> x(pose.size());
  std::vector<Quat<double>> world(pose.size());
  engine::scalar::forward_kinematics<double>(skel, q.data(), Vec3<double>::Zero(), x.data(), world.data());
  return engine::scalar::energy<double>(skel, params, x.data());
}

// A plausible pose forced into collision: one joint that has children (a limb) is turned about a random
// axis in 5 degree increments until E > 0, then `extra_increments` more while E stays > 0, for deeper
// contacts. Retries with a fresh pose (at most 1000 times) when a turn never collides. Returns E > 0.
template <class T>
std::vector<Quat<T>> colliding_pose(const engine::Skeleton& skel, const engine::Params& params, std::mt19937& rng,
                                    double max_angle = 0.35, int extra_increments = 1) {
  std::vector<int> limbs;
  for (int j = 1; j < skel.num_joints; ++j)
    for (int c = j + 1; c < skel.num_joints; ++c)
      if (skel.joint_parent[c] == j) {
        limbs.push_back(j);
        break;
      }
  if (limbs.empty()) limbs.push_back(0);
  std::uniform_int_distribution<std::size_t> pick(0, limbs.size() - 1);
  const double increment = 5.0 * kPi / 180.0;

  std::vector<Quat<T>> pose;
  for (int attempt = 0; attempt < 1000; ++attempt) {
    pose = plausible_pose<T>(skel.num_joints, rng, max_angle);
    const auto k = static_cast<std::size_t>(limbs[pick(rng)]);
    const Quat<T> start = pose[k];
    const Vec3<double> axis = random_axis<double>(rng);
    auto turned = [&](int steps) {
      const Eigen::Quaterniond turn(Eigen::AngleAxisd(steps * increment, axis));
      return Quat<T>((start.template cast<double>() * turn).normalized().template cast<T>());
    };
    for (int steps = 0; steps <= 36; ++steps) {
      pose[k] = turned(steps);
      if (pose_energy(skel, params, pose).total <= 0.0) continue;
      for (int more = 1; more <= extra_increments; ++more) {
        std::vector<Quat<T>> deeper = pose;
        deeper[k] = turned(steps + more);
        if (pose_energy(skel, params, deeper).total <= 0.0) break;
        pose = deeper;
      }
      return pose;
    }
  }
  return pose;  // unreachable for any skeleton that can self-collide; callers assert E > 0
}

// ---- AoS layout [frame][joint][4] (w, x, y, z), float --------------------------------------------

// Appends one frame's quaternions to `out` in (w, x, y, z) order.
inline void append_wxyz(const std::vector<Quat<float>>& frame, std::vector<float>& out) {
  for (const Quat<float>& q : frame) out.insert(out.end(), {q.w(), q.x(), q.y(), q.z()});
}

// Flattens frames (each of the same joint count) into [n][J][4].
inline std::vector<float> to_wxyz(const std::vector<std::vector<Quat<float>>>& frames) {
  std::vector<float> out;
  for (const auto& frame : frames) append_wxyz(frame, out);
  return out;
}

// Frame `frame` of a [n][J][4] (w, x, y, z) array.
inline std::vector<Quat<float>> from_wxyz(std::span<const float> rotations, int joints, std::size_t frame) {
  std::vector<Quat<float>> out(static_cast<std::size_t>(joints));
  const std::size_t base = frame * static_cast<std::size_t>(joints) * 4;
  for (std::size_t j = 0; j < out.size(); ++j) {
    const float* q = rotations.data() + base + 4 * j;
    out[j] = Quat<float>(q[0], q[1], q[2], q[3]);
  }
  return out;
}

// Casts a pose to another precision.
template <class To, class From>
std::vector<Quat<To>> cast_pose(const std::vector<Quat<From>>& pose) {
  std::vector<Quat<To>> out(pose.size());
  for (std::size_t j = 0; j < pose.size(); ++j) out[j] = pose[j].template cast<To>();
  return out;
}

}  // namespace declash::fixtures
