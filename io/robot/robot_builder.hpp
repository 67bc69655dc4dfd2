#pragma once
// The part every robot reader shares: a description's body tree (fixed joints already folded), its
// primitive collision geoms as segments with radii, and its resolved pair list, laid out as the
// skeleton of io/robot/robot_model.hpp (bodies first, then two helper joints per geom).

#include <string>
#include <utility>
#include <vector>

#include "engine/joint_dof.hpp"
#include "io/robot/frame_math.hpp"
#include "io/robot/robot_model.hpp"

namespace declash::io {

struct RobotBody {
  std::string joint_name;     // skeleton joint name: the joint that moves it (the body's name for the root)
  std::string body_name;      // the link / body name (names unnamed geoms)
  int parent = -1;            // body index, before this one; -1 for the root (body 0 only)
  robot_math::Pose parent_from_body;  // the body's position and fixed orientation in its parent
  engine::JointDof dof;       // type, axis, limits; its frame is set from parent_from_body.rot
};

struct RobotGeom {
  std::string name;           // unique among geoms
  int body = 0;
  robot_math::Vec3 a{0, 0, 0};  // the capsule's segment in the body's frame (a == b: a sphere)
  robot_math::Vec3 b{0, 0, 0};
  double radius = 0.0;
};

struct RobotGeomPair {
  int a = 0;  // geom indices
  int b = 0;
  std::string why;
};

// Fills model.skeleton, coordinate_joint and coordinate_skeleton_joint (in `coordinate_bodies` order:
// the bodies whose joint moves, as the description's motion files list them). Without geoms: the
// bodies alone with the rho rule (empty radii, masks and pair list) and a warning in model.notes.
// Throws io::Error bad_data naming `model.file` when the result is no valid skeleton.
void build_robot_model(const std::vector<RobotBody>& bodies, const std::vector<RobotGeom>& geoms,
                       const std::vector<RobotGeomPair>& pairs, const std::vector<int>& coordinate_bodies,
                       RobotModel& model);

// Ends of the bounding capsule of a box with half sizes h centred in `pose`: along its longest axis,
// radius the half diagonal of the other two (encloses the box; its caps reach past the box's ends).
void box_capsule(const robot_math::Pose& pose, const robot_math::Vec3& h, RobotGeom& geom);

}  // namespace declash::io
