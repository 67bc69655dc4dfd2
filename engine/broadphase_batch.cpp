// Capsule broadphase: a conservative bounding-sphere test per bone pair, vectorised over the batch,
// with pair-level skipping per sub-batch of kChunkLanes frames.
//
// Bone m is the segment [x_p, x_m] with radius r_p. Its bounding sphere has centre c_m = (x_p + x_m)/2
// and radius e_m = |x_m - x_p|/2 + r_p. Every point of the segment is within h_m = |x_m - x_p|/2 of
// c_m, so the segment distance obeys d_mn >= |c_m - c_n| - h_m - h_n, and the capsules can only
// penetrate (d_mn < r_m + r_n) when |c_m - c_n| < e_m + e_n. The test uses squared distances and a
// slack (relative 1e-5 plus 1 um, far above float rounding at meter scale) so that rounding never
// culls a pair that the exact test would report. Half-lengths come from the frame's own positions,
// not the rest bone lengths, so the bound holds whatever the quaternion norms inside the tolerance.
//
// A chunk of kChunkLanes lanes is marked live when any weighted lane (valid frames in detection,
// active frames in repair) survives; only live chunks reach the exact segment distance. A culled
// lane's exact result would be a penetration of 0, which adds +0 to every sum, so culling never
// changes a bit of any result (BroadphaseNeverChangesResults).
//
// Vectorisation (GCC 12, -O3, -fopt-info-vec): the bound loop (sqrt included) and the 16-lane pair
// test loop are vectorised; the per-chunk survivor count is a vectorised integer reduction.

#include "engine/batch_kernels.hpp"

namespace declash::engine::DECLASH_KERNEL_NS {
namespace {

constexpr float kBoundRelativeSlack = 1.00001f;
constexpr float kBoundAbsoluteSlack = 1e-6f;  // meters

// centre and radius of the bounding sphere of bone j for every lane
void bone_bound(const float* __restrict parent_position, const float* __restrict position, float radius,
                float* __restrict bound, int lanes) {
  const std::size_t n = static_cast<std::size_t>(lanes);
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t f = 0; f < n; ++f) {
    const float px = parent_position[f], py = parent_position[n + f], pz = parent_position[2 * n + f];
    const float x = position[f], y = position[n + f], z = position[2 * n + f];
    const float dx = x - px, dy = y - py, dz = z - pz;
    bound[f] = 0.5f * (px + x);
    bound[n + f] = 0.5f * (py + y);
    bound[2 * n + f] = 0.5f * (pz + z);
    bound[3 * n + f] = 0.5f * lane_sqrt(dx * dx + dy * dy + dz * dz) + radius;
  }
}

// weighted lanes of one chunk whose bounding spheres overlap
int chunk_survivors(const float* __restrict bm, const float* __restrict bn, const std::int32_t* __restrict weight,
                    std::size_t n) {
  int survivors = 0;
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < static_cast<std::size_t>(kChunkLanes); ++l) {
    const float dx = bm[l] - bn[l];
    const float dy = bm[n + l] - bn[n + l];
    const float dz = bm[2 * n + l] - bn[2 * n + l];
    const float reach = (bm[3 * n + l] + bn[3 * n + l]) * kBoundRelativeSlack + kBoundAbsoluteSlack;
    const int overlap = (dx * dx + dy * dy + dz * dz) < reach * reach ? 1 : 0;
    survivors += weight[l] & overlap;
  }
  return survivors;
}

}  // namespace

void cull_capsule_pairs(const BatchModel& model, BatchState& state, const std::int32_t* weight, bool count) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const std::size_t chunks = n / static_cast<std::size_t>(kChunkLanes);

  for (int j = 1; j < model.num_joints; ++j) {
    const std::size_t p = static_cast<std::size_t>(model.joint_parent[j]);
    bone_bound(state.world_position + p * 3 * n, state.world_position + static_cast<std::size_t>(j) * 3 * n,
               model.joint_radius[p], state.bone_bound + static_cast<std::size_t>(j) * 4 * n, state.lanes);
  }

  std::int64_t weighted_lanes = 0;
  for (std::size_t f = 0; f < n; ++f) weighted_lanes += weight[f];

  std::int64_t tested = 0;
  for (int k = 0; k < model.num_capsule_pairs; ++k) {
    const float* bm = state.bone_bound + static_cast<std::size_t>(model.capsule_m[k]) * 4 * n;
    const float* bn = state.bone_bound + static_cast<std::size_t>(model.capsule_n[k]) * 4 * n;
    std::uint8_t* live = state.capsule_live + static_cast<std::size_t>(k) * chunks;
    for (std::size_t ch = 0; ch < chunks; ++ch) {
      const std::size_t base = ch * static_cast<std::size_t>(kChunkLanes);
      const int survivors = chunk_survivors(bm + base, bn + base, weight + base, n);
      live[ch] = (survivors > 0 || !model.broadphase) ? 1 : 0;
      tested += survivors;
    }
  }
  if (count) {
    const std::int64_t total = weighted_lanes * model.num_capsule_pairs;
    if (!model.broadphase) tested = total;
    state.pairs_tested += tested;
    state.pairs_culled += total - tested;
  }
}

}  // namespace declash::engine::DECLASH_KERNEL_NS
