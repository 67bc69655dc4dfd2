#pragma once
// Slide joints across the engine's boundary (engine/joint_dof.hpp, "The slide chart"): files hold a slide's
// rotation slot as its frame F and its position in /frames/joint_position; the engine reads the position
// from the slot, as a chart quaternion. The pipeline puts a block's slides on their charts before any
// kernel sees it and takes them off before it is written, so every reader and writer sees files as MuJoCo
// does, and every repair method moves slides with no code of its own.

#include <span>
#include <vector>

#include "engine/frame_stats.hpp"
#include "engine/joint_dof.hpp"
#include "engine/pipeline/motion.hpp"

namespace declash::engine {

class SlideCharts {
 public:
  explicit SlideCharts(const SkeletonSpec& skeleton);
  bool empty() const { return joint_.empty(); }

  // Writes each frame's slide positions (block.joint_position; 0 for a block without coordinates) into
  // the slides' slots as chart quaternions, keeping the slots' bits in `kept` (resized, reused).
  void put_on(FrameBlock& block, std::vector<float>& kept) const;
  // The inverse, after the engine: a frame whose pose moved (engine/frame_stats.hpp's pose_moved) gets the position
  // its chart stands for and the frame F in the slot; every other frame gets its slots' bits back.
  void take_off(FrameBlock& block, const std::vector<float>& kept, std::span<const FrameStats> stats) const;

 private:
  int joints_ = 0;
  int coordinates_ = 0;
  std::vector<int> joint_;   // the slide joints, in joint order
  std::vector<int> offset_;  // where each one's position sits in a frame's coordinates
  std::vector<JointDof> dof_;
};

}  // namespace declash::engine
