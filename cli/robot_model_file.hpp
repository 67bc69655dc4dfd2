#pragma once
// A robot description file (--model): URDF (.urdf) or MJCF (.xml, .mjcf) by its extension, else by its
// root element, read by io/robot/urdf_reader or io/robot/mjcf_reader.

#include <string>

#include "io/robot/robot_model.hpp"

namespace declash::cli {

io::RobotModel load_robot_model(const std::string& file);

}  // namespace declash::cli
