#pragma once
// The model and data of the batched SoA engine, as plain structs of raw pointers that the kernel
// translation units (compiled once per ISA) can read without touching std::vector or Eigen, plus the
// owning stores that allocate them once.
//
// Layout: a batch holds `lanes` frames (batch_frames rounded up to kChunkLanes; the padding lanes hold
// identity frames with valid = 0). Per-joint columns are [joint][component][lane]: component c of
// joint j of lane f sits at column_base + (j * components + c) * lanes + f.
//
// Positions and rotations are relative to the root (root at the origin, identity root rotation): E and
// its gradient are invariant to the root's pose, and float32 stays precise far from the origin.
//
// Kernel TUs include this header; it must keep no inline functions (the two ISA variants would
// otherwise share one out-of-line copy, compiled for whichever ISA the linker saw first).

#include <cstdint>
#include <vector>

#include "engine/params.hpp"
#include "engine/skeleton.hpp"

namespace declash::engine {

// Frames per broadphase sub-batch: a pair is skipped for these lanes when none of them can touch.
// Every batch is padded to a multiple of it, which is also a multiple of every vector width we use.
inline constexpr int kChunkLanes = 16;

// The per-skeleton tables, copied out of a Skeleton by BatchModelStore::bind (no allocation there).
struct BatchModel {
  int num_joints = 0;
  const std::int32_t* joint_parent = nullptr;  // [J], -1 for the root
  const float* joint_offset = nullptr;         // [J*3] rest local translations, meters
  const float* joint_radius = nullptr;         // [J] sphere radii, meters
  const float* bone_radius = nullptr;          // [J] capsule radius of bone [x_parent(j), x_j], meters; 0 for the root

  int num_sphere_pairs = 0;
  const std::int32_t* sphere_i = nullptr;      // [S] joint indices
  const std::int32_t* sphere_j = nullptr;
  const float* sphere_reach = nullptr;         // [S] r_i + r_j, meters

  int num_capsule_pairs = 0;
  const std::int32_t* capsule_m = nullptr;     // [C] bone (= child joint) indices
  const std::int32_t* capsule_n = nullptr;
  const float* capsule_reach = nullptr;        // [C] bone_radius[m] + bone_radius[n], meters

  // joint-space repair (engine/joint_dof.hpp): how each joint may move, or null when every joint is a
  // ball. A hinge's rotations are the great circle q = c F + s A of R^4 (F its frame, A = F * (0, axis)),
  // its range an arc of it; a ball with a range turns at most that angle from its frame F (a cone); a
  // slide rides such a circle too, its chart (FK reads its position from it); a fixed joint keeps F.
  const std::int32_t* joint_motion = nullptr;     // [J] JointMotion
  const float* joint_constants = nullptr;         // [J][kJointFloats] (engine/joint_dof.hpp, joint_constants)

  float lambda = 1.0f;                // weight of the capsule energy
  float step_size = 0.05f;            // eta
  int steps = 120;                    // gradient steps per colliding frame
  float quat_norm_tolerance = 1e-3f;  // |q| must lie in [1 - tol, 1 + tol]
  bool renormalize = false;           // normalise out-of-tolerance finite nonzero quaternions instead
  bool broadphase = true;             // false: every capsule pair-frame reaches the exact test

  // method separate (engine/repair_batch.cpp): the optimiser descends on `inflated`, these same tables
  // with every radius grown by margin / 2 (so every reach by margin); null means this model (margin 0)
  const BatchModel* inflated = nullptr;
  float margin = 0.0f;                // meters of clearance the optimiser aims for
  float prior_weight = 0.0f;          // in [0, 1]: share of the deviation from the original pull back per step
  int relax_steps = 0;                // halvings of the final move back towards the original (0: none)
  // least change (issue 12): the caps on a joint's turn from its original that separate tries in turn,
  // params.max_joint_change times kJointCapGrowth^level (then none); joint_caps = 0: no cap at all. cos and
  // sin of half of each, computed once with engine/portable_math.hpp (the same bits everywhere)
  static constexpr int kJointCapLevels = 6;
  static constexpr double kJointCapGrowth = 1.3;
  int joint_caps = 0;
  float joint_cap_cos_half[kJointCapLevels] = {};
  float joint_cap_sin_half[kJointCapLevels] = {};
};

// The mutable data of one batch. All pointers come from one BatchStateStore.
struct BatchState {
  int lanes = 0;          // frames per batch, a multiple of kChunkLanes
  int max_joints = 0;

  float* local_q = nullptr;        // [J][4][lanes] local quaternions (w, x, y, z), identity in invalid lanes
  float* world_rotation = nullptr; // [J][9][lanes] row-major R_j (root-relative)
  float* world_position = nullptr; // [J][3][lanes] x_j (root-relative), meters
  float* force = nullptr;          // [J][3][lanes] dE/dx_j, then subtree sums F_j
  float* moment = nullptr;         // [J][3][lanes] subtree sums M_j = sum x_d x f_d
  float* gradient = nullptr;       // [J][4][lanes] tangent gradient dE/dq_j (0 for the root)
  float* origin_q = nullptr;       // [J][4][lanes] method separate: local_q as the repair found it
  float* accepted_q = nullptr;     // [J][4][lanes] method separate: the last accepted iterate
  // [J][4][lanes] method separate, with joint caps: the unit poses no joint may turn further than a cap
  // from, when `anchored` (the frames' originals, which a polish no longer starts from); else origin_q
  float* anchor_q = nullptr;
  bool anchored = false;
  float* lane_sum = nullptr;       // [5][lanes] method separate: per-lane sums and line-search state

  float* energy_sphere = nullptr;   // [lanes] m^2
  float* energy_capsule = nullptr;  // [lanes] m^2, before lambda
  float* energy_total = nullptr;    // [lanes] sphere + lambda * capsule
  float* penetration = nullptr;     // [lanes] deepest single penetration, meters

  std::int32_t* valid = nullptr;        // [lanes] 1 for a real, valid frame
  std::int32_t* renormalized = nullptr; // [lanes] 1 when gather normalised some quaternion of the frame
  std::int32_t* active = nullptr;       // [lanes] repair mask; also the broadphase lane weight
  std::int32_t* steps = nullptr;        // [lanes] gradient steps taken
  std::int32_t* moving = nullptr;       // [lanes] method separate: the lane steps this round
  std::int32_t* reverting = nullptr;    // [lanes] method separate: the lane's last step was rejected
  std::int32_t* cleared = nullptr;      // [lanes] method separate: the descent cleared the lane

  // broadphase (engine/broadphase_batch.cpp): boxes, then which pairs may penetrate on which chunk
  float* pair_box = nullptr;            // [3][J][6][lanes / kChunkLanes + 1] joint, sphere and bone boxes
  std::uint8_t* sphere_live = nullptr;  // [S][lanes / kChunkLanes] 1 when the pair's boxes overlap there
  std::uint8_t* capsule_live = nullptr; // [C][lanes / kChunkLanes]
  std::int32_t* live_sphere_pairs = nullptr;   // [S] pairs with a live chunk, in table order
  std::int32_t* live_capsule_pairs = nullptr;  // [C]
  int num_live_sphere_pairs = 0;
  int num_live_capsule_pairs = 0;
  int max_capsule_pairs = 0;

  // broadphase pair-frames over weighted lanes, accumulated by cull_pairs when counting
  std::int64_t pairs_tested = 0;
  std::int64_t pairs_culled = 0;
};

// Owns the tables of a BatchModel, sized for max_joints at construction.
class BatchModelStore {
 public:
  explicit BatchModelStore(int max_joints);
  // Copies skel's tables and the relevant params; allocates nothing.
  // Precondition: skel.num_joints <= max_joints (asserted).
  const BatchModel& bind(const Skeleton& skel, const Params& params, bool broadphase);
  // As bind, with every radius grown by radius_growth meters (>= 0): the optimiser's model of method
  // separate, bound with radius_growth = margin / 2.
  const BatchModel& bind_inflated(const Skeleton& skel, const Params& params, bool broadphase, float radius_growth);
  // Points the bound model's `inflated` at another store's model (null: none); allocates nothing.
  void link_inflated(const BatchModel* inflated);
  const BatchModel& model() const;

 private:
  int max_joints_;
  std::vector<std::int32_t> ints_;
  std::vector<float> floats_;
  BatchModel model_;
};

// Owns every buffer of a BatchState for batches of batch_frames frames of at most max_joints joints.
class BatchStateStore {
 public:
  BatchStateStore(int max_joints, int batch_frames);
  BatchState& state();
  const BatchState& state() const;

 private:
  std::vector<float> floats_;
  std::vector<std::int32_t> ints_;
  std::vector<std::uint8_t> bytes_;
  BatchState state_;
};

// Number of lanes of a batch of batch_frames frames (rounded up to kChunkLanes, at least one chunk).
int batch_lanes(int batch_frames);
// Upper bounds on the pair tables of a skeleton with J joints.
int max_sphere_pairs(int max_joints);
int max_capsule_pairs(int max_joints);

// The kernels of one ISA, chosen once per BatchEngine. Every entry works on lanes [0, state.lanes).
struct BatchKernels {
  const char* isa = "";
  // Transposes count <= lanes AoS frames [count][J][4] (wxyz) into local_q, validating each frame
  // (valid / renormalized) and padding the rest with identity frames. frame_index (nullable) picks
  // frames frame_index[f] of rotations instead of frames 0..count-1.
  void (*gather)(const BatchModel&, BatchState&, const float* rotations, const std::int64_t* frame_index,
                 int count);
  // Writes lanes [0, count) of local_q back as AoS frames (the inverse of gather).
  void (*scatter)(const BatchModel&, const BatchState&, float* rotations, const std::int64_t* frame_index,
                  int count);
  // world_rotation and world_position from local_q.
  void (*forward_kinematics)(const BatchModel&, BatchState&);
  // Sphere and capsule pairs that may penetrate, per chunk, from world_position over the lanes with
  // nonzero weight (valid or active); when count is true, adds the weighted capsule pair-frames whose
  // boxes overlap in that frame to pairs_tested, the rest to pairs_culled.
  void (*cull_pairs)(const BatchModel&, BatchState&, const std::int32_t* weight, bool count);
  // Energies and penetration from world_position on the pairs and chunks cull_pairs kept; pair_hits (nullable, [S + C]) gets
  // +1 per valid lane where the pair penetrates.
  void (*energy)(const BatchModel&, BatchState&, std::int64_t* pair_hits);
  // Energies, then force / moment / gradient for every lane.
  void (*energy_gradient)(const BatchModel&, BatchState&);
  // Repair of every valid lane in place with `method` (seed: DESIGN §1.6; separate: engine/methods/separate_kernel.cpp,
  // which descends on model.inflated): on return local_q holds the repaired frames, steps the steps taken
  // and the energy columns the final energies (of `model`, without margin); pair_hits as in energy.
  void (*repair)(const BatchModel&, BatchState&, Method method, std::int64_t* pair_hits);
  // gather of frames stored (x, y, z, w): the same columns as gather of their wxyz copy
  void (*gather_xyzw)(const BatchModel&, BatchState&, const float* rotations, const std::int64_t* frame_index,
                      int count);
};

const BatchKernels& batch_kernels_baseline();
#if DECLASH_KERNEL_AVX2
// x86-64 builds only (engine/CMakeLists.txt); callers check cpu_has_avx2() first
const BatchKernels& batch_kernels_avx2();
#endif

}  // namespace declash::engine
