#pragma once
// A robot description (URDF or MJCF) as declash models it: one engine skeleton (engine/skeleton.hpp)
// with joint frames and degrees of freedom (engine/joint_dof.hpp), its collision geoms as capsules
// between fixed helper joints, and its pair rules. Every robot reader (io/robot/urdf_reader.*,
// io/robot/mjcf_reader.*) fills this one struct; nothing downstream knows which format it came from.
//
// Skeleton layout (README, "Robots"):
// - joint 0 is the root body (free); one joint per body/link after folding fixed joints into their parent,
//   in the description's depth-first order, named after the joint that moves it (the link's name for the
//   root). joint_offset is the body's position in its parent's frame; joint_dof[j].frame its orientation.
// - each primitive collision geom becomes two fixed helper joints under its body: "<geom>:a" at one end
//   of the geom's segment and "<geom>" at the other (a sphere's two ends coincide); the bone between them
//   is the geom's capsule, named "<geom>" in the pair table (bone_name), with the geom's radius. Helper
//   joints' spheres and the bones from a body to its helpers are no colliders (joint_collides,
//   bone_collides), and the bodies' own spheres are no colliders either: only geoms collide.
// - a geom without a name is called "<body>_geom<k>" (k counts the body's geoms from 0).
// - skeleton.listed_pairs is the description's own pair rule resolved into the exact list of geom pairs it
//   tests (exact names): MJCF: the explicit <contact><pair>s when the model has them, else MuJoCo's rule
//   (contype/conaffinity, no pair within one body or between a body and its parent, <exclude>); URDF:
//   every pair of geoms on links that are neither the same nor parent and child.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/pair_rules.hpp"
#include "engine/skeleton.hpp"

namespace declash::io {

enum class RobotFormat : std::uint8_t { urdf, mjcf };

struct RobotModel {
  RobotFormat format = RobotFormat::urdf;
  std::filesystem::path file;
  std::string name;                        // <robot name> / <mujoco model>
  engine::SkeletonSpec skeleton;           // as above; skeleton.listed_pairs holds an MJCF's <pair>s
  // the description's moving joints (hinge, slide, ball) in the order its joint-angle motion files list
  // them (URDF: document order of non-fixed joints; MJCF: qpos order), each with its skeleton joint
  std::vector<std::string> coordinate_joint;
  std::vector<std::int32_t> coordinate_skeleton_joint;
  std::vector<std::string> notes;          // things a user should know (meshes ignored, boxes approximated, ...)
};

}  // namespace declash::io
