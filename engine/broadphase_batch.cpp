// Broadphase: which sphere and capsule pairs can penetrate on which sub-batch of kChunkLanes frames.
//
// A batch holds consecutive frames, and a body moves little within a few frames, so the test works on
// axis-aligned boxes that hold a joint (or a bone) over a whole chunk, not frame by frame:
//   joint box  J_j  = [min, max] of x_j over the chunk's weighted lanes (per axis),
//   sphere box S_i  = J_i grown by r_i,      bone box B_m = J_p u J_m grown by r_p  (p = parent of m).
// Capsule m lies inside B_m in every lane of the chunk, sphere i inside S_i, so a pair can only
// penetrate in some lane when its two boxes overlap. Every box also grows by a slack (kSlack, 10 um,
// far above float rounding of root-relative positions at meter scale) so that rounding in the exact
// test never reports a penetration the boxes ruled out.
//
// Two levels: the boxes of the whole batch (the union of its chunks' boxes) rule out most pairs with one
// test each; a pair that survives is tested per chunk. The pairs with at least one live chunk are
// listed in table order (live_sphere_pairs, live_capsule_pairs), so the energy kernels visit only them
// and add their terms in the same order as the scalar reference. A culled lane's exact result would be
// a penetration of +0, which adds +0 to every sum, so culling never changes a bit of any result
// (BroadphaseNeverChangesResults).
//
// The counters (pairs_tested, pairs_culled) are per frame, so that they do not depend on how frames fall
// into chunks (the batch size): a capsule pair-frame counts as tested when the pair's boxes over that
// frame alone overlap. The exact test runs on whole live chunks, a few more pair-frames than that.
//
// Lanes whose weight is 0 (invalid or padding frames in detection, finished frames in repair) still
// widen the box of a chunk that has a weighted lane, which is conservative; a chunk without weighted
// lanes gets an empty box and is never live.
//
// Vectorisation: the per-chunk range of a column is two 8-wide loads, a min and a max, and a 3-step
// shuffle reduction (GCC vector extensions: AVX registers with x86-64-v3, pairs of SSE registers in the
// baseline build). The pair tests are scalar, one per pair per batch, and per chunk for the few pairs
// whose batch boxes overlap.

#include <cstring>
#include <limits>

#include "engine/batch_kernels.hpp"

namespace declash::engine::DECLASH_KERNEL_NS {
namespace {

constexpr std::size_t kChunk = static_cast<std::size_t>(kChunkLanes);
constexpr float kSlack = 1e-5f;  // meters
constexpr float kEmptyLow = std::numeric_limits<float>::infinity();
static_assert(kChunkLanes == 16, "column_range reduces 16 lanes as two 8-wide vectors");

#if !defined(__clang__)
// the 8-wide helpers below have internal linkage and are inlined, so the baseline build's note that
// passing AVX-sized vectors without AVX changes the ABI concerns no call that exists
#pragma GCC diagnostic ignored "-Wpsabi"
#endif
using Float8 = float __attribute__((vector_size(32)));
using Int8 = std::int32_t __attribute__((vector_size(32)));

Float8 load8(const float* p) {
  Float8 v;
  __builtin_memcpy(&v, p, sizeof(v));
  return v;
}
// lane-wise std::min / std::max (b < a ? b : a, a < b ? b : a) as masks, which both GCC and clang accept
Float8 min8(Float8 a, Float8 b) {
  const Int8 take_b = b < a;
  return (Float8)(((Int8)b & take_b) | ((Int8)a & ~take_b));
}
Float8 max8(Float8 a, Float8 b) {
  const Int8 take_b = a < b;
  return (Float8)(((Int8)b & take_b) | ((Int8)a & ~take_b));
}
#if defined(__clang__)
#define DECLASH_SWAP8(v, a, b, c, d, e, f, g, h) __builtin_shufflevector(v, v, a, b, c, d, e, f, g, h)
#else
#define DECLASH_SWAP8(v, a, b, c, d, e, f, g, h) __builtin_shuffle(v, Int8{a, b, c, d, e, f, g, h})
#endif

// lowest and highest value of the 16 lanes at x
void column_range(const float* __restrict x, float& low, float& high) {
  const Float8 a = load8(x), b = load8(x + 8);
  Float8 lo = min8(a, b), hi = max8(a, b);
  lo = min8(lo, DECLASH_SWAP8(lo, 4, 5, 6, 7, 0, 1, 2, 3));
  hi = max8(hi, DECLASH_SWAP8(hi, 4, 5, 6, 7, 0, 1, 2, 3));
  lo = min8(lo, DECLASH_SWAP8(lo, 2, 3, 0, 1, 6, 7, 4, 5));
  hi = max8(hi, DECLASH_SWAP8(hi, 2, 3, 0, 1, 6, 7, 4, 5));
  lo = min8(lo, DECLASH_SWAP8(lo, 1, 0, 3, 2, 5, 4, 7, 6));
  hi = max8(hi, DECLASH_SWAP8(hi, 1, 0, 3, 2, 5, 4, 7, 6));
  low = lo[0];
  high = hi[0];
}
#undef DECLASH_SWAP8

// Boxes are stored [joint][6][chunks + 1]: low xyz then high xyz, per chunk, then the whole batch's.
struct BoxLayout {
  std::size_t chunks;
  std::size_t stride() const { return chunks + 1; }
  std::size_t at(std::size_t joint, std::size_t bound, std::size_t chunk) const {
    return (joint * 6 + bound) * stride() + chunk;
  }
};

// joint boxes of every chunk (empty where no lane is weighted) and of the batch
void joint_boxes(const BatchModel& model, const BatchState& state, const std::int32_t* weight, const BoxLayout& layout,
                 float* __restrict box) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const std::size_t joints = static_cast<std::size_t>(model.num_joints);
  for (std::size_t ch = 0; ch < layout.chunks; ++ch) {
    std::int32_t weighted = 0;
    for (std::size_t l = 0; l < kChunk; ++l) weighted |= weight[ch * kChunk + l];
    for (std::size_t j = 0; j < joints; ++j) {
      for (std::size_t c = 0; c < 3; ++c) {
        float low = kEmptyLow, high = -kEmptyLow;
        if (weighted) column_range(state.world_position + (j * 3 + c) * n + ch * kChunk, low, high);
        box[layout.at(j, c, ch)] = low;
        box[layout.at(j, c + 3, ch)] = high;
      }
    }
  }
  for (std::size_t j = 0; j < joints; ++j) {
    for (std::size_t c = 0; c < 3; ++c) {
      float low = kEmptyLow, high = -kEmptyLow;
      for (std::size_t ch = 0; ch < layout.chunks; ++ch) {
        low = lane_min(low, box[layout.at(j, c, ch)]);
        high = lane_max(high, box[layout.at(j, c + 3, ch)]);
      }
      box[layout.at(j, c, layout.chunks)] = low;
      box[layout.at(j, c + 3, layout.chunks)] = high;
    }
  }
}

// out = (box of joint a, united with the box of joint b) grown by `grow`, for every chunk and the batch
void grown_box(const float* __restrict joint_box, std::size_t a, std::size_t b, float grow, const BoxLayout& layout,
               float* __restrict out) {
  for (std::size_t c = 0; c < 3; ++c) {
    for (std::size_t ch = 0; ch <= layout.chunks; ++ch) {
      const float low = lane_min(joint_box[layout.at(a, c, ch)], joint_box[layout.at(b, c, ch)]);
      const float high = lane_max(joint_box[layout.at(a, c + 3, ch)], joint_box[layout.at(b, c + 3, ch)]);
      out[(c * layout.stride()) + ch] = low - grow;
      out[((c + 3) * layout.stride()) + ch] = high + grow;
    }
  }
}

// whether boxes u and v (6 rows of `stride`) overlap at column ch
bool overlap(const float* __restrict u, const float* __restrict v, std::size_t stride, std::size_t ch) {
  bool all = true;
  for (std::size_t c = 0; c < 3; ++c)
    all &= (u[c * stride + ch] <= v[(c + 3) * stride + ch]) & (v[c * stride + ch] <= u[(c + 3) * stride + ch]);
  return all;
}

// live[ch] for one pair from its two boxes; returns the number of live chunks
int pair_chunks(const float* u, const float* v, const BoxLayout& layout, bool broadphase, std::uint8_t* live) {
  if (!broadphase) {
    std::memset(live, 1, layout.chunks);
    return static_cast<int>(layout.chunks);
  }
  if (!overlap(u, v, layout.stride(), layout.chunks)) return 0;
  int count = 0;
  for (std::size_t ch = 0; ch < layout.chunks; ++ch) {
    live[ch] = overlap(u, v, layout.stride(), ch) ? 1 : 0;
    count += live[ch];
  }
  return count;
}

// weighted lanes of one chunk where the boxes of bones [a1, b1] (grown by r1) and [a2, b2] (grown by r2)
// overlap in that lane alone: the frame-level count, which unlike the chunk's liveness does not depend
// on which frames share a chunk
int frame_overlaps(const float* __restrict a1, const float* __restrict b1, float r1, const float* __restrict a2,
                   const float* __restrict b2, float r2, const std::int32_t* __restrict weight, std::size_t n) {
  int count = 0;
  #pragma GCC ivdep  // lanes are independent: column k of lane f is only ever read or written by lane f
  for (std::size_t l = 0; l < kChunk; ++l) {
    std::int32_t all = weight[l];
    for (std::size_t c = 0; c < 3; ++c) {
      const std::size_t i = c * n + l;
      const float low1 = lane_min(a1[i], b1[i]) - r1, high1 = lane_max(a1[i], b1[i]) + r1;
      const float low2 = lane_min(a2[i], b2[i]) - r2, high2 = lane_max(a2[i], b2[i]) + r2;
      all &= (low1 <= high2 ? 1 : 0) & (low2 <= high1 ? 1 : 0);
    }
    count += all;
  }
  return count;
}

}  // namespace

void cull_pairs(const BatchModel& model, BatchState& state, const std::int32_t* weight, bool count) {
  const std::size_t n = static_cast<std::size_t>(state.lanes);
  const BoxLayout layout{n / kChunk};
  const std::size_t box_floats = 6 * layout.stride();
  const std::size_t joints = static_cast<std::size_t>(model.num_joints);
  float* joint_box = state.pair_box;
  float* sphere_box = joint_box + joints * box_floats;
  float* bone_box = sphere_box + joints * box_floats;

  joint_boxes(model, state, weight, layout, joint_box);
  for (std::size_t j = 0; j < joints; ++j) {
    grown_box(joint_box, j, j, model.joint_radius[j] + kSlack, layout, sphere_box + j * box_floats);
    if (j == 0) continue;
    const std::size_t p = static_cast<std::size_t>(model.joint_parent[j]);
    grown_box(joint_box, p, j, model.bone_radius[j] + kSlack, layout, bone_box + j * box_floats);
  }

  state.num_live_sphere_pairs = 0;
  for (int k = 0; k < model.num_sphere_pairs; ++k) {
    std::uint8_t* live = state.sphere_live + static_cast<std::size_t>(k) * layout.chunks;
    const float* u = sphere_box + static_cast<std::size_t>(model.sphere_i[k]) * box_floats;
    const float* v = sphere_box + static_cast<std::size_t>(model.sphere_j[k]) * box_floats;
    if (pair_chunks(u, v, layout, model.broadphase, live) > 0) state.live_sphere_pairs[state.num_live_sphere_pairs++] = k;
  }

  state.num_live_capsule_pairs = 0;
  std::int64_t tested = 0;
  for (int k = 0; k < model.num_capsule_pairs; ++k) {
    std::uint8_t* live = state.capsule_live + static_cast<std::size_t>(k) * layout.chunks;
    const float* u = bone_box + static_cast<std::size_t>(model.capsule_m[k]) * box_floats;
    const float* v = bone_box + static_cast<std::size_t>(model.capsule_n[k]) * box_floats;
    if (pair_chunks(u, v, layout, model.broadphase, live) == 0) continue;
    state.live_capsule_pairs[state.num_live_capsule_pairs++] = k;
    if (!count) continue;
    const std::size_t m = static_cast<std::size_t>(model.capsule_m[k]), mn = static_cast<std::size_t>(model.capsule_n[k]);
    const std::size_t pm = static_cast<std::size_t>(model.joint_parent[m]);
    const std::size_t pn = static_cast<std::size_t>(model.joint_parent[mn]);
    const float* x = state.world_position;
    for (std::size_t ch = 0; ch < layout.chunks; ++ch) {
      if (!live[ch]) continue;
      const std::size_t base = ch * kChunk;
      tested += frame_overlaps(x + pm * 3 * n + base, x + m * 3 * n + base, model.bone_radius[m] + kSlack,
                               x + pn * 3 * n + base, x + mn * 3 * n + base, model.bone_radius[mn] + kSlack,
                               weight + base, n);
    }
  }
  if (count) {
    std::int64_t weighted_lanes = 0;
    for (std::size_t f = 0; f < n; ++f) weighted_lanes += weight[f];
    const std::int64_t total = weighted_lanes * model.num_capsule_pairs;
    if (!model.broadphase) tested = total;  // every pair-frame reaches the exact test
    state.pairs_tested += tested;
    state.pairs_culled += total - tested;
  }
}

}  // namespace declash::engine::DECLASH_KERNEL_NS
