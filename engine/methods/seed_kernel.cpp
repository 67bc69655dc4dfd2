// Batch kernel of method seed (DESIGN §1.6): Riemannian gradient descent on the non-root quaternions of
// every lane,
//   g = tangent gradient of E,  q <- normalize(q - eta g),
// for params.steps steps, a lane stopping for good once its E is exactly 0. The lane mask `active`
// selects between the stepped and the old quaternion (a blend, no branch in the lane loop); the batch
// stops early only when no lane is active. A lane's arithmetic never depends on the other lanes, so a
// frame gets the same bits in any batch. The root's quaternion is never written.
//
// Vectorisation (GCC 12, -O3, -fopt-info-vec-optimized): step_joint and the mask loops are lane loops of
// plain arithmetic and selects.

#include "engine/batch_kernels.hpp"

namespace declash::engine::DECLASH_KERNEL_NS {
namespace {

// q <- active ? normalize(q - eta g) : q for one joint
void step_joint(float* __restrict q, const float* __restrict g, const std::int32_t* __restrict active, float eta,
                std::size_t n) {
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < n; ++l) {
    const float w = q[l] - eta * g[l];
    const float x = q[n + l] - eta * g[n + l];
    const float y = q[2 * n + l] - eta * g[2 * n + l];
    const float z = q[3 * n + l] - eta * g[3 * n + l];
    const float inv = 1.0f / lane_sqrt(w * w + x * x + y * y + z * z);
    const std::int32_t on = active[l];
    q[l] = lane_select(on, w * inv, q[l]);
    q[n + l] = lane_select(on, x * inv, q[n + l]);
    q[2 * n + l] = lane_select(on, y * inv, q[2 * n + l]);
    q[3 * n + l] = lane_select(on, z * inv, q[3 * n + l]);
  }
}

// active &= (E > 0); returns the number of lanes still active
int update_mask(const float* __restrict total, std::int32_t* __restrict active, std::size_t n) {
  int remaining = 0;
  for (std::size_t l = 0; l < n; ++l) {
    active[l] = active[l] & (total[l] > 0.0f ? 1 : 0);
    remaining += active[l];
  }
  return remaining;
}

void count_step(const std::int32_t* __restrict active, std::int32_t* __restrict steps, std::size_t n) {
  for (std::size_t l = 0; l < n; ++l) steps[l] += active[l];
}

}  // namespace

void repair_seed(const BatchModel& model, BatchState& state) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  for (std::size_t l = 0; l < n; ++l) {
    state.active[l] = state.valid[l];
    state.steps[l] = 0;
  }
  for (int step = 0; step < model.steps; ++step) {
    forward_kinematics(model, state);
    cull_pairs(model, state, state.active, false);
    energy_gradient(model, state);
    if (update_mask(state.energy_total, state.active, n) == 0) break;
    for (int j = 1; j < model.num_joints; ++j) {
      const std::size_t column = static_cast<std::size_t>(j) * 4 * n;
      step_joint(state.local_q + column, state.gradient + column, state.active, model.step_size, n);
    }
    project_joints(model, state, state.active);
    count_step(state.active, state.steps, n);
  }
}

}  // namespace declash::engine::DECLASH_KERNEL_NS
