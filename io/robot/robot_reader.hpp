#pragma once
// A robot description of either format, told apart by its root element (<robot>: URDF, <mujoco>: MJCF),
// whatever the file's extension.

#include <filesystem>

#include "io/robot/robot_model.hpp"

namespace declash::io {

// Throws io::Error: missing_input when the file cannot be read; bad_data when it is neither a URDF nor
// an MJCF document, or as io/robot/urdf_reader.hpp and io/robot/mjcf_reader.hpp say.
RobotModel read_robot(const std::filesystem::path& path);

}  // namespace declash::io
