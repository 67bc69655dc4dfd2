#pragma once
// Hand-built robot models for the joint-angle motion tests (before and beside the URDF / MJCF readers):
// a free root, two hinges and a slide in one chain, a fixed helper joint, and a hinge on a second branch,
// listed in a motion order that is not the skeleton's (as a URDF's document order can be).

#include <cmath>

#include "io/robot/robot_model.hpp"

namespace declash::test {

inline io::RobotModel toy_robot(bool with_ball = false) {
  using engine::DofType;
  io::RobotModel m;
  m.file = "toy.urdf";
  m.name = "toy";
  engine::SkeletonSpec& s = m.skeleton;
  auto add = [&](const char* name, int parent, float x, float y, float z, engine::JointDof dof) {
    s.joint_name.push_back(name);
    s.joint_parent.push_back(parent);
    s.joint_offset.insert(s.joint_offset.end(), {x, y, z});
    s.joint_dof.push_back(dof);
  };
  engine::JointDof root;
  root.type = DofType::free;
  engine::JointDof hip;
  hip.type = DofType::hinge;
  hip.axis = {0.0f, 0.0f, 1.0f};
  hip.lower = -1.5f;
  hip.upper = 1.5f;
  engine::JointDof knee;
  knee.type = DofType::hinge;
  knee.axis = {0.0f, 1.0f, 0.0f};
  knee.lower = 0.0f;
  knee.upper = 2.5f;
  const float h = static_cast<float>(std::sqrt(0.5));
  knee.frame = {h, h, 0.0f, 0.0f};  // 90 degrees about x
  engine::JointDof slide;
  slide.type = DofType::slide;
  slide.axis = {1.0f, 0.0f, 0.0f};
  engine::JointDof fixed;
  fixed.type = DofType::fixed;
  fixed.frame = {h, 0.0f, 0.0f, h};
  engine::JointDof arm = hip;
  arm.axis = {1.0f, 0.0f, 0.0f};
  if (with_ball) arm.type = DofType::ball;
  add("base", -1, 0.0f, 0.0f, 0.9f, root);
  add("hip_joint", 0, 0.0f, 0.1f, -0.1f, hip);
  add("knee_joint", 1, 0.0f, 0.0f, -0.4f, knee);
  add("ankle_slide", 2, 0.0f, 0.0f, -0.4f, slide);
  add("foot_geom", 3, 0.05f, 0.0f, 0.0f, fixed);
  add("arm_joint", 0, 0.0f, 0.2f, 0.4f, arm);
  // motion files list the arm first, then the leg
  m.coordinate_joint = {"arm_joint", "hip_joint", "knee_joint", "ankle_slide"};
  m.coordinate_skeleton_joint = {5, 1, 2, 3};
  return m;
}

}  // namespace declash::test
