#pragma once
// MJCF's orientation forms (quat, axisangle, euler, xyaxes, zaxis) as a unit quaternion, as MuJoCo reads
// them: angles scaled by the <compiler angle> setting, euler in the <compiler eulerseq> order.

#include <functional>
#include <string>
#include <vector>

#include "io/robot/frame_math.hpp"

namespace declash::io {

// The number of values each form takes (quat 4, axisangle 4, euler 3, xyaxes 6, zaxis 3).
std::size_t mjcf_orientation_values(const std::string& form);

// `values` holds mjcf_orientation_values(form) numbers; `fail` is called (and must throw) for a zero axis
// or quaternion, with the message.
robot_math::Quat mjcf_orientation(const std::string& form, const std::vector<double>& values, double angle_scale,
                                  const std::string& eulerseq, const std::function<void(const std::string&)>& fail);

}  // namespace declash::io
