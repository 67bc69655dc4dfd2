#pragma once
// A tiny double-precision forward kinematics over a robot skeleton, for the reader tests: the world
// position of every skeleton joint from its offsets, joint frames and per-joint coordinates
// (x_j = x_parent + R_parent * offset_j, R_j = R_parent * frame_j * dof_j(q): the engine's convention).
// Written with rotation matrices, not the readers' quaternion helpers, so that they check each other.

#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "engine/joint_dof.hpp"
#include "engine/skeleton.hpp"

namespace declash::test {

using Mat3 = std::array<std::array<double, 3>, 3>;
using Vec3d = std::array<double, 3>;

inline Mat3 mat_from_quat(double w, double x, double y, double z) {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  w /= n, x /= n, y /= n, z /= n;
  return {{{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
           {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
           {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}}};
}

inline Mat3 mat_mul(const Mat3& a, const Mat3& b) {
  Mat3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

inline Vec3d mat_apply(const Mat3& a, const Vec3d& v) {
  return {a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2], a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
          a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2]};
}

// Rodrigues: rotation by angle about unit axis
inline Mat3 mat_axis_angle(const Vec3d& a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
  return {{{t * a[0] * a[0] + c, t * a[0] * a[1] - s * a[2], t * a[0] * a[2] + s * a[1]},
           {t * a[0] * a[1] + s * a[2], t * a[1] * a[1] + c, t * a[1] * a[2] - s * a[0]},
           {t * a[0] * a[2] - s * a[1], t * a[1] * a[2] + s * a[0], t * a[2] * a[2] + c}}};
}

inline Mat3 mat_identity() { return {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}; }
inline Mat3 rot_x(double a) { return mat_axis_angle({1, 0, 0}, a); }
inline Mat3 rot_y(double a) { return mat_axis_angle({0, 1, 0}, a); }
inline Mat3 rot_z(double a) { return mat_axis_angle({0, 0, 1}, a); }

struct WorldPose {
  std::vector<Vec3d> pos;  // [J]
  std::vector<Mat3> rot;   // [J]
};

// `angle` per skeleton joint name (hinges: radians, slides: meters; absent: 0); the root at root_pos with rotation root_rot
inline WorldPose robot_fk(const engine::SkeletonSpec& s, const std::map<std::string, double>& angle,
                          const Vec3d& root_pos = {0, 0, 0}, const Mat3& root_rot = mat_identity()) {
  const std::size_t J = s.joint_name.size();
  WorldPose w;
  w.pos.resize(J);
  w.rot.resize(J);
  for (std::size_t j = 0; j < J; ++j) {
    const engine::JointDof& d = s.joint_dof[j];
    if (j == 0) {
      w.pos[0] = root_pos;
      w.rot[0] = root_rot;
      continue;
    }
    const int p = s.joint_parent[j];
    Mat3 local = mat_from_quat(d.frame[0], d.frame[1], d.frame[2], d.frame[3]);
    if (d.type == engine::DofType::hinge) {
      const auto it = angle.find(s.joint_name[j]);
      const double q = it == angle.end() ? 0.0 : it->second;
      local = mat_mul(local, mat_axis_angle({d.axis[0], d.axis[1], d.axis[2]}, q));
    }
    Vec3d off{s.joint_offset[3 * j], s.joint_offset[3 * j + 1], s.joint_offset[3 * j + 2]};
    if (d.type == engine::DofType::slide) {
      // the child moves by the position along the axis, in the joint's frame
      const auto it = angle.find(s.joint_name[j]);
      const double q = it == angle.end() ? 0.0 : it->second;
      const Vec3d along = mat_apply(local, {d.axis[0], d.axis[1], d.axis[2]});
      for (int k = 0; k < 3; ++k) off[k] += q * along[k];
    }
    const Vec3d r = mat_apply(w.rot[p], off);
    w.pos[j] = {w.pos[p][0] + r[0], w.pos[p][1] + r[1], w.pos[p][2] + r[2]};
    w.rot[j] = mat_mul(w.rot[p], local);
  }
  return w;
}

inline int joint_index(const engine::SkeletonSpec& s, const std::string& name) {
  for (std::size_t j = 0; j < s.joint_name.size(); ++j)
    if (s.joint_name[j] == name) return static_cast<int>(j);
  return -1;
}

inline double distance(const Vec3d& a, const Vec3d& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

}  // namespace declash::test
