#include "engine/batch_state.hpp"

#include <cstdint>

#include "engine/assert.hpp"
#include "engine/portable_math.hpp"

namespace declash::engine {
namespace {

constexpr std::size_t kAlignFloats = 16;  // 64-byte column starts

std::size_t round_up(std::size_t value, std::size_t multiple) { return (value + multiple - 1) / multiple * multiple; }

// hands out 64-byte aligned, disjoint sub-arrays of one vector sized in advance
template <class T>
class Carver {
 public:
  explicit Carver(std::vector<T>& storage) : storage_(storage) {}
  void plan(std::size_t count) { total_ += round_up(count, kAlignFloats); }
  void allocate() { storage_.assign(total_ + 64, T{}); }  // + 64 covers the alignment skew
  T* take(std::size_t count) {
    T* base = storage_.data();
    const auto address = reinterpret_cast<std::uintptr_t>(base);
    const std::size_t skew = (64 - address % 64) % 64 / sizeof(T);
    T* out = base + skew + used_;
    used_ += round_up(count, kAlignFloats);
    DECLASH_ASSERT(used_ <= total_);
    return out;
  }

 private:
  std::vector<T>& storage_;
  std::size_t total_ = 0;
  std::size_t used_ = 0;
};

}  // namespace

int batch_lanes(int batch_frames) {
  DECLASH_ASSERT(batch_frames > 0);
  return static_cast<int>(round_up(static_cast<std::size_t>(batch_frames), kChunkLanes));
}

int max_sphere_pairs(int max_joints) { return max_joints * (max_joints - 1) / 2; }
int max_capsule_pairs(int max_joints) { return max_joints > 2 ? (max_joints - 1) * (max_joints - 2) / 2 : 0; }

BatchModelStore::BatchModelStore(int max_joints) : max_joints_(max_joints) {
  DECLASH_ASSERT(max_joints > 0);
  const auto joints = static_cast<std::size_t>(max_joints);
  const auto spheres = static_cast<std::size_t>(max_sphere_pairs(max_joints));
  const auto capsules = static_cast<std::size_t>(max_capsule_pairs(max_joints));
  ints_.assign(2 * joints + 2 * spheres + 2 * capsules, 0);
  floats_.assign((5 + kJointFloats) * joints + spheres + capsules, 0.0f);
}

const BatchModel& BatchModelStore::bind(const Skeleton& skel, const Params& params, bool broadphase) {
  return bind_inflated(skel, params, broadphase, 0.0f);
}

void BatchModelStore::link_inflated(const BatchModel* inflated) { model_.inflated = inflated; }

const BatchModel& BatchModelStore::bind_inflated(const Skeleton& skel, const Params& params, bool broadphase,
                                                 float radius_growth) {
  DECLASH_ASSERT(radius_growth >= 0.0f);
  DECLASH_ASSERT(skel.num_joints > 0 && skel.num_joints <= max_joints_);
  const auto joints = static_cast<std::size_t>(skel.num_joints);
  const std::size_t spheres = skel.sphere_pairs.size();
  const std::size_t capsules = skel.capsule_pairs.size();
  DECLASH_ASSERT(spheres <= static_cast<std::size_t>(max_sphere_pairs(max_joints_)));
  DECLASH_ASSERT(capsules <= static_cast<std::size_t>(max_capsule_pairs(max_joints_)));

  std::int32_t* parent = ints_.data();
  std::int32_t* sphere_i = parent + joints;
  std::int32_t* sphere_j = sphere_i + spheres;
  std::int32_t* capsule_m = sphere_j + spheres;
  std::int32_t* capsule_n = capsule_m + capsules;
  float* offset = floats_.data();
  float* radius = offset + 3 * joints;
  float* bone_radius = radius + joints;
  float* sphere_reach = bone_radius + joints;
  float* capsule_reach = sphere_reach + spheres;
  std::int32_t* motion = capsule_n + capsules;
  float* constants = capsule_reach + capsules;
  const bool has_dofs = !skel.joint_dof.empty();
  for (std::size_t j = 0; has_dofs && j < joints; ++j) {
    motion[j] = joint_motion(skel.joint_dof[j]);
    joint_constants(skel.joint_dof[j], constants + j * kJointFloats);
  }
  model_.joint_motion = has_dofs ? motion : nullptr;
  model_.joint_constants = has_dofs ? constants : nullptr;

  for (std::size_t j = 0; j < joints; ++j) {
    parent[j] = skel.joint_parent[j];
    // + 0.0f is exact, so bind() gives the radii of the skeleton bit for bit
    radius[j] = skel.joint_radius[j] + radius_growth;
    bone_radius[j] = skel.bone_radius[j] + radius_growth;
    for (std::size_t c = 0; c < 3; ++c) offset[3 * j + c] = skel.joint_offset[3 * j + c];
  }
  // reaches are summed in float exactly as the scalar reference sums r_i + r_j
  for (std::size_t k = 0; k < spheres; ++k) {
    sphere_i[k] = skel.sphere_pairs[k].i;
    sphere_j[k] = skel.sphere_pairs[k].j;
    sphere_reach[k] = radius[sphere_i[k]] + radius[sphere_j[k]];
  }
  for (std::size_t k = 0; k < capsules; ++k) {
    capsule_m[k] = skel.capsule_pairs[k].m;
    capsule_n[k] = skel.capsule_pairs[k].n;
    capsule_reach[k] = bone_radius[capsule_m[k]] + bone_radius[capsule_n[k]];
  }

  model_.num_joints = skel.num_joints;
  model_.joint_parent = parent;
  model_.joint_offset = offset;
  model_.joint_radius = radius;
  model_.bone_radius = bone_radius;
  model_.num_sphere_pairs = static_cast<int>(spheres);
  model_.sphere_i = sphere_i;
  model_.sphere_j = sphere_j;
  model_.sphere_reach = sphere_reach;
  model_.num_capsule_pairs = static_cast<int>(capsules);
  model_.capsule_m = capsule_m;
  model_.capsule_n = capsule_n;
  model_.capsule_reach = capsule_reach;
  model_.lambda = params.lambda;
  model_.step_size = params.step_size;
  model_.steps = params.steps;
  model_.quat_norm_tolerance = params.quat_norm_tolerance;
  model_.renormalize = params.renormalize;
  model_.broadphase = broadphase;
  model_.inflated = nullptr;
  model_.margin = 2.0f * radius_growth;
  // the pull-back share is a fraction: clamp it into [0, 1]
  model_.prior_weight = params.prior_weight < 0.0f ? 0.0f : (params.prior_weight > 1.0f ? 1.0f : params.prior_weight);
  model_.relax_steps = params.relax_steps < 0 ? 0 : params.relax_steps;
  model_.joint_caps = params.max_joint_change > 0.0f ? BatchModel::kJointCapLevels : 0;
  // the setting is in degrees; the first cap is held as a float radian, as the kernels' floats are
  double cap = double(float(double(params.max_joint_change) * (3.14159265358979323846 / 180.0)));
  for (int level = 0; level < model_.joint_caps; ++level, cap *= BatchModel::kJointCapGrowth) {
    double sin_half = 0.0, cos_half = 1.0;
    portable::sin_cos(0.5 * cap, sin_half, cos_half);
    model_.joint_cap_cos_half[level] = float(cos_half);
    model_.joint_cap_sin_half[level] = float(sin_half);
  }
  return model_;
}

const BatchModel& BatchModelStore::model() const { return model_; }

BatchStateStore::BatchStateStore(int max_joints, int batch_frames) {
  DECLASH_ASSERT(max_joints > 0);
  const int lanes = batch_lanes(batch_frames);
  const auto n = static_cast<std::size_t>(lanes);
  const auto joints = static_cast<std::size_t>(max_joints);
  const auto capsules = static_cast<std::size_t>(max_capsule_pairs(max_joints));
  const std::size_t chunks = n / kChunkLanes;

  // per-joint columns, then per-lane columns
  const auto spheres = static_cast<std::size_t>(max_sphere_pairs(max_joints));
  const std::size_t joint_columns[] = {4, 9, 3, 3, 3, 4, 4, 4, 4};
  Carver<float> floats(floats_);
  for (std::size_t c : joint_columns) floats.plan(joints * c * n);
  for (int k = 0; k < 4; ++k) floats.plan(n);
  floats.plan(5 * n);
  floats.plan(3 * joints * 6 * (chunks + 1));
  floats.allocate();
  Carver<std::int32_t> ints(ints_);
  for (int k = 0; k < 7; ++k) ints.plan(n);
  ints.plan(spheres + 1);
  ints.plan(capsules + 1);
  ints.allocate();
  Carver<std::uint8_t> bytes(bytes_);
  bytes.plan(spheres * chunks + 1);
  bytes.plan(capsules * chunks + 1);
  bytes.allocate();

  state_.lanes = lanes;
  state_.max_joints = max_joints;
  state_.local_q = floats.take(joints * 4 * n);
  state_.world_rotation = floats.take(joints * 9 * n);
  state_.world_position = floats.take(joints * 3 * n);
  state_.force = floats.take(joints * 3 * n);
  state_.moment = floats.take(joints * 3 * n);
  state_.gradient = floats.take(joints * 4 * n);
  state_.origin_q = floats.take(joints * 4 * n);
  state_.accepted_q = floats.take(joints * 4 * n);
  state_.anchor_q = floats.take(joints * 4 * n);
  state_.energy_sphere = floats.take(n);
  state_.energy_capsule = floats.take(n);
  state_.energy_total = floats.take(n);
  state_.penetration = floats.take(n);
  state_.lane_sum = floats.take(5 * n);
  state_.pair_box = floats.take(3 * joints * 6 * (chunks + 1));
  state_.valid = ints.take(n);
  state_.renormalized = ints.take(n);
  state_.active = ints.take(n);
  state_.steps = ints.take(n);
  state_.moving = ints.take(n);
  state_.reverting = ints.take(n);
  state_.cleared = ints.take(n);
  state_.live_sphere_pairs = ints.take(spheres + 1);
  state_.live_capsule_pairs = ints.take(capsules + 1);
  state_.sphere_live = bytes.take(spheres * chunks + 1);
  state_.capsule_live = bytes.take(capsules * chunks + 1);
  state_.max_capsule_pairs = static_cast<int>(capsules);
}

BatchState& BatchStateStore::state() { return state_; }
const BatchState& BatchStateStore::state() const { return state_; }

}  // namespace declash::engine
