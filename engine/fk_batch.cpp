// Batched gather / scatter and forward kinematics over [joint][component][lane] columns.
//
// FK relative to the root: R_0 = I, x_0 = 0, then parents first
//   R_j = R_p R(q_j / |q_j|),   x_j = x_p + R_p t_j,
// with R(u) the rotation matrix of a unit quaternion u written as Eigen's toRotationMatrix does.
// Normalising inside R keeps every quaternion inside the validity tolerance a rigid rotation, as the
// scalar reference does. A slide joint's slot holds its chart (engine/joint_dof.hpp): fk_slide_joint.
// E is invariant to the root's pose (DESIGN §1.6), so dropping it changes no
// energy, and keeps float32 precise however far the actor walks.
//
// Vectorisation (GCC 12, -O3, checked with -fopt-info-vec-optimized / -missed on this TU):
// fk_joint's lane loop is vectorised (8 lanes with -march=x86-64-v3, 4 with baseline SSE2), its one
// division included (-fno-math-errno). gather/scatter transpose 4x4 blocks (4 frames x wxyz of one
// joint) with Float4 shuffles (engine/simd.hpp); gather's validity test is a vectorised lane loop over
// the columns, and only the lanes it flags take the scalar per-quaternion rule.

#include <cstring>

#include "engine/batch_kernels.hpp"
#include "engine/joint_dof.hpp"

namespace declash::engine::DECLASH_KERNEL_NS {
namespace {

// lane f of a child joint: x = x_p + R_p t (t per lane) and R = R_p L, R_p and the parent's x read from
// their columns (`n` apart), L row-major
inline void store_child(const float* __restrict parent_rotation, const float* __restrict parent_position,
                        float tx, float ty, float tz, const float (&l)[9], float* __restrict rotation,
                        float* __restrict position, std::size_t f, std::size_t n) {
  const float p00 = parent_rotation[0 * n + f], p01 = parent_rotation[1 * n + f], p02 = parent_rotation[2 * n + f];
  const float p10 = parent_rotation[3 * n + f], p11 = parent_rotation[4 * n + f], p12 = parent_rotation[5 * n + f];
  const float p20 = parent_rotation[6 * n + f], p21 = parent_rotation[7 * n + f], p22 = parent_rotation[8 * n + f];

  // x_j = x_p + R_p t_j
  position[0 * n + f] = parent_position[0 * n + f] + (p00 * tx + p01 * ty + p02 * tz);
  position[1 * n + f] = parent_position[1 * n + f] + (p10 * tx + p11 * ty + p12 * tz);
  position[2 * n + f] = parent_position[2 * n + f] + (p20 * tx + p21 * ty + p22 * tz);

  // R_j = R_p L
  rotation[0 * n + f] = p00 * l[0] + p01 * l[3] + p02 * l[6];
  rotation[1 * n + f] = p00 * l[1] + p01 * l[4] + p02 * l[7];
  rotation[2 * n + f] = p00 * l[2] + p01 * l[5] + p02 * l[8];
  rotation[3 * n + f] = p10 * l[0] + p11 * l[3] + p12 * l[6];
  rotation[4 * n + f] = p10 * l[1] + p11 * l[4] + p12 * l[7];
  rotation[5 * n + f] = p10 * l[2] + p11 * l[5] + p12 * l[8];
  rotation[6 * n + f] = p20 * l[0] + p21 * l[3] + p22 * l[6];
  rotation[7 * n + f] = p20 * l[1] + p21 * l[4] + p22 * l[7];
  rotation[8 * n + f] = p20 * l[2] + p21 * l[5] + p22 * l[8];
}

// the rotation matrix (row-major) of q / |q|, Eigen's toRotationMatrix of the unit quaternion, with the
// normalisation folded into the factor 2 / |q|^2: no square root
inline void rotation_matrix(float w, float x, float y, float z, float (&l)[9]) {
  const float scale = 2.0f / (w * w + x * x + y * y + z * z);
  const float x2 = scale * x, y2 = scale * y, z2 = scale * z;
  const float wx = x2 * w, wy = y2 * w, wz = z2 * w;
  const float xx = x2 * x, xy = y2 * x, xz = z2 * x;
  const float yy = y2 * y, yz = z2 * y, zz = z2 * z;
  l[0] = 1.0f - (yy + zz), l[1] = xy - wz, l[2] = xz + wy;
  l[3] = xy + wz, l[4] = 1.0f - (xx + zz), l[5] = yz - wx;
  l[6] = xz - wy, l[7] = yz + wx, l[8] = 1.0f - (xx + yy);
}

// one joint's rotation and position for every lane, from its parent's; columns are `lanes` apart
void fk_joint(const float* __restrict q, const float* __restrict parent_rotation,
              const float* __restrict parent_position, float tx, float ty, float tz,
              float* __restrict rotation, float* __restrict position, int lanes) {
  const std::size_t n = static_cast<std::size_t>(lanes);
  const float* qw = q;
  const float* qx = q + n;
  const float* qy = q + 2 * n;
  const float* qz = q + 3 * n;
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t f = 0; f < n; ++f) {
    float l[9];
    rotation_matrix(qw[f], qx[f], qy[f], qz[f], l);
    store_child(parent_rotation, parent_position, tx, ty, tz, l, rotation, position, f, n);
  }
}

// A slide joint (engine/joint_dof.hpp) for every lane: R_j = R_p F, x_j = x_p + R_p (t_j + s F axis) with
// s = L (A . q) / (F . q) read off the slot's chart quaternion q (h: the joint's constants)
void fk_slide_joint(const float* __restrict q, const float* h, const float* __restrict parent_rotation,
                    const float* __restrict parent_position, float tx, float ty, float tz,
                    float* __restrict rotation, float* __restrict position, int lanes) {
  const std::size_t n = static_cast<std::size_t>(lanes);
  const float f0 = h[kHingeF], f1 = h[kHingeF + 1], f2 = h[kHingeF + 2], f3 = h[kHingeF + 3];
  const float a0 = h[kHingeA], a1 = h[kHingeA + 1], a2 = h[kHingeA + 2], a3 = h[kHingeA + 3];
  const float dx = h[kSlideDirection], dy = h[kSlideDirection + 1], dz = h[kSlideDirection + 2];
  float l[9];
  rotation_matrix(f0, f1, f2, f3, l);
  // a chart quaternion within its reach has |F . q| >= cos(atan(100)) ~ 0.01; this only keeps a stray
  // lane (an invalid frame's identity) finite
  constexpr float kLeastCos = 1e-3f;
  const float* qw = q;
  const float* qx = q + n;
  const float* qy = q + 2 * n;
  const float* qz = q + 3 * n;
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t f = 0; f < n; ++f) {
    const float c = f0 * qw[f] + f1 * qx[f] + f2 * qy[f] + f3 * qz[f];
    const float s = a0 * qw[f] + a1 * qx[f] + a2 * qy[f] + a3 * qz[f];
    const float safe = c >= 0.0f ? lane_max(c, kLeastCos) : lane_min(c, -kLeastCos);
    const float travel = s / safe;
    store_child(parent_rotation, parent_position, tx + travel * dx, ty + travel * dy, tz + travel * dz, l, rotation,
                position, f, n);
  }
}

// the validity rule of one quaternion (DESIGN §3): finite, and |q| within [1 - tol, 1 + tol];
// with renormalize a finite nonzero one outside the band is normalised. Returns false if invalid.
bool accept_quaternion(const BatchModel& model, float q[4], bool& renormalized) {
  if (!(lane_isfinite(q[0]) && lane_isfinite(q[1]) && lane_isfinite(q[2]) && lane_isfinite(q[3]))) return false;
  const float norm2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  const float norm = lane_sqrt(norm2);
  const float tol = model.quat_norm_tolerance;
  if (norm >= 1.0f - tol && norm <= 1.0f + tol) return true;
  // zero, or so large that |q|^2 overflows: nothing to normalise
  if (!model.renormalize || !(norm2 > 0.0f) || !lane_isfinite(norm2)) return false;
  for (int c = 0; c < 4; ++c) q[c] /= norm;
  renormalized = true;
  return true;
}

void set_identity_lane(BatchState& state, int joints, std::size_t f) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  for (int j = 0; j < joints; ++j) {
    float* q = state.local_q + static_cast<std::size_t>(j) * 4 * n;
    q[f] = 1.0f;
    q[n + f] = 0.0f;
    q[2 * n + f] = 0.0f;
    q[3 * n + f] = 0.0f;
  }
}

}  // namespace

// gather_frames (Xyzw false) and gather_frames_xyzw: frames stored (x, y, z, w) give the same columns,
// the order applied where the transpose's rows (or a rare lane's components) are stored
template <bool Xyzw>
void gather_in_order(const BatchModel& model, BatchState& state, const float* rotations,
                     const std::int64_t* frame_index, int count) {
  // where the engine's component c (w, x, y, z) lies in a stored quaternion
  constexpr auto at = [](std::size_t c) { return Xyzw ? (c + 3) % 4 : c; };
  const int joints = model.num_joints;
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const std::size_t used = static_cast<std::size_t>(count);
  const std::size_t frame_floats = static_cast<std::size_t>(joints) * 4;
  auto source = [&](std::size_t f) {
    return rotations + (frame_index ? static_cast<std::size_t>(frame_index[f]) : f) * frame_floats;
  };

  // transpose, four frames at a time: one joint of four frames is a 4x4 block (frames x wxyz)
  const std::size_t blocked = used / 4 * 4;
  for (std::size_t f = 0; f < blocked; f += 4) {
    const float* in[4] = {source(f), source(f + 1), source(f + 2), source(f + 3)};
    for (std::size_t j = 0; j < static_cast<std::size_t>(joints); ++j) {
      Float4 block[4] = {load4(in[0] + 4 * j), load4(in[1] + 4 * j), load4(in[2] + 4 * j), load4(in[3] + 4 * j)};
      transpose4(block);
      float* column = state.local_q + j * 4 * n + f;
      for (std::size_t c = 0; c < 4; ++c) store4(column + c * n, block[at(c)]);
    }
  }
  for (std::size_t f = blocked; f < used; ++f) {
    const float* in = source(f);
    for (std::size_t j = 0; j < static_cast<std::size_t>(joints); ++j)
      for (std::size_t c = 0; c < 4; ++c) state.local_q[(j * 4 + c) * n + f] = in[4 * j + at(c)];
  }

  // validity on the columns, vectorised: a lane stays valid while every |q| lies in the band. A
  // non-finite component makes |q|^2 inf or NaN, which fails the band too, so this equals
  // accept_quaternion's verdict without renormalisation; flagged lanes are redone below.
  const float low = 1.0f - model.quat_norm_tolerance;
  const float high = 1.0f + model.quat_norm_tolerance;
  std::int32_t* __restrict valid = state.valid;
  std::int32_t* __restrict renormalized = state.renormalized;
  for (std::size_t f = 0; f < n; ++f) {
    valid[f] = f < used ? 1 : 0;
    renormalized[f] = 0;
  }
  for (std::size_t j = 0; j < static_cast<std::size_t>(joints); ++j) {
    const float* __restrict qw = state.local_q + j * 4 * n;
    const float* __restrict qx = qw + n;
    const float* __restrict qy = qw + 2 * n;
    const float* __restrict qz = qw + 3 * n;
    #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
    for (std::size_t f = 0; f < used; ++f) {
      const float norm = lane_sqrt(qw[f] * qw[f] + qx[f] * qx[f] + qy[f] * qy[f] + qz[f] * qz[f]);
      valid[f] &= (norm >= low && norm <= high) ? 1 : 0;
    }
  }

  // rare lanes: the scalar rule (renormalisation, or identity for an invalid frame)
  for (std::size_t f = 0; f < used; ++f) {
    if (valid[f]) continue;
    const float* in = source(f);
    bool ok = true;
    bool renormalized_frame = false;
    for (int j = 0; j < joints; ++j) {
      float q[4] = {in[4 * j + at(0)], in[4 * j + at(1)], in[4 * j + at(2)], in[4 * j + at(3)]};
      ok = accept_quaternion(model, q, renormalized_frame) && ok;
      float* column = state.local_q + static_cast<std::size_t>(j) * 4 * n;
      for (int c = 0; c < 4; ++c) column[static_cast<std::size_t>(c) * n + f] = q[c];
    }
    if (!ok) {
      // invalid frame: identity in its lane, so no NaN reaches any other computation
      set_identity_lane(state, joints, f);
      continue;
    }
    valid[f] = 1;
    renormalized[f] = renormalized_frame ? 1 : 0;
  }

  // padding lanes: identity frames that no statistic ever reads
  for (std::size_t j = 0; j < static_cast<std::size_t>(joints); ++j) {
    float* column = state.local_q + j * 4 * n;
    for (std::size_t f = used; f < n; ++f) {
      column[f] = 1.0f;
      column[n + f] = 0.0f;
      column[2 * n + f] = 0.0f;
      column[3 * n + f] = 0.0f;
    }
  }
}

void gather_frames(const BatchModel& model, BatchState& state, const float* rotations,
                   const std::int64_t* frame_index, int count) {
  gather_in_order<false>(model, state, rotations, frame_index, count);
}

void gather_frames_xyzw(const BatchModel& model, BatchState& state, const float* rotations,
                        const std::int64_t* frame_index, int count) {
  gather_in_order<true>(model, state, rotations, frame_index, count);
}

void scatter_frames(const BatchModel& model, const BatchState& state, float* rotations,
                    const std::int64_t* frame_index, int count) {
  const int joints = model.num_joints;
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const std::size_t used = static_cast<std::size_t>(count);
  const std::size_t frame_floats = static_cast<std::size_t>(joints) * 4;
  auto target = [&](std::size_t f) {
    return rotations + (frame_index ? static_cast<std::size_t>(frame_index[f]) : f) * frame_floats;
  };
  // the inverse transpose, four frames at a time
  const std::size_t blocked = used / 4 * 4;
  for (std::size_t f = 0; f < blocked; f += 4) {
    float* out[4] = {target(f), target(f + 1), target(f + 2), target(f + 3)};
    for (std::size_t j = 0; j < static_cast<std::size_t>(joints); ++j) {
      const float* column = state.local_q + j * 4 * n + f;
      Float4 block[4] = {load4(column), load4(column + n), load4(column + 2 * n), load4(column + 3 * n)};
      transpose4(block);
      for (std::size_t k = 0; k < 4; ++k) store4(out[k] + 4 * j, block[k]);
    }
  }
  for (std::size_t f = blocked; f < used; ++f) {
    float* out = target(f);
    for (std::size_t j = 0; j < static_cast<std::size_t>(joints); ++j)
      for (std::size_t c = 0; c < 4; ++c) out[4 * j + c] = state.local_q[(j * 4 + c) * n + f];
  }
}

void forward_kinematics(const BatchModel& model, BatchState& state) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  // root: identity rotation at the origin
  for (int c = 0; c < 9; ++c) {
    const float value = (c % 4 == 0) ? 1.0f : 0.0f;
    float* column = state.world_rotation + static_cast<std::size_t>(c) * n;
    for (std::size_t f = 0; f < n; ++f) column[f] = value;
  }
  std::memset(state.world_position, 0, 3 * n * sizeof(float));

  // parents first
  for (int j = 1; j < model.num_joints; ++j) {
    const std::size_t p = static_cast<std::size_t>(model.joint_parent[j]);
    const std::size_t jj = static_cast<std::size_t>(j);
    if (model.joint_motion != nullptr && model.joint_motion[j] == kMotionSlide) {
      fk_slide_joint(state.local_q + jj * 4 * n, model.joint_constants + j * kJointFloats,
                     state.world_rotation + p * 9 * n, state.world_position + p * 3 * n, model.joint_offset[3 * j],
                     model.joint_offset[3 * j + 1], model.joint_offset[3 * j + 2], state.world_rotation + jj * 9 * n,
                     state.world_position + jj * 3 * n, state.lanes);
      continue;
    }
    fk_joint(state.local_q + jj * 4 * n, state.world_rotation + p * 9 * n, state.world_position + p * 3 * n,
             model.joint_offset[3 * j], model.joint_offset[3 * j + 1], model.joint_offset[3 * j + 2],
             state.world_rotation + jj * 9 * n, state.world_position + jj * 3 * n, state.lanes);
  }
}

}  // namespace declash::engine::DECLASH_KERNEL_NS
