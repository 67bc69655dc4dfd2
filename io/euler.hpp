#pragma once
// Euler angle channels as BVH writes them: angles in degrees about the parent-frame axes, composed
// in the order listed, so "Zrotation Xrotation Yrotation" is R = Rz * Rx * Ry (each R a right-handed
// rotation about a fixed axis; equivalently intrinsic rotations applied left to right).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>

namespace declash::io {

enum class Axis : std::uint8_t { x = 0, y = 1, z = 2 };

// R = R(axes[0], degrees[0]) * R(axes[1], degrees[1]) * ... for n angles (n = 0 gives identity).
// The result is a unit quaternion (w, x, y, z) with w >= 0.
Eigen::Quaterniond compose_euler_degrees(const Axis* axes, const double* degrees, std::size_t n);

// Angles (z, y, x) in degrees with R(q) = Rz * Ry * Rx, y in [-90, 90], z and x in [-180, 180].
// q need not be exactly unit (it is normalised). At gimbal lock (y = +-90) x is set to 0.
Eigen::Vector3d decompose_zyx_degrees(const Eigen::Quaterniond& q);

// Angles for three distinct axes (any of the six orders) with R(q) = R(axes[0], a0) R(axes[1], a1)
// R(axes[2], a2), chosen among the two solutions and their 360-degree turns as the one nearest `near`
// (a neighbouring frame's or the file's own values), so a rewritten channel does not jump. q need not
// be unit. At gimbal lock only a sum or difference of a0 and a2 is defined; a2 is then kept nearest.
Eigen::Vector3d decompose_euler_degrees(const Eigen::Quaterniond& q, const Axis axes[3], const Eigen::Vector3d& near);

}  // namespace declash::io
