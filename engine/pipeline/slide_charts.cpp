#include "engine/pipeline/slide_charts.hpp"

#include <algorithm>

#include "engine/assert.hpp"

namespace declash::engine {

SlideCharts::SlideCharts(const SkeletonSpec& skeleton) : joints_(static_cast<int>(skeleton.joint_parent.size())) {
  const std::vector<JointDof>& dofs = skeleton.joint_dof;
  const std::vector<int> offsets = coordinate_offsets(dofs, &coordinates_);
  for (std::size_t j = 1; j < dofs.size(); ++j) {
    if (dofs[j].type != DofType::slide) continue;
    joint_.push_back(static_cast<int>(j));
    offset_.push_back(offsets[j]);
    dof_.push_back(dofs[j]);
  }
}

void SlideCharts::put_on(FrameBlock& block, std::vector<float>& kept) const {
  if (empty()) return;
  const std::size_t frames = static_cast<std::size_t>(block.count);
  const std::size_t slides = joint_.size();
  const bool has_positions = !block.joint_position.empty();
  DECLASH_ASSERT(!has_positions || block.joint_position.size() == frames * static_cast<std::size_t>(coordinates_));
  kept.resize(frames * slides * 4);
  for (std::size_t f = 0; f < frames; ++f) {
    for (std::size_t k = 0; k < slides; ++k) {
      float* slot = block.local_rotation.data() + (f * static_cast<std::size_t>(joints_) + static_cast<std::size_t>(joint_[k])) * 4;
      std::copy_n(slot, 4, kept.data() + (f * slides + k) * 4);
      const double position =
          has_positions ? block.joint_position[f * static_cast<std::size_t>(coordinates_) + static_cast<std::size_t>(offset_[k])] : 0.0;
      const std::array<double, 4> q = slide_chart_rotation(dof_[k], position);
      for (std::size_t c = 0; c < 4; ++c) slot[c] = static_cast<float>(q[c]);
    }
  }
}

void SlideCharts::take_off(FrameBlock& block, const std::vector<float>& kept, std::span<const FrameStats> stats) const {
  if (empty()) return;
  const std::size_t frames = static_cast<std::size_t>(block.count);
  const std::size_t slides = joint_.size();
  DECLASH_ASSERT(stats.size() == frames && kept.size() == frames * slides * 4);
  const bool has_positions = !block.joint_position.empty();
  for (std::size_t f = 0; f < frames; ++f) {
    const bool moved = pose_moved(stats[f].status);
    for (std::size_t k = 0; k < slides; ++k) {
      float* slot = block.local_rotation.data() + (f * static_cast<std::size_t>(joints_) + static_cast<std::size_t>(joint_[k])) * 4;
      if (!moved) {
        std::copy_n(kept.data() + (f * slides + k) * 4, 4, slot);
        continue;
      }
      if (has_positions)
        block.joint_position[f * static_cast<std::size_t>(coordinates_) + static_cast<std::size_t>(offset_[k])] =
            slide_chart_position(dof_[k], slot);
      std::copy_n(dof_[k].frame.begin(), 4, slot);
    }
  }
}

}  // namespace declash::engine
