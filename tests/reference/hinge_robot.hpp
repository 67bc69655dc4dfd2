#pragma once
// A hinge-jointed test robot (the H1-like robot of datasets/skeletons.cpp with joint frames and degrees
// of freedom) and poses of it from joint angles, shared by the engine and io tests of joint-space repair.

#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "datasets/skeletons.hpp"
#include "engine/joint_dof.hpp"
#include "engine/scalar_reference.hpp"
#include "tests/reference/test_bodies.hpp"

namespace declash::fixtures {

using engine::DofType;
using engine::JointDof;
using engine::Params;
using engine::Skeleton;
using engine::SkeletonSpec;
using engine::scalar::Quat;

inline bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The H1-like test robot with hinge joints: yaw about z, roll about x, pitch, knee, ankle and elbow
// about y, toes and head fixed; every hinge's frame a small random tilt, its range +-limit.
inline SkeletonSpec hinge_robot(std::mt19937& rng, float limit) {
  SkeletonSpec spec = datasets::robot_skeleton();
  spec.joint_dof.resize(spec.joint_parent.size());
  spec.joint_dof[0].type = DofType::free;
  for (std::size_t j = 1; j < spec.joint_dof.size(); ++j) {
    JointDof& d = spec.joint_dof[j];
    const std::string& name = spec.joint_name[j];
    if (ends_with(name, "toe") || name == "head" || name == "torso") {
      d.type = DofType::fixed;
    } else {
      d.type = DofType::hinge;
      d.axis = ends_with(name, "yaw") ? std::array<float, 3>{0, 0, 1}
                                      : ends_with(name, "roll") ? std::array<float, 3>{1, 0, 0} : std::array<float, 3>{0, 1, 0};
      d.lower = -limit;
      d.upper = limit;
    }
    const Quat<double> tilt = random_small_rotation<double>(rng, 0.2);
    d.frame = {float(tilt.w()), float(tilt.x()), float(tilt.y()), float(tilt.z())};
    // a unit quaternion in float: renormalise in double, then round
    double n = 0.0;
    for (float c : d.frame) n += double(c) * double(c);
    for (float& c : d.frame) c = static_cast<float>(double(c) / std::sqrt(n));
  }
  return spec;
}

inline std::vector<Quat<double>> pose_of(const SkeletonSpec& spec, const std::vector<double>& angle) {
  std::vector<Quat<double>> pose(spec.joint_parent.size(), Quat<double>::Identity());
  for (std::size_t j = 1; j < pose.size(); ++j) {
    const std::array<double, 4> q = engine::joint_local_rotation(spec.joint_dof[j], &angle[j]);
    pose[j] = Quat<double>(q[0], q[1], q[2], q[3]);
  }
  return pose;
}

// random in-range angles until the pose collides
inline std::vector<double> colliding_angles(const SkeletonSpec& spec, const Skeleton& skel, std::mt19937& rng, float limit) {
  std::uniform_real_distribution<double> angle(-double(limit), double(limit));
  for (;;) {
    std::vector<double> a(spec.joint_parent.size(), 0.0);
    for (std::size_t j = 1; j < a.size(); ++j) a[j] = angle(rng);
    if (pose_energy(skel, Params{}, pose_of(spec, a)).total > 0.0) return a;
  }
}

inline std::vector<Quat<float>> to_float(const std::vector<Quat<double>>& pose) {
  std::vector<Quat<float>> out;
  for (const auto& q : pose) out.push_back(q.cast<float>());
  return out;
}

}  // namespace declash::fixtures
