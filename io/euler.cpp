#include "io/euler.hpp"

#include <cmath>
#include <numbers>

namespace declash::io {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

Eigen::Quaterniond axis_rotation(Axis axis, double degrees) {
  const double half = 0.5 * degrees * kRadPerDeg;
  Eigen::Quaterniond q(std::cos(half), 0.0, 0.0, 0.0);
  q.coeffs()[static_cast<int>(axis)] = std::sin(half);  // Eigen's coeffs() are (x, y, z, w)
  return q;
}

}  // namespace

Eigen::Quaterniond compose_euler_degrees(const Axis* axes, const double* degrees, std::size_t n) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (std::size_t k = 0; k < n; ++k) q = q * axis_rotation(axes[k], degrees[k]);
  q.normalize();
  // one sign for the same rotation, so identical files give identical quaternions
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

Eigen::Vector3d decompose_zyx_degrees(const Eigen::Quaterniond& q) {
  // R = Rz(a) Ry(b) Rx(c) has R20 = -sin b, R21 = cos b sin c, R22 = cos b cos c,
  // R10 = sin a cos b, R00 = cos a cos b
  const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
  const double cos_b = std::hypot(r(0, 0), r(1, 0));
  const double b = std::atan2(-r(2, 0), cos_b);
  double a = 0.0;
  double c = 0.0;
  if (cos_b > 1e-12) {
    a = std::atan2(r(1, 0), r(0, 0));
    c = std::atan2(r(2, 1), r(2, 2));
  } else {
    // gimbal lock: only a - c (or a + c) is defined; with c = 0, R01 = -sin a and R11 = cos a
    a = std::atan2(-r(0, 1), r(1, 1));
  }
  return {a / kRadPerDeg, b / kRadPerDeg, c / kRadPerDeg};
}

}  // namespace declash::io
