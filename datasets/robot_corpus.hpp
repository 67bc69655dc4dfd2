#pragma once
// A joint-angle corpus for any robot skeleton (one with joint_dof, as io/robot readers make it): smooth
// trajectories of every hinge and slide within its range (two sinusoids around the range's middle), ball
// joints swinging a little, the root standing at its rest height and turning slowly; in a fraction of
// the frames the angles are blended towards a pose that drives two collision shapes into each other
// (a pair of the skeleton's listed_pairs, else any two geom capsules that do not share a body chain
// joint), found by projected gradient descent on the angles between the two shapes. Every angle stays
// within its range (a blend of two in-range poses). Same options, same frames, on any machine.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/pipeline/memory_frames.hpp"

namespace declash::datasets {

struct RobotCorpusOptions {
  std::int64_t frames = 3000;
  int clips = 4;
  std::uint64_t seed = 1;
  double colliding_fraction = 0.3;
  float fps = 30.0f;
  double depth = 0.02;  // meters the two shapes are pushed into each other at full blend (when reachable)
};

struct RobotCollisionWindow {
  std::int64_t start = 0;   // global frame
  std::int64_t length = 0;
  std::string pair;         // "a ~ b" (shape names)
  double reached = 0.0;     // the pair's surface distance at full blend, meters (negative: penetrating)
};

struct RobotCorpus {
  engine::MotionData data;                    // joint_position filled
  std::vector<RobotCollisionWindow> windows;  // the stretches driven into collision
};

// Throws std::invalid_argument when the skeleton has no joint_dof or the options are out of range.
RobotCorpus generate_robot_corpus(const engine::SkeletonSpec& skeleton, const RobotCorpusOptions& options);

}  // namespace declash::datasets
