#include "io/robot/joint_motion.hpp"

#include <array>
#include <cmath>

#include "io/error.hpp"

namespace declash::io {
namespace {

// the normalised root quaternion (w, x, y, z) of a row, or all zero when it has no length
std::array<double, 4> root_quat(const double* row, RootQuatOrder order) {
  std::array<double, 4> q = order == RootQuatOrder::wxyz ? std::array<double, 4>{row[3], row[4], row[5], row[6]}
                                                         : std::array<double, 4>{row[6], row[3], row[4], row[5]};
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0.0) || !std::isfinite(n)) return {0.0, 0.0, 0.0, 0.0};
  for (double& v : q) v /= n;
  return q;
}

}  // namespace

JointColumns joint_columns(const RobotModel& model, bool one_value_per_joint) {
  const engine::SkeletonSpec& s = model.skeleton;
  const std::string where = model.file.string();
  if (s.joint_dof.size() != s.joint_parent.size())
    throw Error(ErrorKind::bad_data, where + ": the model has no joint degrees of freedom");
  if (model.coordinate_joint.size() != model.coordinate_skeleton_joint.size())
    throw Error(ErrorKind::bad_data, where + ": " + std::to_string(model.coordinate_joint.size()) + " moving joints but " +
                                         std::to_string(model.coordinate_skeleton_joint.size()) + " skeleton joints for them");
  JointColumns c;
  const std::vector<int> offset = engine::coordinate_offsets(s.joint_dof, &c.coordinates);
  std::vector<int> listed(s.joint_dof.size(), 0);
  for (std::size_t k = 0; k < model.coordinate_joint.size(); ++k) {
    const std::int32_t j = model.coordinate_skeleton_joint[k];
    const std::string name = "joint '" + model.coordinate_joint[k] + "'";
    if (j <= 0 || static_cast<std::size_t>(j) >= s.joint_dof.size())
      throw Error(ErrorKind::bad_data, where + ": " + name + " maps to skeleton joint " + std::to_string(j) + ", not a moving joint");
    const engine::DofType type = s.joint_dof[static_cast<std::size_t>(j)].type;
    const int count = engine::coordinate_count(type);
    if (count == 0) throw Error(ErrorKind::bad_data, where + ": " + name + " is " + engine::dof_type_name(type) + ", it has no coordinates");
    if (one_value_per_joint && count != 1)
      throw Error(ErrorKind::bad_data, where + ": " + name + " is a ball joint; the CSV layout holds one angle per joint");
    if (listed[static_cast<std::size_t>(j)]++ > 0) throw Error(ErrorKind::bad_data, where + ": " + name + " is listed twice");
    for (int v = 0; v < count; ++v) c.coordinate.push_back(offset[static_cast<std::size_t>(j)] + v);
  }
  for (std::size_t j = 1; j < s.joint_dof.size(); ++j)
    if (engine::coordinate_count(s.joint_dof[j].type) > 0 && listed[j] == 0)
      throw Error(ErrorKind::bad_data, where + ": skeleton joint " + std::to_string(j) + " (" + s.joint_name[j] +
                                           ") moves but is not among the motion file's joints");
  return c;
}

std::string row_to_frame(const engine::SkeletonSpec& skeleton, const JointColumns& columns, RootQuatOrder order,
                         const double* row, float* local_rotation, float* root_translation, double* joint_position) {
  const std::array<double, 4> q = root_quat(row, order);
  if (q[0] == 0.0 && q[1] == 0.0 && q[2] == 0.0 && q[3] == 0.0) return "the root quaternion has no length";
  for (int k = 0; k < 3; ++k) root_translation[k] = static_cast<float>(row[k]);
  for (int k = 0; k < columns.coordinates; ++k) joint_position[k] = 0.0;
  for (std::size_t k = 0; k < columns.coordinate.size(); ++k) joint_position[columns.coordinate[k]] = row[7 + k];
  for (int k = 0; k < 4; ++k) local_rotation[k] = static_cast<float>(q[static_cast<std::size_t>(k)]);
  const std::vector<int> offset = engine::coordinate_offsets(skeleton.joint_dof);
  for (std::size_t j = 1; j < skeleton.joint_dof.size(); ++j) {
    const std::array<double, 4> r = engine::joint_local_rotation(skeleton.joint_dof[j], joint_position + offset[j]);
    for (int k = 0; k < 4; ++k) local_rotation[4 * j + static_cast<std::size_t>(k)] = static_cast<float>(r[static_cast<std::size_t>(k)]);
  }
  return {};
}

bool frame_to_row(const engine::SkeletonSpec& skeleton, const JointColumns& columns, RootQuatOrder order,
                  const double* source, const float* local_rotation, const float* root_translation,
                  const double* joint_position, double* row, std::vector<std::uint8_t>& changed) {
  const int width = columns.width();
  changed.assign(static_cast<std::size_t>(width), 0);
  for (int k = 0; k < width; ++k) row[k] = source[k];
  for (int k = 0; k < 3; ++k)
    if (static_cast<float>(source[k]) != root_translation[k]) row[k] = root_translation[k], changed[static_cast<std::size_t>(k)] = 1;
  const std::array<double, 4> q = root_quat(source, order);
  bool root_turned = false;
  for (int k = 0; k < 4; ++k) root_turned |= static_cast<float>(q[static_cast<std::size_t>(k)]) != local_rotation[k];
  if (root_turned) {
    const int at[4] = {order == RootQuatOrder::wxyz ? 3 : 6, order == RootQuatOrder::wxyz ? 4 : 3,
                       order == RootQuatOrder::wxyz ? 5 : 4, order == RootQuatOrder::wxyz ? 6 : 5};
    for (int k = 0; k < 4; ++k) row[at[k]] = local_rotation[k], changed[static_cast<std::size_t>(at[k])] = 1;
  }
  std::vector<double> fresh;
  if (joint_position == nullptr) {
    // no stored coordinates: the joints whose rotation is no longer the source's, solved from local_rotation
    std::vector<double> src(static_cast<std::size_t>(columns.coordinates), 0.0);
    for (std::size_t k = 0; k < columns.coordinate.size(); ++k) src[static_cast<std::size_t>(columns.coordinate[k])] = source[7 + k];
    fresh = src;
    const std::vector<int> offset = engine::coordinate_offsets(skeleton.joint_dof);
    for (std::size_t j = 1; j < skeleton.joint_dof.size(); ++j) {
      const engine::JointDof& dof = skeleton.joint_dof[j];
      if (engine::coordinate_count(dof.type) == 0) continue;
      const std::array<double, 4> r = engine::joint_local_rotation(dof, src.data() + offset[j]);
      const float* have = local_rotation + 4 * j;
      bool same = true;
      for (int k = 0; k < 4; ++k) same &= static_cast<float>(r[static_cast<std::size_t>(k)]) == have[k];
      if (!same) engine::joint_coordinates(dof, have, src.data() + offset[j], fresh.data() + offset[j]);
    }
    joint_position = fresh.data();
  }
  for (std::size_t k = 0; k < columns.coordinate.size(); ++k) {
    const double v = joint_position[columns.coordinate[k]];
    if (v != source[7 + k]) row[7 + k] = v, changed[7 + k] = 1;
  }
  for (const std::uint8_t c : changed)
    if (c != 0) return true;
  return false;
}

}  // namespace declash::io
