// Joint-space repair in the batch kernels (engine/joint_dof.hpp): a hinge's quaternions lie on the great
// circle q = c F + s A of R^4 (F the joint's frame, A = F * (0, axis), orthonormal), so
//   - its gradient is the tangent gradient's component along the circle's tangent t = -s F + c A
//     (dE/dangle = (g . t) / 2: the axis dotted into the joint's torque), and
//   - a pose is put back on the circle and into the range by (c, s) = (F . q, A . q), normalised, moved to
//     the nearer bound of the range's arc when it lies outside.
// A ball joint with a range (a cone) keeps its free gradient and is projected into the cone: its turn from
// F clipped to the cone's angle about the same axis. A slide joint rides its chart, a hinge's circle (its
// gradient from the force on its subtree, slide_gradient). Fixed joints never move: zero gradient, and the
// frame F itself. No trigonometry: the bounds are precomputed (joint_constants), so every lane gets the
// same bits on every machine.
//
// Vectorisation (GCC 12, -O3): both are lane loops of plain arithmetic and selects per joint; the joint's
// kind is a branch outside the lane loop.

#include <cstring>

#include "engine/batch_kernels.hpp"
#include "engine/joint_dof.hpp"

namespace declash::engine::DECLASH_KERNEL_NS {
namespace {

// A hinge's circle q = c F + s A (a hinge's, or a slide's chart), its constants loaded once per joint
struct Circle {
  float f0, f1, f2, f3, a0, a1, a2, a3;
  explicit Circle(const float* h)
      : f0(h[kHingeF]), f1(h[kHingeF + 1]), f2(h[kHingeF + 2]), f3(h[kHingeF + 3]),
        a0(h[kHingeA]), a1(h[kHingeA + 1]), a2(h[kHingeA + 2]), a3(h[kHingeA + 3]) {}
};

// lane l's point on the circle and the circle's unit tangent there: (c, s) = (F . q, A . q), inv =
// 1 / |(c, s)| (0 when q is a half turn off the circle), t = (c A - s F) inv
struct CirclePoint {
  float c, s, inv, t0, t1, t2, t3;
};
inline CirclePoint circle_point(const Circle& k, const float* __restrict q, std::size_t l, std::size_t n) {
  const float q0 = q[l], q1 = q[n + l], q2 = q[2 * n + l], q3 = q[3 * n + l];
  CirclePoint p{};
  p.c = k.f0 * q0 + k.f1 * q1 + k.f2 * q2 + k.f3 * q3;
  p.s = k.a0 * q0 + k.a1 * q1 + k.a2 * q2 + k.a3 * q3;
  const float norm2 = p.c * p.c + p.s * p.s;
  p.inv = norm2 > 0.0f ? 1.0f / lane_sqrt(norm2) : 0.0f;
  p.t0 = (p.c * k.a0 - p.s * k.f0) * p.inv, p.t1 = (p.c * k.a1 - p.s * k.f1) * p.inv;
  p.t2 = (p.c * k.a2 - p.s * k.f2) * p.inv, p.t3 = (p.c * k.a3 - p.s * k.f3) * p.inv;
  return p;
}

void hinge_gradient(float* __restrict g, const float* __restrict q, const float* h, std::size_t n) {
  const Circle circle(h);
  #pragma GCC ivdep
  for (std::size_t l = 0; l < n; ++l) {
    const CirclePoint p = circle_point(circle, q, l, n);
    const float along = g[l] * p.t0 + g[n + l] * p.t1 + g[2 * n + l] * p.t2 + g[3 * n + l] * p.t3;
    g[l] = along * p.t0;
    g[n + l] = along * p.t1;
    g[2 * n + l] = along * p.t2;
    g[3 * n + l] = along * p.t3;
  }
}

void hinge_project(float* __restrict q, const float* h, const std::int32_t* __restrict mask, std::size_t n) {
  const float f0 = h[kHingeF], f1 = h[kHingeF + 1], f2 = h[kHingeF + 2], f3 = h[kHingeF + 3];
  const float a0 = h[kHingeA], a1 = h[kHingeA + 1], a2 = h[kHingeA + 2], a3 = h[kHingeA + 3];
  const float cm = h[kHingeCentre], sm = h[kHingeCentre + 1], cos_half_width = h[kHingeCosHalfWidth];
  const float cl = h[kHingeLower], sl = h[kHingeLower + 1], cu = h[kHingeUpper], su = h[kHingeUpper + 1];
  const bool limited = h[kHingeLimited] != 0.0f;
  #pragma GCC ivdep
  for (std::size_t l = 0; l < n; ++l) {
    const float q0 = q[l], q1 = q[n + l], q2 = q[2 * n + l], q3 = q[3 * n + l];
    float c = f0 * q0 + f1 * q1 + f2 * q2 + f3 * q3;
    float s = a0 * q0 + a1 * q1 + a2 * q2 + a3 * q3;
    const float norm2 = c * c + s * s;
    // a pose a half turn off the circle has no nearest point on it: take the frame itself
    const bool degenerate = !(norm2 > 0.0f);
    const float inv = degenerate ? 0.0f : 1.0f / lane_sqrt(norm2);
    c = degenerate ? 1.0f : c * inv;
    s = degenerate ? 0.0f : s * inv;
    if (limited) {
      // q and -q are one rotation: compare the range with whichever sign lies nearer its centre
      const float along_centre = c * cm + s * sm;
      const float sign = along_centre < 0.0f ? -1.0f : 1.0f;
      const float cc = sign * c, ss = sign * s;
      const bool outside = sign * along_centre < cos_half_width;
      const bool above = (ss * cm - cc * sm) > 0.0f;  // past the centre towards the upper bound
      const float bc = above ? cu : cl, bs = above ? su : sl;
      c = outside ? sign * bc : c;
      s = outside ? sign * bs : s;
    }
    const std::int32_t on = mask[l];
    q[l] = lane_select(on, c * f0 + s * a0, q0);
    q[n + l] = lane_select(on, c * f1 + s * a1, q1);
    q[2 * n + l] = lane_select(on, c * f2 + s * a2, q2);
    q[3 * n + l] = lane_select(on, c * f3 + s * a3, q3);
  }
}

// A slide on its chart (engine/joint_dof.hpp): moving q along the circle's unit tangent t = c A - s F
// ((c, s) = (F . q, A . q) normalised) moves the position L (A . q) / (F . q) at L / c^2 per unit, so the
// gradient is dE/ds L / c^2 t, dE/ds = (R_p F axis) . F_j with F_j the force on the joint's subtree.
void slide_gradient(float* __restrict g, const float* __restrict q, const float* h,
                    const float* __restrict parent_rotation, const float* __restrict force_sum, std::size_t n) {
  const Circle circle(h);
  const float dx = h[kSlideDirection], dy = h[kSlideDirection + 1], dz = h[kSlideDirection + 2];  // L F axis
  #pragma GCC ivdep
  for (std::size_t l = 0; l < n; ++l) {
    const CirclePoint p = circle_point(circle, q, l, n);
    // the direction in the root's frame, R_p (L F axis), R_p row-major
    const float wx = parent_rotation[0 * n + l] * dx + parent_rotation[1 * n + l] * dy + parent_rotation[2 * n + l] * dz;
    const float wy = parent_rotation[3 * n + l] * dx + parent_rotation[4 * n + l] * dy + parent_rotation[5 * n + l] * dz;
    const float wz = parent_rotation[6 * n + l] * dx + parent_rotation[7 * n + l] * dy + parent_rotation[8 * n + l] * dz;
    const float pull = wx * force_sum[l] + wy * force_sum[n + l] + wz * force_sum[2 * n + l];
    const float cosine = p.c * p.inv;
    const float cos2 = cosine * cosine;
    const float along = cos2 > 0.0f ? pull / cos2 : 0.0f;
    g[l] = along * p.t0;
    g[n + l] = along * p.t1;
    g[2 * n + l] = along * p.t2;
    g[3 * n + l] = along * p.t3;
  }
}

// cone: a ball joint within its range (engine/joint_dof.cpp's project_to_cone, the same float arithmetic)
void cone_project(float* __restrict q, const float* h, const std::int32_t* __restrict mask, std::size_t n) {
  const float f0 = h[kConeF], f1 = h[kConeF + 1], f2 = h[kConeF + 2], f3 = h[kConeF + 3];
  const float ch = h[kConeCosHalf], sh = h[kConeSinHalf];
  #pragma GCC ivdep
  for (std::size_t l = 0; l < n; ++l) {
    const float q0 = q[l], q1 = q[n + l], q2 = q[2 * n + l], q3 = q[3 * n + l];
    const float r0 = f0 * q0 + f1 * q1 + f2 * q2 + f3 * q3;
    const float r1 = f0 * q1 - q0 * f1 - (f2 * q3 - f3 * q2);
    const float r2 = f0 * q2 - q0 * f2 - (f3 * q1 - f1 * q3);
    const float r3 = f0 * q3 - q0 * f3 - (f1 * q2 - f2 * q1);
    const float sign = r0 < 0.0f ? -1.0f : 1.0f;
    const float nv2 = r1 * r1 + r2 * r2 + r3 * r3;
    const float norm = lane_sqrt(r0 * r0 + nv2);
    // outside implies nv2 > 0 (a pose with no axis is its frame's, inside every cone)
    const std::int32_t outside = (sign * r0 < ch * norm) ? mask[l] : 0;
    const float scale = outside != 0 ? sh / lane_sqrt(nv2) : 0.0f;
    const float p0 = sign * ch, p1 = r1 * scale, p2 = r2 * scale, p3 = r3 * scale;
    q[l] = lane_select(outside, f0 * p0 - (f1 * p1 + f2 * p2 + f3 * p3), q0);
    q[n + l] = lane_select(outside, f0 * p1 + p0 * f1 + (f2 * p3 - f3 * p2), q1);
    q[2 * n + l] = lane_select(outside, f0 * p2 + p0 * f2 + (f3 * p1 - f1 * p3), q2);
    q[3 * n + l] = lane_select(outside, f0 * p3 + p0 * f3 + (f1 * p2 - f2 * p1), q3);
  }
}

void fixed_project(float* __restrict q, const float* h, const std::int32_t* __restrict mask, std::size_t n) {
  for (std::size_t k = 0; k < 4; ++k) {
    const float f = h[kHingeF + k];
    for (std::size_t l = 0; l < n; ++l) q[k * n + l] = lane_select(mask[l], f, q[k * n + l]);
  }
}

}  // namespace

void constrain_gradient(const BatchModel& model, BatchState& state) {
  if (model.joint_motion == nullptr) return;
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  for (int j = 1; j < model.num_joints; ++j) {
    float* g = state.gradient + static_cast<std::size_t>(j) * 4 * n;
    switch (model.joint_motion[j]) {
      case kMotionHinge:
        hinge_gradient(g, state.local_q + static_cast<std::size_t>(j) * 4 * n, model.joint_constants + j * kJointFloats, n);
        break;
      case kMotionNone: std::memset(g, 0, 4 * n * sizeof(float)); break;
      case kMotionSlide: {
        // the force sums are whole here: energy_gradient's backward sweep has run
        const std::size_t p = static_cast<std::size_t>(model.joint_parent[j]);
        slide_gradient(g, state.local_q + static_cast<std::size_t>(j) * 4 * n, model.joint_constants + j * kJointFloats,
                       state.world_rotation + p * 9 * n, state.force + static_cast<std::size_t>(j) * 3 * n, n);
        break;
      }
      default: break;
    }
  }
}

void project_joints(const BatchModel& model, BatchState& state, const std::int32_t* mask) {
  if (model.joint_motion == nullptr) return;
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  for (int j = 1; j < model.num_joints; ++j) {
    float* q = state.local_q + static_cast<std::size_t>(j) * 4 * n;
    const float* h = model.joint_constants + j * kJointFloats;
    switch (model.joint_motion[j]) {
      case kMotionHinge:
      case kMotionSlide: hinge_project(q, h, mask, n); break;  // a slide's chart is a hinge's circle
      case kMotionCone: cone_project(q, h, mask, n); break;
      case kMotionNone: fixed_project(q, h, mask, n); break;
      default: break;
    }
  }
}

}  // namespace declash::engine::DECLASH_KERNEL_NS
