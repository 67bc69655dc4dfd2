#pragma once
// MuJoCo MJCF robot descriptions (read with pugixml) as a RobotModel (io/robot/robot_model.hpp).
// Read: <include file> (relative to the including file's directory), <compiler angle eulerseq>,
// <default> classes (nested, class and childclass), the <worldbody> body tree with pos and every
// orientation form (quat, axisangle, euler, xyaxes, zaxis), joints hinge/slide/ball/free (and
// <freejoint>) with axis, pos, range, limited; geoms sphere/capsule/cylinder/box with size, fromto, pos
// and orientation, contype/conaffinity; <contact><pair> and <exclude>. Bodies without joints are welded
// to their parent (folded, as MuJoCo does); a body with several joints becomes a chain of joints, one
// per MuJoCo joint, in document order. Meshes, planes, ellipsoids, sites, actuators, assets: ignored
// (with a note for collision geoms). Mesh files are never opened.
//
// Pairs (skeleton.listed_pairs): what MuJoCo's collision detection tests among the robot's own geoms:
// the explicit robot-robot <pair>s (pairs with a world geom, e.g. the floor, are not robot pairs) and
// the dynamic ones (different bodies, neither the other's parent, contype & conaffinity match either
// way, no <exclude> of the two bodies). MuJoCo tests both sets; in models with explicit pairs the
// dynamic set is usually empty (contype = conaffinity = 0).
// qpos order = coordinate_joint order.

#include <filesystem>
#include <string>

#include "io/robot/robot_model.hpp"

namespace declash::io {

// Throws io::Error: missing_input when the file cannot be read; bad_data naming the file, line and
// element for malformed XML, an unknown joint or geom type, an unknown default class, a missing
// include, bad numbers or a wrong count of them, a pair naming no geom.
RobotModel read_mjcf(const std::filesystem::path& path);

// The same from the main file's text; `path` names it in messages and locates includes.
RobotModel read_mjcf_text(std::string text, const std::filesystem::path& path);

}  // namespace declash::io
