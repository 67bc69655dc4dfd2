// Batched penetration energies, their position gradients, and the reverse pass through FK.
//
// Energies (DESIGN §1.5), per lane:
//   E_sphere  = sum over sphere pairs of max(0, r_i + r_j - |x_i - x_j|)^2
//   E_capsule = sum over capsule pairs of max(0, r_m + r_n - d_mn)^2,  E = E_sphere + lambda E_capsule,
// pairs summed in table order, so every lane adds the same numbers in the same order as the scalar
// reference. d_mn is Ericson's segment distance exactly as engine/segment_distance.hpp computes it,
// without branches: D = |u x v|^2, numerator (u x v).(v x w0), parallel when D <= eps a c (relative),
// zero lengths by max(a, tiny) and max(c, tiny).
//
// Gradient (derivation in engine/scalar_reference.cpp): with pen = reach - dist and energy w pen^2,
// dE/d dist = -2 w pen; spheres push x_i along -(x_i - x_j)/dist, capsules distribute the push over
// the four endpoints with weights (1 - s), s, (1 - t), t (envelope theorem). Then bottom-up
//   F_k = sum f_d,  M_k = sum x_d x f_d,  tau_k = M_k - x_k x F_k,
//   g_k = (2 / |q_k|) u_k (x) (0, R_k^T tau_k),  u_k = q_k / |q_k|,  g_k -= (u_k . g_k) u_k.
//
// Pair-level skipping: a pair is evaluated only on the chunks of kChunkLanes lanes that the broadphase
// kept (engine/broadphase_batch.cpp), and adds forces for a chunk only when some lane of it penetrates. A skipped lane's energy term and force
// are exactly +0, so skipping never changes a bit of any result.
//
// Vectorisation (GCC 12, -O3, -fopt-info-vec-optimized): sphere_chunk, sphere_push, capsule_chunk,
// capsule_push, the moment loop and gradient_joint are vectorised (16-lane chunks become 2 x 8 AVX2 or
// 4 x 4 SSE2 iterations, selects become blends, sqrt and division stay vector instructions).

#include <cstring>
#include <limits>

#include "engine/batch_kernels.hpp"

namespace declash::engine::DECLASH_KERNEL_NS {
namespace {

constexpr std::size_t kChunk = static_cast<std::size_t>(kChunkLanes);
constexpr float kTiny = std::numeric_limits<float>::min();
// engine/segment_distance.hpp's parallel_epsilon<float>()
constexpr float kParallelEpsilon = 64.0f * std::numeric_limits<float>::epsilon() * std::numeric_limits<float>::epsilon();

// sphere pair on one chunk: energy, deepest penetration, hits; returns how many lanes penetrate
int sphere_chunk(const float* __restrict xi, const float* __restrict xj, std::size_t n, float reach,
                 const std::int32_t* __restrict valid, float* __restrict sum, float* __restrict deepest,
                 int& hits) {
  int penetrating = 0;
  int weighted = 0;
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < kChunk; ++l) {
    const float dx = xi[l] - xj[l], dy = xi[n + l] - xj[n + l], dz = xi[2 * n + l] - xj[2 * n + l];
    const float pen = lane_max(reach - lane_sqrt(dx * dx + dy * dy + dz * dz), 0.0f);
    sum[l] += pen * pen;
    deepest[l] = lane_max(deepest[l], pen);
    const int hit = pen > 0.0f ? 1 : 0;
    penetrating += hit;
    weighted += valid[l] & hit;
  }
  hits += weighted;
  return penetrating;
}

// dE/dx of one sphere pair on one chunk, added to fi and subtracted from fj
void sphere_push(const float* __restrict xi, const float* __restrict xj, std::size_t n, float reach,
                 float* __restrict fi, float* __restrict fj) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < kChunk; ++l) {
    const float dx = xi[l] - xj[l], dy = xi[n + l] - xj[n + l], dz = xi[2 * n + l] - xj[2 * n + l];
    const float dist = lane_sqrt(dx * dx + dy * dy + dz * dz);
    const float pen = lane_max(reach - dist, 0.0f);
    // coincident centres have no direction to push along: no contribution
    const float push = (-2.0f * pen) / lane_max(dist, kTiny);
    const float scale = dist > 0.0f ? push : 0.0f;
    const float px = scale * dx, py = scale * dy, pz = scale * dz;
    fi[l] += px;
    fi[n + l] += py;
    fi[2 * n + l] += pz;
    fj[l] -= px;
    fj[n + l] -= py;
    fj[2 * n + l] -= pz;
  }
}

// closest points of one capsule pair on one chunk (columns of bone m = [a1, b1], bone n = [a2, b2])
struct CapsuleChunk {
  alignas(64) float s[kChunkLanes];
  alignas(64) float t[kChunkLanes];
  alignas(64) float dx[kChunkLanes];
  alignas(64) float dy[kChunkLanes];
  alignas(64) float dz[kChunkLanes];
  alignas(64) float pen[kChunkLanes];
  alignas(64) float dist[kChunkLanes];
};

int capsule_chunk(const float* __restrict a1, const float* __restrict b1, const float* __restrict a2,
                  const float* __restrict b2, std::size_t n, float reach, const std::int32_t* __restrict valid,
                  float* __restrict sum, float* __restrict deepest, CapsuleChunk& __restrict out, int& hits) {
  int penetrating = 0;
  int weighted = 0;
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < kChunk; ++l) {
    const float ux = b1[l] - a1[l], uy = b1[n + l] - a1[n + l], uz = b1[2 * n + l] - a1[2 * n + l];
    const float vx = b2[l] - a2[l], vy = b2[n + l] - a2[n + l], vz = b2[2 * n + l] - a2[2 * n + l];
    const float wx = a1[l] - a2[l], wy = a1[n + l] - a2[n + l], wz = a1[2 * n + l] - a2[2 * n + l];
    const float a = ux * ux + uy * uy + uz * uz;
    const float b = ux * vx + uy * vy + uz * vz;
    const float c = vx * vx + vy * vy + vz * vz;
    const float d = ux * wx + uy * wy + uz * wz;
    const float e = vx * wx + vy * wy + vz * wz;
    // D = |u x v|^2 and b e - c d = (u x v).(v x w0), by Lagrange's identity
    const float cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
    const float kx = vy * wz - vz * wy, ky = vz * wx - vx * wz, kz = vx * wy - vy * wx;
    const float denom = cx * cx + cy * cy + cz * cz;
    const float numer = cx * kx + cy * ky + cz * kz;
    // line-line solution, or s = 0 when (nearly) parallel or degenerate (relative threshold)
    const float s_line = lane_clamp01(numer / lane_max(denom, kTiny));
    float s = denom > kParallelEpsilon * a * c ? s_line : 0.0f;
    // re-solve t from s, then s from t (the erratum's sign), each clamped; zero lengths give 0
    const float t = lane_clamp01((b * s + e) / lane_max(c, kTiny));
    s = lane_clamp01((t * b - d) / lane_max(a, kTiny));
    const float ddx = wx + s * ux - t * vx, ddy = wy + s * uy - t * vy, ddz = wz + s * uz - t * vz;
    const float dist = lane_sqrt(ddx * ddx + ddy * ddy + ddz * ddz);
    const float pen = lane_max(reach - dist, 0.0f);
    sum[l] += pen * pen;
    deepest[l] = lane_max(deepest[l], pen);
    const int hit = pen > 0.0f ? 1 : 0;
    penetrating += hit;
    weighted += valid[l] & hit;
    out.s[l] = s;
    out.t[l] = t;
    out.dx[l] = ddx;
    out.dy[l] = ddy;
    out.dz[l] = ddz;
    out.pen[l] = pen;
    out.dist[l] = dist;
  }
  hits += weighted;
  return penetrating;
}

// dE/dx of one capsule pair on one chunk, spread over the four endpoints
void capsule_push(const CapsuleChunk& __restrict in, std::size_t n, float lambda, float* __restrict fa1,
                  float* __restrict fb1, float* __restrict fa2, float* __restrict fb2) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < kChunk; ++l) {
    const float dist = in.dist[l];
    // intersecting centre lines (distance 0) have no direction: no contribution
    const float push = (-2.0f * lambda * in.pen[l]) / lane_max(dist, kTiny);
    const float scale = dist > 0.0f ? push : 0.0f;
    const float px = scale * in.dx[l], py = scale * in.dy[l], pz = scale * in.dz[l];
    const float s = in.s[l], t = in.t[l];
    const float s1 = 1.0f - s, t1 = 1.0f - t;
    fa1[l] += s1 * px;
    fa1[n + l] += s1 * py;
    fa1[2 * n + l] += s1 * pz;
    fb1[l] += s * px;
    fb1[n + l] += s * py;
    fb1[2 * n + l] += s * pz;
    fa2[l] -= t1 * px;
    fa2[n + l] -= t1 * py;
    fa2[2 * n + l] -= t1 * pz;
    fb2[l] -= t * px;
    fb2[n + l] -= t * py;
    fb2[2 * n + l] -= t * pz;
  }
}

template <bool kForces>
void pair_terms(const BatchModel& model, BatchState& state, std::int64_t* pair_hits) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const std::size_t chunks = n / kChunk;
  const std::size_t joints = static_cast<std::size_t>(model.num_joints);
  std::memset(state.energy_sphere, 0, n * sizeof(float));
  std::memset(state.energy_capsule, 0, n * sizeof(float));
  std::memset(state.penetration, 0, n * sizeof(float));
  if (kForces) std::memset(state.force, 0, joints * 3 * n * sizeof(float));
  const float* x = state.world_position;
  float* force = state.force;
  auto column = [n](auto* base, std::int32_t joint) { return base + static_cast<std::size_t>(joint) * 3 * n; };

  // spheres, on the chunks the broadphase kept
  for (int live_k = 0; live_k < state.num_live_sphere_pairs; ++live_k) {
    const int k = state.live_sphere_pairs[live_k];
    const float reach = model.sphere_reach[k];
    const std::int32_t i = model.sphere_i[k], j = model.sphere_j[k];
    const std::uint8_t* live = state.sphere_live + static_cast<std::size_t>(k) * chunks;
    int hits = 0;
    for (std::size_t ch = 0; ch < chunks; ++ch) {
      if (!live[ch]) continue;
      const std::size_t base = ch * kChunk;
      const int penetrating = sphere_chunk(column(x, i) + base, column(x, j) + base, n, reach, state.valid + base,
                                           state.energy_sphere + base, state.penetration + base, hits);
      if (kForces && penetrating > 0)
        sphere_push(column(x, i) + base, column(x, j) + base, n, reach, column(force, i) + base,
                    column(force, j) + base);
    }
    if (pair_hits) pair_hits[k] += hits;
  }

  // capsules, on the chunks the broadphase kept
  CapsuleChunk closest;
  for (int live_k = 0; live_k < state.num_live_capsule_pairs; ++live_k) {
    const int k = state.live_capsule_pairs[live_k];
    const float reach = model.capsule_reach[k];
    const std::int32_t m = model.capsule_m[k], mn = model.capsule_n[k];
    const std::int32_t pm = model.joint_parent[m], pn = model.joint_parent[mn];
    const std::uint8_t* live = state.capsule_live + static_cast<std::size_t>(k) * chunks;
    int hits = 0;
    for (std::size_t ch = 0; ch < chunks; ++ch) {
      if (!live[ch]) continue;
      const std::size_t base = ch * kChunk;
      const int penetrating =
          capsule_chunk(column(x, pm) + base, column(x, m) + base, column(x, pn) + base, column(x, mn) + base, n,
                        reach, state.valid + base, state.energy_capsule + base, state.penetration + base, closest,
                        hits);
      if (kForces && penetrating > 0)
        capsule_push(closest, n, model.lambda, column(force, pm) + base, column(force, m) + base,
                     column(force, pn) + base, column(force, mn) + base);
    }
    if (pair_hits) pair_hits[model.num_sphere_pairs + k] += hits;
  }

  const float lambda = model.lambda;
  const float* __restrict sphere = state.energy_sphere;
  const float* __restrict capsule = state.energy_capsule;
  float* __restrict total = state.energy_total;
  for (std::size_t f = 0; f < n; ++f) total[f] = sphere[f] + lambda * capsule[f];
}

// M_j = x_j x f_j for one joint
void joint_moment(const float* __restrict x, const float* __restrict f, float* __restrict m, std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    m[l] = x[n + l] * f[2 * n + l] - x[2 * n + l] * f[n + l];
    m[n + l] = x[2 * n + l] * f[l] - x[l] * f[2 * n + l];
    m[2 * n + l] = x[l] * f[n + l] - x[n + l] * f[l];
  }
}

// g_k from the subtree sums of joint k; then F_k and M_k are added into the parent's sums
void gradient_joint(const float* __restrict q, const float* __restrict rotation, const float* __restrict x,
                    const float* __restrict force_sum, const float* __restrict moment_sum,
                    float* __restrict parent_force, float* __restrict parent_moment, float* __restrict gradient,
                    std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    const float fx = force_sum[l], fy = force_sum[n + l], fz = force_sum[2 * n + l];
    const float px = x[l], py = x[n + l], pz = x[2 * n + l];
    // tau = M - x x F
    const float tx = moment_sum[l] - (py * fz - pz * fy);
    const float ty = moment_sum[n + l] - (pz * fx - px * fz);
    const float tz = moment_sum[2 * n + l] - (px * fy - py * fx);
    // body-frame torque R^T tau (R row-major)
    const float bx = rotation[0 * n + l] * tx + rotation[3 * n + l] * ty + rotation[6 * n + l] * tz;
    const float by = rotation[1 * n + l] * tx + rotation[4 * n + l] * ty + rotation[7 * n + l] * tz;
    const float bz = rotation[2 * n + l] * tx + rotation[5 * n + l] * ty + rotation[8 * n + l] * tz;
    // g = (2 / |q|) u (x) (0, b), then minus its component along u
    const float norm = lane_sqrt(q[l] * q[l] + q[n + l] * q[n + l] + q[2 * n + l] * q[2 * n + l] +
                                 q[3 * n + l] * q[3 * n + l]);
    const float inv = 1.0f / norm;
    const float uw = q[l] * inv, ux = q[n + l] * inv, uy = q[2 * n + l] * inv, uz = q[3 * n + l] * inv;
    const float scale = 2.0f / norm;
    float gw = scale * (-(ux * bx + uy * by + uz * bz));
    float gx = scale * (uw * bx + (uy * bz - uz * by));
    float gy = scale * (uw * by + (uz * bx - ux * bz));
    float gz = scale * (uw * bz + (ux * by - uy * bx));
    const float along = uw * gw + ux * gx + uy * gy + uz * gz;
    gw -= along * uw;
    gx -= along * ux;
    gy -= along * uy;
    gz -= along * uz;
    gradient[l] = gw;
    gradient[n + l] = gx;
    gradient[2 * n + l] = gy;
    gradient[3 * n + l] = gz;
    parent_force[l] += fx;
    parent_force[n + l] += fy;
    parent_force[2 * n + l] += fz;
    parent_moment[l] += moment_sum[l];
    parent_moment[n + l] += moment_sum[n + l];
    parent_moment[2 * n + l] += moment_sum[2 * n + l];
  }
}

}  // namespace

void energy(const BatchModel& model, BatchState& state, std::int64_t* pair_hits) {
  pair_terms<false>(model, state, pair_hits);
}

void energy_gradient(const BatchModel& model, BatchState& state) {
  pair_terms<true>(model, state, nullptr);

  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const std::size_t joints = static_cast<std::size_t>(model.num_joints);
  for (std::size_t j = 0; j < joints; ++j)
    joint_moment(state.world_position + j * 3 * n, state.force + j * 3 * n, state.moment + j * 3 * n, n);

  // children have larger indices than their parents: one backward sweep builds every subtree sum
  std::memset(state.gradient, 0, 4 * n * sizeof(float));
  for (std::size_t j = joints - 1; j > 0; --j) {
    const std::size_t p = static_cast<std::size_t>(model.joint_parent[j]);
    gradient_joint(state.local_q + j * 4 * n, state.world_rotation + j * 9 * n, state.world_position + j * 3 * n,
                   state.force + j * 3 * n, state.moment + j * 3 * n, state.force + p * 3 * n,
                   state.moment + p * 3 * n, state.gradient + j * 4 * n, n);
  }
  constrain_gradient(model, state);  // a robot's joints follow only their own degrees of freedom
}

}  // namespace declash::engine::DECLASH_KERNEL_NS
