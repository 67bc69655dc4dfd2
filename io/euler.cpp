#include "io/euler.hpp"

#include <algorithm>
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

namespace {

// value + k * 360 nearest to target
double nearest_turn(double value, double target) { return value + 360.0 * std::round((target - value) / 360.0); }

}  // namespace

Eigen::Vector3d decompose_euler_degrees(const Eigen::Quaterniond& q, const Axis axes[3], const Eigen::Vector3d& near) {
  const int i = static_cast<int>(axes[0]), j = static_cast<int>(axes[1]), k = static_cast<int>(axes[2]);
  // R = Ri(a) Rj(b) Rk(c); s = +1 for the cyclic orders (XYZ, YZX, ZXY), -1 for the others. Then
  // M(i,k) = s sin b, M(j,k) = -s sin a cos b, M(k,k) = cos a cos b, M(i,j) = -s cos b sin c, M(i,i) = cos b cos c
  const double s = (j == (i + 1) % 3) ? 1.0 : -1.0;
  const Eigen::Matrix3d m = q.normalized().toRotationMatrix();
  const double sin_b = std::clamp(s * m(i, k), -1.0, 1.0);
  const double cos_b = std::hypot(m(i, i), m(i, j));
  double a = 0.0, c = 0.0;
  const double b = std::atan2(sin_b, cos_b);
  if (cos_b > 1e-9) {
    a = std::atan2(-s * m(j, k), m(k, k));
    c = std::atan2(-s * m(i, j), m(i, i));
  } else {
    // gimbal lock: keep c as near wants it and solve a from the rotation that is left, Ri(a) Rj(b) = M Rk(-c)
    c = near[2] * kRadPerDeg;
    Eigen::Quaterniond rest = q.normalized() * Eigen::Quaterniond(Eigen::AngleAxisd(-c, Eigen::Vector3d::Unit(k)));
    rest = rest * Eigen::Quaterniond(Eigen::AngleAxisd(-b, Eigen::Vector3d::Unit(j)));
    const Eigen::Matrix3d r = rest.toRotationMatrix();  // now Ri(a): a rotation about axis i only
    const int u = (i + 1) % 3, v = (i + 2) % 3;
    a = std::atan2(r(v, u), r(u, u));
  }
  auto fitted = [&](double x, double y, double z) {
    return Eigen::Vector3d(nearest_turn(x, near[0]), nearest_turn(y, near[1]), nearest_turn(z, near[2]));
  };
  const Eigen::Vector3d first = fitted(a / kRadPerDeg, b / kRadPerDeg, c / kRadPerDeg);
  // the other solution of the same rotation: (a + 180, 180 - b, c + 180)
  const Eigen::Vector3d second = fitted(a / kRadPerDeg + 180.0, 180.0 - b / kRadPerDeg, c / kRadPerDeg + 180.0);
  return (second - near).squaredNorm() < (first - near).squaredNorm() ? second : first;
}

}  // namespace declash::io
