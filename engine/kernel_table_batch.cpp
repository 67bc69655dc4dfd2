// The table of one ISA variant's kernels, named by DECLASH_KERNEL_TABLE (batch_kernels_baseline or
// batch_kernels_avx2, set by engine/CMakeLists.txt). Everything it points to lives in DECLASH_KERNEL_NS.

#include "engine/batch_kernels.hpp"

namespace declash::engine {

const BatchKernels& DECLASH_KERNEL_TABLE() {
  static const BatchKernels table = {
      DECLASH_KERNEL_ISA_NAME,
      &DECLASH_KERNEL_NS::gather_frames,
      &DECLASH_KERNEL_NS::scatter_frames,
      &DECLASH_KERNEL_NS::forward_kinematics,
      &DECLASH_KERNEL_NS::cull_pairs,
      &DECLASH_KERNEL_NS::energy,
      &DECLASH_KERNEL_NS::energy_gradient,
      &DECLASH_KERNEL_NS::repair,
      &DECLASH_KERNEL_NS::gather_frames_xyzw,
  };
  return table;
}

}  // namespace declash::engine
