#include "io/smpl_layout.hpp"

#include <algorithm>
#include <cmath>

namespace declash::io {

const char* smpl_layout_name(SmplLayout layout) {
  switch (layout) {
    case SmplLayout::smplh: return "smplh";
    case SmplLayout::smplx: return "smplx";
    default: return "aist";
  }
}

std::optional<SmplLayout> parse_smpl_layout(const std::string& text) {
  for (const SmplLayout l : {SmplLayout::smplh, SmplLayout::smplx, SmplLayout::aist})
    if (text == smpl_layout_name(l)) return l;
  return std::nullopt;
}

std::vector<PoseKey> smpl_pose_keys(SmplLayout layout) {
  switch (layout) {
    case SmplLayout::smplh: return {{"poses", 156}};
    case SmplLayout::smplx: return {{"root_orient", 3}, {"pose_body", 63}};
    default: return {{"smpl_poses", 72}};
  }
}

std::optional<SmplLayout> detect_smpl_layout(const std::vector<std::string>& keys) {
  const auto has = [&](const char* k) { return std::find(keys.begin(), keys.end(), k) != keys.end(); };
  // SMPL-X first: its files may carry a "poses" key beside root_orient and pose_body
  for (const SmplLayout l : {SmplLayout::smplx, SmplLayout::aist, SmplLayout::smplh}) {
    bool all = true;
    for (const PoseKey& p : smpl_pose_keys(l)) all = all && has(p.key);
    if (all && has(smpl_translation_key(l))) return l;
  }
  return std::nullopt;
}

std::array<PoseSlot, kSmplJoints> smpl_pose_slots(SmplLayout layout) {
  std::array<PoseSlot, kSmplJoints> slots{};
  for (int j = 0; j < kSmplJoints; ++j) {
    if (layout == SmplLayout::aist) slots[j] = {0, 3 * j};
    else if (j >= 22) slots[j] = {-1, 0};  // SMPL+H / SMPL-X replace the hand joints by fingers
    else if (layout == SmplLayout::smplh) slots[j] = {0, 3 * j};
    else slots[j] = j == 0 ? PoseSlot{0, 0} : PoseSlot{1, 3 * (j - 1)};
  }
  return slots;
}

const char* smpl_translation_key(SmplLayout layout) { return layout == SmplLayout::aist ? "smpl_trans" : "trans"; }

const char* smpl_framerate_key(SmplLayout layout) {
  switch (layout) {
    case SmplLayout::smplh: return "mocap_framerate";
    case SmplLayout::smplx: return "mocap_frame_rate";
    default: return nullptr;
  }
}

std::array<float, 4> axis_angle_to_quat(double x, double y, double z) {
  const double angle = std::sqrt(x * x + y * y + z * z);
  double w = 1.0, s = 0.5;  // sin(a/2)/a -> 1/2 as a -> 0
  if (angle > 1e-8) {
    w = std::cos(0.5 * angle);
    s = std::sin(0.5 * angle) / angle;
  } else {
    w = 1.0 - angle * angle / 8.0;
  }
  return {static_cast<float>(w), static_cast<float>(x * s), static_cast<float>(y * s), static_cast<float>(z * s)};
}

std::array<double, 3> quat_to_axis_angle(const float* q, const std::array<float, 4>& reference) {
  double w = q[0], x = q[1], y = q[2], z = q[3];
  const double dot = w * double(reference[0]) + x * double(reference[1]) + y * double(reference[2]) + z * double(reference[3]);
  if (dot < 0.0) {
    w = -w;
    x = -x;
    y = -y;
    z = -z;
  }
  const double norm = std::sqrt(w * w + x * x + y * y + z * z);
  if (norm > 0.0) {
    w /= norm;
    x /= norm;
    y /= norm;
    z /= norm;
  }
  const double v = std::sqrt(x * x + y * y + z * z);
  const double angle = 2.0 * std::atan2(v, w);  // in [0, 2 pi]: past pi when w < 0, as the source was
  const double scale = v > 1e-12 ? angle / v : 2.0 / w;  // w = +-1 there (unit norm)
  return {x * scale, y * scale, z * scale};
}

}  // namespace declash::io
