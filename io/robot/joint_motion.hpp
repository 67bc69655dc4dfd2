#pragma once
// One frame of a joint-angle motion file (the LAFAN1 CSV, MuJoCo qpos) in and out of declash's frame
// arrays. Both layouts are a root position (3), a root quaternion (4) and the model's joint coordinates
// in the description's order (RobotModel::coordinate_joint); they differ only in the quaternion order
// (CSV x y z w, qpos w x y z). A file row is held here as [7 + n] doubles in the file's own order.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/skeleton.hpp"
#include "io/robot/robot_model.hpp"

namespace declash::io {

enum class RootQuatOrder : std::uint8_t { xyzw, wxyz };

// Where each file column after the root goes in a frame's joint_position row [P].
struct JointColumns {
  std::vector<std::int32_t> coordinate;  // [n] index into joint_position
  int coordinates = 0;                   // P
  int width() const { return 7 + static_cast<int>(coordinate.size()); }
};

// The model's file columns: for each coordinate joint, its coordinate_count values. Throws Error(bad_data)
// naming the model file when the model's joint lists disagree with its skeleton (a moving joint missing
// or listed twice, or a listed joint that is fixed). With one_value_per_joint (the CSV layout), a ball
// joint is refused: the CSV has one angle per joint.
JointColumns joint_columns(const RobotModel& model, bool one_value_per_joint);

// A file row into one frame: local_rotation [J][4] (w, x, y, z; the root's the row's quaternion,
// normalised, every other joint joint_local_rotation of its coordinates, fixed and helper joints their
// frame), root_translation [3], joint_position [P]. Returns an empty string, or what is wrong with the
// row (a zero root quaternion).
std::string row_to_frame(const engine::SkeletonSpec& skeleton, const JointColumns& columns, RootQuatOrder order,
                         const double* row, float* local_rotation, float* root_translation, double* joint_position);

// The file row of a frame, given the row it was imported from (`source`, same layout): a value whose
// frame value is still what import made of it keeps the source's value exactly; a changed one takes the
// frame's (the root's position and quaternion from the float arrays; coordinates from joint_position,
// or, when it is empty, from local_rotation through joint_coordinates with the source's angle as hint).
// changed[k] (width() entries) says which values differ from the source. Returns whether any does.
bool frame_to_row(const engine::SkeletonSpec& skeleton, const JointColumns& columns, RootQuatOrder order,
                  const double* source, const float* local_rotation, const float* root_translation,
                  const double* joint_position, double* row, std::vector<std::uint8_t>& changed);

}  // namespace declash::io
