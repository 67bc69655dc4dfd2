// Batch kernel of method separate (issue 7): the descent geometry of seed on E_m, the energy with every
// reach grown by a margin m (model.inflated), with a unit-free step and a pull back towards the original
// pose:
//   h = sqrt(E_m),  grad h = g / (2 h),  Newton on h = 0:  -h grad h / |grad h|^2 = -(2 E_m / |g|^2) g,
// so the step is in radians whatever the length unit (E_m is m^2, g is m^2 per unit of q). With
// d = tangent part of (q0 - q), q0 the pose the repair started from, the step is
//   delta = -(2 E_m / |g|^2) g + beta (d - (d.g / |g|^2) g),
// the second term pulling back a share beta (params.prior_weight) of the deviation along directions that
// leave E_m unchanged to first order (it can still re-open a contact that is not active yet, so the
// second half of the step budget runs without it). |delta| (over all joints of
// the lane) is capped by a per-lane trust radius (at most kMaxStep): a backtracking line search on E_m
// rejects a step that raised E_m (back to the last accepted iterate, radius / 4), so E_m never rises and a
// lane that cannot separate (coincident joints) stalls where it is instead of wandering off. A lane
// stops once its deepest inflated penetration is at most m / 2,
// i.e. every pair clears its real reach by at least m / 2, far above float rounding: E = 0 exactly.
// All sums over joints run in joint order per lane, so both ISAs and every batch give the same bits.
//
// Vectorisation (GCC 12, -O3, -fopt-info-vec-optimized): step_joint, deviation_sums, step_coefficients,
// separate_step_joint and the mask loops are lane loops of plain arithmetic and selects.

#include <cstring>
#include <limits>

#include "engine/batch_kernels.hpp"

namespace declash::engine::DECLASH_KERNEL_NS {
namespace {

constexpr float kTiny = std::numeric_limits<float>::min();
// largest step of one lane per iteration, in R^4 over all joints (about 0.25 rad of one joint)
constexpr float kMaxStep = 0.125f;
// a lane whose trust radius shrinks below this has no descent left: it stops at its last accepted iterate
constexpr float kMinStep = 1e-6f;

// the line search of one lane on E_m: a lane whose energy rose goes back to its last accepted iterate
// and quarters its trust radius (and takes no step this round); otherwise the iterate is accepted and
// the radius doubles up to kMaxStep. Returns the lanes still active.
int line_search(const float* __restrict total, float* __restrict best, float* __restrict radius,
                std::int32_t* __restrict active, std::int32_t* __restrict moves, std::int32_t* __restrict revert,
                std::size_t n) {
  int remaining = 0;
  for (std::size_t l = 0; l < n; ++l) {
    const std::int32_t worse = active[l] & (total[l] > best[l] ? 1 : 0);
    revert[l] = worse;
    const float grown = lane_min(2.0f * radius[l], kMaxStep);
    radius[l] = worse ? 0.25f * radius[l] : lane_select(active[l], grown, radius[l]);
    best[l] = (active[l] & (worse ^ 1)) ? total[l] : best[l];
    active[l] = active[l] & (radius[l] >= kMinStep ? 1 : 0);
    moves[l] = active[l] & (worse ^ 1);
    remaining += active[l];
  }
  return remaining;
}

// per joint: accepted <- q where accepted (moves), q <- accepted where rejected (revert)
void keep_or_revert(float* __restrict q, float* __restrict accepted, const std::int32_t* __restrict moves,
                    const std::int32_t* __restrict revert_mask, std::size_t n) {
  for (std::size_t c = 0; c < 4; ++c) {
    float* __restrict qc = q + c * n;
    float* __restrict ac = accepted + c * n;
    #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
    for (std::size_t l = 0; l < n; ++l) {
      const std::int32_t revert = revert_mask[l];
      ac[l] = lane_select(moves[l], qc[l], ac[l]);
      qc[l] = lane_select(revert, ac[l], qc[l]);
    }
  }
}

void count_step(const std::int32_t* __restrict active, std::int32_t* __restrict steps, std::size_t n) {
  for (std::size_t l = 0; l < n; ++l) steps[l] += active[l];
}


// lane l of one joint: q, and d = the tangent part of q0 - q at q (q unit)
struct TangentDeviation {
  float qw, qx, qy, qz, dw, dx, dy, dz;
};
inline TangentDeviation tangent_deviation(const float* __restrict q, const float* __restrict q0, std::size_t l,
                                          std::size_t n) {
  TangentDeviation t{q[l], q[n + l], q[2 * n + l], q[3 * n + l], 0.0f, 0.0f, 0.0f, 0.0f};
  t.dw = q0[l] - t.qw;
  t.dx = q0[n + l] - t.qx;
  t.dy = q0[2 * n + l] - t.qy;
  t.dz = q0[3 * n + l] - t.qz;
  const float along = t.qw * t.dw + t.qx * t.dx + t.qy * t.dy + t.qz * t.dz;
  t.dw -= along * t.qw;
  t.dx -= along * t.qx;
  t.dy -= along * t.qy;
  t.dz -= along * t.qz;
  return t;
}

// sums over one joint of |g|^2, d.g and |d|^2, with d the tangent part of q0 - q at q (q unit)
void deviation_sums(const float* __restrict q, const float* __restrict q0, const float* __restrict g,
                    float* __restrict gg, float* __restrict gd, float* __restrict dd, std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    const auto [qw, qx, qy, qz, dw, dx, dy, dz] = tangent_deviation(q, q0, l, n);
    const float gw = g[l], gx = g[n + l], gy = g[2 * n + l], gz = g[3 * n + l];
    gg[l] += gw * gw + gx * gx + gy * gy + gz * gz;
    gd[l] += gw * dw + gx * dx + gy * dy + gz * dz;
    dd[l] += dw * dw + dx * dx + dy * dy + dz * dz;
  }
}

// per lane: delta = cg g + cd d from the sums (Newton step on sqrt(E_m), null-space pull, cap)
void step_coefficients(const float* __restrict total, float* __restrict gg_cg, float* __restrict gd_cd,
                       const float* __restrict dd, const float* __restrict radius, float beta, std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    const float gg = gg_cg[l];
    const float safe = lane_max(gg, kTiny);
    // no gradient (coincident centres only): no direction to move, so no step at all
    const std::int32_t moves = gg > 0.0f ? 1 : 0;
    const float newton = (2.0f * total[l]) / safe;
    const float along = gd_cd[l] / safe;
    // |delta|^2 = newton^2 |g|^2 + beta^2 |d - along g|^2 (the two parts are orthogonal)
    const float perp = lane_max(dd[l] - along * gd_cd[l], 0.0f);
    const float length2 = newton * newton * gg + beta * beta * perp;
    const float cap = radius[l];
    const float scale = length2 > cap * cap ? cap / lane_sqrt(length2) : 1.0f;
    const float cg = -(newton + beta * along) * scale;
    const float cd = beta * scale;
    gg_cg[l] = lane_select(moves, cg, 0.0f);
    gd_cd[l] = lane_select(moves, cd, 0.0f);
  }
}

// q <- active ? normalize(q + cg g + cd d) : q for one joint, d the tangent part of q0 - q
void separate_step_joint(float* __restrict q, const float* __restrict q0, const float* __restrict g,
                         const float* __restrict cg, const float* __restrict cd, const std::int32_t* __restrict active,
                         std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    const auto [qw, qx, qy, qz, dw, dx, dy, dz] = tangent_deviation(q, q0, l, n);
    const float a = cg[l], b = cd[l];
    const float w = qw + (a * g[l] + b * dw);
    const float x = qx + (a * g[n + l] + b * dx);
    const float y = qy + (a * g[2 * n + l] + b * dy);
    const float z = qz + (a * g[3 * n + l] + b * dz);
    const float inv = 1.0f / lane_sqrt(w * w + x * x + y * y + z * z);
    const std::int32_t on = active[l];
    q[l] = lane_select(on, w * inv, qw);
    q[n + l] = lane_select(on, x * inv, qx);
    q[2 * n + l] = lane_select(on, y * inv, qy);
    q[3 * n + l] = lane_select(on, z * inv, qz);
  }
}

// Least change (issue 12): q <- on ? the point of the geodesic ball of rotation angle cap around q0 nearest
// to q : q, for one joint (cos_half, sin_half: of cap / 2). Outside the ball, q is moved along the great
// circle through q0 and q to the ball's edge, so no joint turns more than cap from the pose the descent
// started from: a joint that reached it stops and the others take up the rest of the separation.
void cap_joint_change(float* __restrict q, const float* __restrict q0, float cos_half, float sin_half,
                      const std::int32_t* __restrict on, std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    const float aw = q0[l], ax = q0[n + l], ay = q0[2 * n + l], az = q0[3 * n + l];
    const float raw = aw * q[l] + ax * q[n + l] + ay * q[2 * n + l] + az * q[3 * n + l];
    const float sign = raw < 0.0f ? -1.0f : 1.0f;  // q and -q are the same rotation: take q0's side
    const float dot = sign * raw;
    const float uw = sign * q[l] - dot * aw;
    const float ux = sign * q[n + l] - dot * ax;
    const float uy = sign * q[2 * n + l] - dot * ay;
    const float uz = sign * q[3 * n + l] - dot * az;
    const float length = lane_sqrt(uw * uw + ux * ux + uy * uy + uz * uz);
    const std::int32_t outside = on[l] & (dot < cos_half ? 1 : 0) & (length > kTiny ? 1 : 0);
    const float s = sin_half / lane_max(length, kTiny);
    q[l] = lane_select(outside, cos_half * aw + s * uw, q[l]);
    q[n + l] = lane_select(outside, cos_half * ax + s * ux, q[n + l]);
    q[2 * n + l] = lane_select(outside, cos_half * ay + s * uy, q[2 * n + l]);
    q[3 * n + l] = lane_select(outside, cos_half * az + s * uz, q[3 * n + l]);
  }
}

// g <- g without its part along d where the joint is at the edge of that ball and g points outwards (the
// step, along -g, would turn it further from q0: g.d > 0 with d the tangent part of q0 - q), for one joint.
// The descent then slides along the edge instead of pushing into the cap that cap_joint_change restores.
void block_outward_gradient(float* __restrict g, const float* __restrict q, const float* __restrict q0,
                            float edge_cos, std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    const auto [qw, qx, qy, qz, dw, dx, dy, dz] = tangent_deviation(q, q0, l, n);
    const float dot = q0[l] * qw + q0[n + l] * qx + q0[2 * n + l] * qy + q0[3 * n + l] * qz;
    const float gw = g[l], gx = g[n + l], gy = g[2 * n + l], gz = g[3 * n + l];
    const float gd = gw * dw + gx * dx + gy * dy + gz * dz;
    const float dd = dw * dw + dx * dx + dy * dy + dz * dz;
    const std::int32_t block = (lane_max(dot, -dot) <= edge_cos ? 1 : 0) & (gd > 0.0f ? 1 : 0) & (dd > kTiny ? 1 : 0);
    const float k = lane_select(block, gd / lane_max(dd, kTiny), 0.0f);
    g[l] = gw - k * dw;
    g[n + l] = gx - k * dx;
    g[2 * n + l] = gy - k * dy;
    g[3 * n + l] = gz - k * dz;
  }
}

// q <- q / |q| for one joint: the descent assumes unit quaternions (input may be off by the tolerance)
void normalize_joint(float* __restrict q, const std::int32_t* __restrict valid, std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    const float w = q[l], x = q[n + l], y = q[2 * n + l], z = q[3 * n + l];
    const float inv = 1.0f / lane_sqrt(w * w + x * x + y * y + z * z);
    const std::int32_t on = valid[l];
    q[l] = lane_select(on, w * inv, w);
    q[n + l] = lane_select(on, x * inv, x);
    q[2 * n + l] = lane_select(on, y * inv, y);
    q[3 * n + l] = lane_select(on, z * inv, z);
  }
}

// q <- on ? normalize(q0 + t (q1 - q0)) : q1 for one joint (q1 taken on q0's side of the sphere): a pose
// a share t of the way from the original q0 to the repaired q1
void towards_joint(float* __restrict q, const float* __restrict q0, const float* __restrict q1,
                   const float* __restrict t, const std::int32_t* __restrict on, std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    const float aw = q0[l], ax = q0[n + l], ay = q0[2 * n + l], az = q0[3 * n + l];
    const float bw = q1[l], bx = q1[n + l], by = q1[2 * n + l], bz = q1[3 * n + l];
    const float sign = aw * bw + ax * bx + ay * by + az * bz < 0.0f ? -1.0f : 1.0f;
    const float s = t[l];
    const float w = aw + s * (sign * bw - aw);
    const float x = ax + s * (sign * bx - ax);
    const float y = ay + s * (sign * by - ay);
    const float z = az + s * (sign * bz - az);
    const float inv = 1.0f / lane_sqrt(w * w + x * x + y * y + z * z);
    const std::int32_t use = on[l];
    q[l] = lane_select(use, w * inv, bw);
    q[n + l] = lane_select(use, x * inv, bx);
    q[2 * n + l] = lane_select(use, y * inv, by);
    q[3 * n + l] = lane_select(use, z * inv, bz);
  }
}

// one bisection step per relaxing lane: t clear (E = 0) -> hi = t, else lo = t; t <- the next midpoint
void bisect(const float* __restrict total, const std::int32_t* __restrict on, float* __restrict lo,
            float* __restrict hi, float* __restrict t, std::size_t n) {
  for (std::size_t l = 0; l < n; ++l) {
    const std::int32_t clear = on[l] & (total[l] == 0.0f ? 1 : 0);
    const std::int32_t blocked = on[l] & (clear ^ 1);
    hi[l] = lane_select(clear, t[l], hi[l]);
    lo[l] = lane_select(blocked, t[l], lo[l]);
    t[l] = 0.5f * (lo[l] + hi[l]);
  }
}

// Least change (issue 12): the descent clears every contact with margin to spare, and its path is not the
// shortest; each lane it cleared is moved back along the straight path from the original pose q0 to the
// cleared one q1, q(t) = normalize(q0 + t (q1 - q0)) per joint, to the smallest t that bisection over
// model.relax_steps halvings finds at E = 0 (of the real reaches, no margin). q(1) is clear, so each
// halving keeps a clear end: the result is always at E = 0, at most 2^-relax_steps of the correction
// away from touching. Lanes the descent did not clear keep their pose.
void relax_towards_origin(const BatchModel& model, BatchState& state) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const std::size_t joints = static_cast<std::size_t>(model.num_joints);
  float* lo = state.lane_sum;
  float* hi = state.lane_sum + n;
  float* t = state.lane_sum + 2 * n;
  std::int32_t* relax = state.moving;
  std::int32_t* at_hi = state.reverting;
  std::memcpy(state.accepted_q, state.local_q, joints * 4 * n * sizeof(float));  // q1
  forward_kinematics(model, state);
  cull_pairs(model, state, state.valid, false);
  energy(model, state, nullptr);
  int relaxing = 0;
  for (std::size_t l = 0; l < n; ++l) {
    relax[l] = state.valid[l] & (state.energy_total[l] == 0.0f ? 1 : 0);
    lo[l] = 0.0f;
    hi[l] = 1.0f;
    t[l] = 0.5f;
    relaxing += relax[l];
  }
  if (relaxing == 0) return;
  for (int halving = 0; halving < model.relax_steps; ++halving) {
    for (std::size_t j = 1; j < joints; ++j)
      towards_joint(state.local_q + j * 4 * n, state.origin_q + j * 4 * n, state.accepted_q + j * 4 * n, t, relax, n);
    forward_kinematics(model, state);
    cull_pairs(model, state, relax, false);
    energy(model, state, nullptr);
    bisect(state.energy_total, relax, lo, hi, t, n);
  }
  // the clear end: q1 itself where no halving got closer
  for (std::size_t l = 0; l < n; ++l) at_hi[l] = relax[l] & (hi[l] < 1.0f ? 1 : 0);
  for (std::size_t j = 1; j < joints; ++j)
    towards_joint(state.local_q + j * 4 * n, state.origin_q + j * 4 * n, state.accepted_q + j * 4 * n, hi, at_hi, n);
}

// Least change (issue 12): a joint may turn at most this far from its anchor in one descent (capped:
// cos and sin of half the angle), or without limit
struct JointCap {
  bool on = false;
  float cos_half = 1.0f;
  float sin_half = 0.0f;
};

// cleared |= active & (deepest penetration <= threshold), then active &= !that; returns the lanes still active
int update_mask_cleared(const float* __restrict penetration, float threshold, std::int32_t* __restrict active,
                        std::int32_t* __restrict cleared, std::size_t n) {
  int remaining = 0;
  for (std::size_t l = 0; l < n; ++l) {
    const std::int32_t clear = active[l] & (penetration[l] <= threshold ? 1 : 0);
    cleared[l] |= clear;
    active[l] = active[l] & (clear ^ 1);
    remaining += active[l];
  }
  return remaining;
}

// per joint: q <- start where on (a lane descending again from the pose it started from), and the
// accepted iterate with it
void restart_joint(float* __restrict q, float* __restrict accepted, const float* __restrict start,
                   const std::int32_t* __restrict on, std::size_t n) {
  for (std::size_t c = 0; c < 4; ++c) {
    #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
    for (std::size_t l = 0; l < n; ++l) {
      q[c * n + l] = lane_select(on[l], start[c * n + l], q[c * n + l]);
      accepted[c * n + l] = lane_select(on[l], start[c * n + l], accepted[c * n + l]);
    }
  }
}

// The descent of the active lanes from their current pose (the accepted iterate) until each clears every
// reach by margin / 2 (cleared), stalls or spends model.steps steps, every joint within `cap` of anchor.
void descend(const BatchModel& model, BatchState& state, const JointCap& cap, const float* anchor) {
  const BatchModel& inflated = model.inflated ? *model.inflated : model;
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const std::size_t joints = static_cast<std::size_t>(model.num_joints);
  float* gg = state.lane_sum;
  float* gd = state.lane_sum + n;
  float* dd = state.lane_sum + 2 * n;
  float* best = state.lane_sum + 3 * n;    // E_m of the last accepted iterate
  float* radius = state.lane_sum + 4 * n;  // trust radius of the step
  std::int32_t* moves = state.moving;
  std::int32_t* revert = state.reverting;
  for (std::size_t l = 0; l < n; ++l) {
    best[l] = lane_select(state.active[l], std::numeric_limits<float>::infinity(), best[l]);
    radius[l] = lane_select(state.active[l], kMaxStep, radius[l]);
  }
  const float threshold = 0.5f * inflated.margin;
  // a joint within about 0.002 degrees of the cap counts as on its edge (the projection lands there
  // only to float rounding)
  const float cap_edge = cap.cos_half + 2.5e-7f;
  // the last round only evaluates (and reverts) the last step taken
  for (int step = 0; step <= model.steps; ++step) {
    forward_kinematics(inflated, state);
    cull_pairs(inflated, state, state.active, false);
    energy_gradient(inflated, state);
    // a lane that clears every reach by margin / 2 is done, at this very iterate
    update_mask_cleared(state.penetration, threshold, state.active, state.cleared, n);
    const int remaining = line_search(state.energy_total, best, radius, state.active, moves, revert, n);
    for (std::size_t j = 1; j < joints; ++j)
      keep_or_revert(state.local_q + j * 4 * n, state.accepted_q + j * 4 * n, moves, revert, n);
    if (remaining == 0 || step == model.steps) break;
    if (cap.on) {
      for (std::size_t j = 1; j < joints; ++j)
        block_outward_gradient(state.gradient + j * 4 * n, state.local_q + j * 4 * n, anchor + j * 4 * n,
                               cap_edge, n);
    }
    std::memset(state.lane_sum, 0, 3 * n * sizeof(float));
    for (std::size_t j = 1; j < joints; ++j)
      deviation_sums(state.local_q + j * 4 * n, state.origin_q + j * 4 * n, state.gradient + j * 4 * n, gg, gd, dd, n);
    // the pull can keep re-opening contacts it does not see; the second half of the budget goes without it
    const float beta = step < model.steps / 2 ? model.prior_weight : 0.0f;
    step_coefficients(state.energy_total, gg, gd, dd, radius, beta, n);
    for (std::size_t j = 1; j < joints; ++j)
      separate_step_joint(state.local_q + j * 4 * n, state.origin_q + j * 4 * n, state.gradient + j * 4 * n, gg, gd,
                          moves, n);
    if (cap.on) {
      for (std::size_t j = 1; j < joints; ++j)
        cap_joint_change(state.local_q + j * 4 * n, anchor + j * 4 * n, cap.cos_half, cap.sin_half, moves, n);
    }
    project_joints(model, state, moves);
    count_step(moves, state.steps, n);
  }
}

}  // namespace

// Least change (issue 12): with model.joint_caps set (params.max_joint_change), a lane first descends with
// no joint turning further than that from its original; a lane that cannot clear within it goes on from
// where it stalled with the cap grown by kJointCapGrowth, model.joint_caps levels in all. One that no cap cleared starts
// over from its original without a cap, the descent of max_joint_change 0 exactly: a frame turns a joint
// only about as far as it needs, and every frame the uncapped descent repairs is still repaired.
void repair_separate(const BatchModel& model, BatchState& state) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const std::size_t joints = static_cast<std::size_t>(model.num_joints);
  for (std::size_t l = 0; l < n; ++l) {
    state.active[l] = state.valid[l];
    state.cleared[l] = 0;
    state.steps[l] = 0;
  }
  // start from unit quaternions and remember them: the pull back aims there
  for (std::size_t j = 1; j < joints; ++j) normalize_joint(state.local_q + j * 4 * n, state.valid, n);
  project_joints(model, state, state.valid);
  std::memcpy(state.origin_q, state.local_q, joints * 4 * n * sizeof(float));
  std::memcpy(state.accepted_q, state.local_q, joints * 4 * n * sizeof(float));
  const float* anchor = state.anchored ? state.anchor_q : state.origin_q;
  for (int level = 0; level <= model.joint_caps; ++level) {
    if (level > 0) {
      // the lanes not cleared yet
      int again = 0;
      for (std::size_t l = 0; l < n; ++l) {
        state.active[l] = state.valid[l] & (state.cleared[l] ^ 1);
        again += state.active[l];
      }
      if (again == 0) break;
      if (level == model.joint_caps) {
        for (std::size_t j = 1; j < joints; ++j)
          restart_joint(state.local_q + j * 4 * n, state.accepted_q + j * 4 * n, state.origin_q + j * 4 * n,
                        state.active, n);
      }
    }
    JointCap cap;
    if (level < model.joint_caps) cap = {true, model.joint_cap_cos_half[level], model.joint_cap_sin_half[level]};
    descend(model, state, cap, anchor);
  }
  if (model.relax_steps > 0) relax_towards_origin(model, state);
}

}  // namespace declash::engine::DECLASH_KERNEL_NS
