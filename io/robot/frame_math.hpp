#pragma once
// Rigid transforms in double precision for the robot readers: quaternions (w, x, y, z, Hamilton
// product), the orientation forms of URDF and MJCF, and composition of body frames.

#include <array>
#include <cmath>

namespace declash::io::robot_math {

using Vec3 = std::array<double, 3>;
using Quat = std::array<double, 4>;  // w, x, y, z

inline Quat multiply(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

inline Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 scale(const Vec3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

// v rotated by unit quaternion q
inline Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u{q[1], q[2], q[3]};
  const Vec3 t = scale(cross(u, v), 2.0);
  return add(add(v, scale(t, q[0])), cross(u, t));
}

inline Quat normalized(const Quat& q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

// rotation by `angle` (radians) about the unit axis
inline Quat axis_angle(const Vec3& axis, double angle) {
  const double s = std::sin(0.5 * angle);
  return {std::cos(0.5 * angle), axis[0] * s, axis[1] * s, axis[2] * s};
}

// URDF rpy: fixed-axis roll (x), pitch (y), yaw (z): R = Rz(yaw) Ry(pitch) Rx(roll)
inline Quat from_rpy(double roll, double pitch, double yaw) {
  return multiply(axis_angle({0, 0, 1}, yaw), multiply(axis_angle({0, 1, 0}, pitch), axis_angle({1, 0, 0}, roll)));
}

// rotation matrix (rows) to quaternion (Shepperd's method), w >= 0
inline Quat from_matrix(const std::array<Vec3, 3>& m) {
  const double trace = m[0][0] + m[1][1] + m[2][2];
  Quat q;
  if (trace > 0.0) {
    const double s = 2.0 * std::sqrt(1.0 + trace);
    q = {0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s};
  } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]);
    q = {(m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s};
  } else if (m[1][1] > m[2][2]) {
    const double s = 2.0 * std::sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]);
    q = {(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]);
    q = {(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s};
  }
  if (q[0] < 0.0) q = {-q[0], -q[1], -q[2], -q[3]};
  return normalized(q);
}

// the smallest rotation taking unit `from` to unit `to`
inline Quat between(const Vec3& from, const Vec3& to) {
  const double c = dot(from, to);
  if (c < -1.0 + 1e-12) {  // opposite: half a turn about x made orthogonal to `from` (MuJoCo's for z: about x)
    Vec3 axis = sub(Vec3{1, 0, 0}, scale(from, from[0]));
    if (norm(axis) < 1e-6) axis = sub(Vec3{0, 1, 0}, scale(from, from[1]));
    axis = scale(axis, 1.0 / norm(axis));
    return {0.0, axis[0], axis[1], axis[2]};
  }
  const Vec3 a = cross(from, to);
  return normalized({1.0 + c, a[0], a[1], a[2]});
}

// A rigid transform: parent_from_child maps child coordinates into the parent's.
struct Pose {
  Vec3 pos{0, 0, 0};
  Quat rot{1, 0, 0, 0};
  Vec3 apply(const Vec3& v) const { return add(pos, rotate(rot, v)); }
};

// a_from_c = a_from_b * b_from_c
inline Pose compose(const Pose& a_from_b, const Pose& b_from_c) {
  return {a_from_b.apply(b_from_c.pos), normalized(multiply(a_from_b.rot, b_from_c.rot))};
}

}  // namespace declash::io::robot_math
