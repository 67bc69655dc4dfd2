#pragma once
// The kernels of one ISA variant, declared inside DECLASH_KERNEL_NS so that the baseline and AVX2
// objects never share a symbol. Only the kernel TUs include this; everyone else goes through
// BatchKernels (engine/batch_state.hpp).

#include <cstdint>

#include "engine/batch_state.hpp"
#include "engine/simd.hpp"

namespace declash::engine::DECLASH_KERNEL_NS {

// engine/fk_batch.cpp
void gather_frames(const BatchModel& model, BatchState& state, const float* rotations,
                   const std::int64_t* frame_index, int count);
void gather_frames_xyzw(const BatchModel& model, BatchState& state, const float* rotations,
                        const std::int64_t* frame_index, int count);
void scatter_frames(const BatchModel& model, const BatchState& state, float* rotations,
                    const std::int64_t* frame_index, int count);
void forward_kinematics(const BatchModel& model, BatchState& state);

// engine/broadphase_batch.cpp
void cull_pairs(const BatchModel& model, BatchState& state, const std::int32_t* weight, bool count);

// engine/energy_batch.cpp
void energy(const BatchModel& model, BatchState& state, std::int64_t* pair_hits);
void energy_gradient(const BatchModel& model, BatchState& state);

// engine/joint_constraints_batch.cpp: joint-space repair (no-ops when every joint is a ball).
// constrain_gradient keeps the part of each joint's gradient its joint can follow; project_joints puts
// the lanes of mask back on their joints' hinge circles, within range, and fixed joints at their frames.
void constrain_gradient(const BatchModel& model, BatchState& state);
void project_joints(const BatchModel& model, BatchState& state, const std::int32_t* mask);

// engine/repair_batch.cpp: the method's batch kernel, then the final energies
void repair(const BatchModel& model, BatchState& state, Method method, std::int64_t* pair_hits);

// the batch kernel of each method (engine/methods/<name>_kernel.cpp), registered in repair()
void repair_seed(const BatchModel& model, BatchState& state);
void repair_separate(const BatchModel& model, BatchState& state);

}  // namespace declash::engine::DECLASH_KERNEL_NS
