// Batched repair: the kernel table's repair entry. It runs the batch kernel of the method (one per method,
// engine/methods/<name>_kernel.cpp) and then the final energies of the frames as they will be written.

#include "engine/batch_kernels.hpp"

namespace declash::engine::DECLASH_KERNEL_NS {

void repair(const BatchModel& model, BatchState& state, Method method, std::int64_t* pair_hits) {
  switch (method) {
    case Method::seed:
      repair_seed(model, state);
      break;
    case Method::separate:
      repair_separate(model, state);
      break;
  }
  // every written joint on its own degrees of freedom, within range (no-op without joint frames)
  project_joints(model, state, state.valid);
  // final energies of the frames as they will be written, over every valid lane
  forward_kinematics(model, state);
  cull_pairs(model, state, state.valid, false);
  energy(model, state, pair_hits);
}

}  // namespace declash::engine::DECLASH_KERNEL_NS

