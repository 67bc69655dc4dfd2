#pragma once
// The SMPL family's file layouts (which .npz keys hold the pose, the translation and the frame rate),
// SMPL's 24-joint body, and the axis-angle <-> quaternion conversions import and export share, so an
// unchanged joint converts back to its source bits exactly.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "engine/skeleton.hpp"

namespace declash::io {

enum class SmplLayout { smplh, smplx, aist };

constexpr int kSmplJoints = 24;

// "smplh" (AMASS SMPL+H), "smplx" (AMASS SMPL-X), "aist" (AIST++)
const char* smpl_layout_name(SmplLayout layout);
std::optional<SmplLayout> parse_smpl_layout(const std::string& text);
// The layout whose pose keys are all present, or nullopt.
std::optional<SmplLayout> detect_smpl_layout(const std::vector<std::string>& keys);

// A pose key and the width its second dimension must have.
struct PoseKey {
  const char* key;
  int width;
};
std::vector<PoseKey> smpl_pose_keys(SmplLayout layout);
// Where joint j's axis-angle lives: index into smpl_pose_keys and the column of its x; key -1 for a joint
// the layout has no rotation for (SMPL+H and SMPL-X hands: the identity; their fingers stay in /source).
struct PoseSlot {
  int key = -1;
  int column = 0;
};
std::array<PoseSlot, kSmplJoints> smpl_pose_slots(SmplLayout layout);
const char* smpl_translation_key(SmplLayout layout);   // "trans" or "smpl_trans"
const char* smpl_framerate_key(SmplLayout layout);     // "mocap_framerate", "mocap_frame_rate", or nullptr (AIST++: 60)

// SMPL's 24 joints with the mean-shape rest offsets of ../shared/datasets/real/smpl/smpl24_skeleton.json
// (generated into io/smpl24_mean_shape.cpp by tools/smpl24_table.py).
engine::SkeletonSpec smpl24_mean_skeleton();

// Axis-angle (radians times the unit axis) to a unit quaternion (w, x, y, z), computed in double and
// rounded once to float32.
std::array<float, 4> axis_angle_to_quat(double x, double y, double z);
// A quaternion back to axis-angle, on the hemisphere of `reference` (the source's own rotation as a
// quaternion, so the angle stays on the source's side of pi and neighbouring frames stay continuous).
std::array<double, 3> quat_to_axis_angle(const float* wxyz, const std::array<float, 4>& reference);

}  // namespace declash::io
