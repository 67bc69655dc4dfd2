#include "io/robot/mjcf_orientation.hpp"

#include <cmath>

namespace declash::io {

using namespace robot_math;

std::size_t mjcf_orientation_values(const std::string& form) {
  if (form == "quat" || form == "axisangle") return 4;
  if (form == "xyaxes") return 6;
  return 3;  // euler, zaxis
}

Quat mjcf_orientation(const std::string& form, const std::vector<double>& v, double angle_scale, const std::string& eulerseq,
                      const std::function<void(const std::string&)>& fail) {
  auto unit = [&](Vec3 a, const char* what) {
    const double n = norm(a);
    if (n < 1e-12) fail(form + ": the " + what + " is zero");
    return scale(a, 1.0 / n);
  };
  if (form == "quat") {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
    if (n < 1e-12) fail("quat: the quaternion is zero");
    return {v[0] / n, v[1] / n, v[2] / n, v[3] / n};
  }
  if (form == "axisangle") return axis_angle(unit({v[0], v[1], v[2]}, "axis"), v[3] * angle_scale);
  if (form == "euler") {
    // MuJoCo: lower case rotates about the moving frame's axis (post-multiply), upper case about the
    // fixed frame's (pre-multiply)
    Quat q{1, 0, 0, 0};
    for (int i = 0; i < 3; ++i) {
      const char c = eulerseq[static_cast<std::size_t>(i)];
      const int k = (c == 'x' || c == 'X') ? 0 : (c == 'y' || c == 'Y') ? 1 : 2;
      Vec3 axis{0, 0, 0};
      axis[static_cast<std::size_t>(k)] = 1.0;
      const Quat r = axis_angle(axis, v[static_cast<std::size_t>(i)] * angle_scale);
      q = (c >= 'a') ? multiply(q, r) : multiply(r, q);
    }
    return normalized(q);
  }
  if (form == "xyaxes") {
    const Vec3 x = unit({v[0], v[1], v[2]}, "x axis");
    Vec3 y{v[3], v[4], v[5]};
    y = unit(sub(y, scale(x, dot(x, y))), "y axis (orthogonalised)");
    const Vec3 z = cross(x, y);
    return from_matrix({{{x[0], y[0], z[0]}, {x[1], y[1], z[1]}, {x[2], y[2], z[2]}}});
  }
  return between({0, 0, 1}, unit({v[0], v[1], v[2]}, "z axis"));
}

}  // namespace declash::io
