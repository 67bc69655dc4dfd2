#pragma once
// URDF robot descriptions (ROS's XML, read with pugixml) as a RobotModel (io/robot/robot_model.hpp).
// Read: <link>s and their <collision> primitives (sphere, cylinder, box, capsule) with their <origin>;
// <joint>s revolute, continuous, prismatic, fixed, floating with <origin xyz rpy>, <axis>, <limit>.
// Fixed joints fold their child link (and its geoms) into the parent body. Ignored, with a note:
// meshes (never opened, so missing mesh files never stop a load), visuals, inertials, transmissions.
// A root link with a single floating (or fixed) joint to the robot, such as "world", is dropped.

#include <filesystem>
#include <string>

#include "io/robot/robot_model.hpp"

namespace declash::io {

// Throws io::Error: missing_input when the file cannot be read; bad_data naming the file, line and
// element for malformed XML, an unknown joint type, a missing or repeated link, a cycle, bad numbers.
RobotModel read_urdf(const std::filesystem::path& path);

// The same from the file's text; `path` names it in messages.
RobotModel read_urdf_text(std::string text, const std::filesystem::path& path);

}  // namespace declash::io
