#include "engine/joint_dof.hpp"

#include <algorithm>
#include <cmath>

namespace declash::engine {
namespace {

using Quat = std::array<double, 4>;  // w, x, y, z

Quat multiply(const Quat& a, const Quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

Quat widen(const std::array<float, 4>& q) { return {q[0], q[1], q[2], q[3]}; }

Quat conjugate(const std::array<float, 4>& q) { return {q[0], -double(q[1]), -double(q[2]), -double(q[3])}; }

std::array<double, 3> widen(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

double norm2(const Quat& q) { return q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]; }

std::string label(const std::vector<std::string>& names, std::size_t j) {
  std::string text = "joint " + std::to_string(j);
  if (j < names.size()) text += " (" + names[j] + ")";
  return text;
}

bool is_unit(double norm2) { return std::abs(norm2 - 1.0) <= 1e-4; }

// A ball joint's pose put into its cone (engine/joint_constraints_batch.cpp's cone_project, one lane, the
// same float arithmetic): r = F^-1 q; when r turns further than the cone allows, its angle is set to the
// cone's and its axis kept, on q's side of the hemisphere; then q = F r. A pose inside is left as it is.
void project_to_cone(const float* h, float* q) {
  const float f0 = h[kConeF], f1 = h[kConeF + 1], f2 = h[kConeF + 2], f3 = h[kConeF + 3];
  const float ch = h[kConeCosHalf], sh = h[kConeSinHalf];
  const float q0 = q[0], q1 = q[1], q2 = q[2], q3 = q[3];
  const float r0 = f0 * q0 + f1 * q1 + f2 * q2 + f3 * q3;
  const float r1 = f0 * q1 - q0 * f1 - (f2 * q3 - f3 * q2);
  const float r2 = f0 * q2 - q0 * f2 - (f3 * q1 - f1 * q3);
  const float r3 = f0 * q3 - q0 * f3 - (f1 * q2 - f2 * q1);
  const float sign = r0 < 0.0f ? -1.0f : 1.0f;
  const float nv2 = r1 * r1 + r2 * r2 + r3 * r3;
  const float norm = std::sqrt(r0 * r0 + nv2);
  if (!(sign * r0 < ch * norm)) return;
  const float scale = sh / std::sqrt(nv2);
  const float p0 = sign * ch, p1 = r1 * scale, p2 = r2 * scale, p3 = r3 * scale;
  q[0] = f0 * p0 - (f1 * p1 + f2 * p2 + f3 * p3);
  q[1] = f0 * p1 + p0 * f1 + (f2 * p3 - f3 * p2);
  q[2] = f0 * p2 + p0 * f2 + (f3 * p1 - f1 * p3);
  q[3] = f0 * p3 + p0 * f3 + (f1 * p2 - f2 * p1);
}

}  // namespace

const char* dof_type_name(DofType type) {
  switch (type) {
    case DofType::ball: return "ball";
    case DofType::hinge: return "hinge";
    case DofType::slide: return "slide";
    case DofType::fixed: return "fixed";
    case DofType::free: return "free";
  }
  return "?";
}

std::optional<DofType> parse_dof_type(std::string_view name) {
  for (DofType t : {DofType::ball, DofType::hinge, DofType::slide, DofType::fixed, DofType::free})
    if (name == dof_type_name(t)) return t;
  return std::nullopt;
}

int coordinate_count(DofType type) {
  switch (type) {
    case DofType::hinge:
    case DofType::slide: return 1;
    case DofType::ball: return 4;
    case DofType::fixed:
    case DofType::free: return 0;
  }
  return 0;
}

std::vector<int> coordinate_offsets(const std::vector<JointDof>& dofs, int* total) {
  std::vector<int> offsets(dofs.size());
  int next = 0;
  for (std::size_t j = 0; j < dofs.size(); ++j) {
    offsets[j] = next;
    if (j > 0) next += coordinate_count(dofs[j].type);  // the root's pose is stored apart
  }
  if (total != nullptr) *total = next;
  return offsets;
}

std::string validate_joint_dofs(const std::vector<JointDof>& dofs, const std::vector<std::string>& joint_name) {
  if (dofs.empty()) return {};
  if (dofs.size() != joint_name.size())
    return "expected " + std::to_string(joint_name.size()) + " joint types, got " + std::to_string(dofs.size());
  if (dofs[0].type != DofType::free && dofs[0].type != DofType::ball)
    return label(joint_name, 0) + ": the root must be a free joint, got " + dof_type_name(dofs[0].type);
  for (std::size_t j = 0; j < dofs.size(); ++j) {
    const JointDof& d = dofs[j];
    if (j > 0 && d.type == DofType::free) return label(joint_name, j) + ": only the root may be a free joint";
    const double f2 = norm2(widen(d.frame));
    if (!std::isfinite(f2) || !is_unit(f2)) return label(joint_name, j) + ": the joint frame is not a unit quaternion";
    if (d.type == DofType::hinge || d.type == DofType::slide) {
      const std::array<double, 3> a = widen(d.axis);
      const double a2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
      if (!std::isfinite(a2) || !is_unit(a2))
        return label(joint_name, j) + ": " + dof_type_name(d.type) + " axis is not a unit vector";
    }
    if (std::isnan(d.lower) || std::isnan(d.upper) || d.lower > d.upper)
      return label(joint_name, j) + ": range [" + std::to_string(d.lower) + ", " + std::to_string(d.upper) +
             "] is empty or not a number";
    if (d.type == DofType::ball && d.limited() && !(d.lower == 0.0f && d.upper > 0.0f))
      return label(joint_name, j) + ": a ball joint's range is [0, largest angle], got [" + std::to_string(d.lower) +
             ", " + std::to_string(d.upper) + "]";
  }
  return {};
}

std::array<double, 4> joint_local_rotation(const JointDof& dof, const double* coords) {
  const Quat frame = widen(dof.frame);
  switch (dof.type) {
    case DofType::hinge: {
      const double half = 0.5 * coords[0];
      const double s = std::sin(half);
      const std::array<double, 3> a = widen(dof.axis);
      return multiply(frame, {std::cos(half), s * a[0], s * a[1], s * a[2]});
    }
    case DofType::ball: {
      const double n = std::sqrt(coords[0] * coords[0] + coords[1] * coords[1] + coords[2] * coords[2] + coords[3] * coords[3]);
      return multiply(frame, {coords[0] / n, coords[1] / n, coords[2] / n, coords[3] / n});
    }
    case DofType::slide:
    case DofType::fixed:
    case DofType::free: return frame;
  }
  return frame;
}

void joint_coordinates(const JointDof& dof, const float* local, const double* hint, double* coords) {
  const Quat r = multiply(conjugate(dof.frame), {local[0], local[1], local[2], local[3]});
  switch (dof.type) {
    case DofType::hinge: {
      const std::array<double, 3> a = widen(dof.axis);
      const double along = r[1] * a[0] + r[2] * a[1] + r[3] * a[2];
      double angle = 2.0 * std::atan2(along, r[0]);  // in (-2 pi, 2 pi]
      const double pi = 3.14159265358979323846;
      const double target = hint != nullptr ? *hint : 0.0;
      angle += 2.0 * pi * std::round((target - angle) / (2.0 * pi));
      coords[0] = angle;
      return;
    }
    case DofType::ball: {
      double sign = r[0] < 0.0 ? -1.0 : 1.0;
      if (hint != nullptr)
        sign = (r[0] * hint[0] + r[1] * hint[1] + r[2] * hint[2] + r[3] * hint[3]) < 0.0 ? -1.0 : 1.0;
      for (int k = 0; k < 4; ++k) coords[k] = sign * r[k];
      return;
    }
    case DofType::slide: coords[0] = hint != nullptr ? *hint : 0.0; return;
    case DofType::fixed:
    case DofType::free: return;
  }
}

std::array<double, 4> slide_chart_rotation(const JointDof& dof, double position) {
  const double psi = std::atan(std::clamp(position, -kSlideChartReach, kSlideChartReach) / kSlideChartLength);
  const double s = std::sin(psi);
  const std::array<double, 3> a = widen(dof.axis);
  return multiply(widen(dof.frame), {std::cos(psi), s * a[0], s * a[1], s * a[2]});
}

double slide_chart_position(const JointDof& dof, const float* q) {
  const Quat f = widen(dof.frame);
  const std::array<double, 3> a = widen(dof.axis);
  const Quat along = multiply(f, {0.0, a[0], a[1], a[2]});
  double c = 0.0, s = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    c += f[k] * double(q[k]);
    s += along[k] * double(q[k]);
  }
  return kSlideChartLength * s / c;
}

bool ball_has_cone(const JointDof& dof) {
  return dof.type == DofType::ball && dof.lower == 0.0f && dof.upper > 0.0f && double(dof.upper) < 3.14159265358979323846;
}

JointMotion joint_motion(const JointDof& dof) {
  switch (dof.type) {
    case DofType::ball: return ball_has_cone(dof) ? kMotionCone : kMotionFree;
    case DofType::free: return kMotionFree;
    case DofType::hinge: return kMotionHinge;
    case DofType::slide: return kMotionSlide;
    case DofType::fixed: return kMotionNone;
  }
  return kMotionFree;
}

void joint_constants(const JointDof& dof, float* out) {
  for (int k = 0; k < kJointFloats; ++k) out[k] = 0.0f;
  const Quat frame = widen(dof.frame);
  const std::array<double, 3> a = widen(dof.axis);
  const Quat along = multiply(frame, {0.0, a[0], a[1], a[2]});
  for (int k = 0; k < 4; ++k) {
    out[kHingeF + k] = dof.frame[static_cast<std::size_t>(k)];
    out[kHingeA + k] = static_cast<float>(along[static_cast<std::size_t>(k)]);
  }
  if (ball_has_cone(dof)) {
    out[kConeCosHalf] = static_cast<float>(std::cos(0.5 * double(dof.upper)));
    out[kConeSinHalf] = static_cast<float>(std::sin(0.5 * double(dof.upper)));
    return;
  }
  double lower = dof.lower, upper = dof.upper;  // a hinge's angle range, in radians
  if (dof.type == DofType::slide) {
    // its chart's arc, psi = atan(s / L) as a hinge's half-angle, always narrower than a half turn
    auto chart_angle = [](double s) {
      return 2.0 * std::atan(std::clamp(s, -kSlideChartReach, kSlideChartReach) / kSlideChartLength);
    };
    lower = chart_angle(lower);
    upper = chart_angle(upper);
    const Quat direction = multiply(multiply(frame, {0.0, a[0], a[1], a[2]}), conjugate(dof.frame));
    for (int k = 0; k < 3; ++k)
      out[kSlideDirection + k] = static_cast<float>(kSlideChartLength * direction[static_cast<std::size_t>(k + 1)]);
  }
  const double turn = 2.0 * 3.14159265358979323846;
  const bool limited = std::isfinite(lower) && std::isfinite(upper) && upper - lower < turn;
  if (!limited) return;
  // in half-angles (the quaternion's own angle): centre m and half-width h of [lower, upper] / 2
  const double lo = 0.5 * lower, hi = 0.5 * upper;
  const double m = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  out[kHingeCentre] = static_cast<float>(std::cos(m));
  out[kHingeCentre + 1] = static_cast<float>(std::sin(m));
  out[kHingeCosHalfWidth] = static_cast<float>(std::cos(h));
  out[kHingeLower] = static_cast<float>(std::cos(lo));
  out[kHingeLower + 1] = static_cast<float>(std::sin(lo));
  out[kHingeUpper] = static_cast<float>(std::cos(hi));
  out[kHingeUpper + 1] = static_cast<float>(std::sin(hi));
  out[kHingeLimited] = 1.0f;
}

void project_frame_to_joints(int joints, const std::int32_t* motion, const float* constants, float* frame) {
  for (int j = 1; j < joints; ++j) {
    const float* h = constants + j * kJointFloats;
    float* q = frame + 4 * j;
    if (motion[j] == kMotionNone) {
      for (int k = 0; k < 4; ++k) q[k] = h[kHingeF + k];
      continue;
    }
    if (motion[j] == kMotionCone) {
      project_to_cone(h, q);
      continue;
    }
    if (motion[j] != kMotionHinge && motion[j] != kMotionSlide) continue;
    float c = h[kHingeF] * q[0] + h[kHingeF + 1] * q[1] + h[kHingeF + 2] * q[2] + h[kHingeF + 3] * q[3];
    float s = h[kHingeA] * q[0] + h[kHingeA + 1] * q[1] + h[kHingeA + 2] * q[2] + h[kHingeA + 3] * q[3];
    const float norm2 = c * c + s * s;
    const bool degenerate = !(norm2 > 0.0f);
    const float inv = degenerate ? 0.0f : 1.0f / std::sqrt(norm2);
    c = degenerate ? 1.0f : c * inv;
    s = degenerate ? 0.0f : s * inv;
    if (h[kHingeLimited] != 0.0f) {
      const float cm = h[kHingeCentre], sm = h[kHingeCentre + 1];
      const float along_centre = c * cm + s * sm;
      const float sign = along_centre < 0.0f ? -1.0f : 1.0f;
      const float cc = sign * c, ss = sign * s;
      if (sign * along_centre < h[kHingeCosHalfWidth]) {
        const bool above = (ss * cm - cc * sm) > 0.0f;
        c = sign * (above ? h[kHingeUpper] : h[kHingeLower]);
        s = sign * (above ? h[kHingeUpper + 1] : h[kHingeLower + 1]);
      }
    }
    for (int k = 0; k < 4; ++k) q[k] = c * h[kHingeF + k] + s * h[kHingeA + k];
  }
}

void refresh_coordinates(const std::vector<JointDof>& dofs, const std::vector<int>& offsets, const float* local_rotation,
                         double* coords) {
  for (std::size_t j = 1; j < dofs.size(); ++j) {
    if (coordinate_count(dofs[j].type) == 0) continue;
    double* c = coords + offsets[j];
    double hint[4] = {c[0], 0.0, 0.0, 0.0};
    if (dofs[j].type == DofType::ball)
      for (int k = 1; k < 4; ++k) hint[k] = c[k];
    joint_coordinates(dofs[j], local_rotation + 4 * j, hint, c);
  }
}

}  // namespace declash::engine
