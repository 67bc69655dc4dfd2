#pragma once
// The built-in skeletons of the generated corpora, defined in code from readable numbers.

#include "engine/skeleton.hpp"

namespace declash::datasets {

// SMPL's 24-joint tree with its mean-shape offsets (Y up, +X the subject's left, meters), transcribed
// from the public numbers in Stanford-TML/EDGE; the rest root offset puts the pelvis at standing height.
engine::SkeletonSpec smpl24_skeleton();

// A Unitree-H1-like humanoid robot (Z up, meters): 3-joint hips, knee, ankle, torso, 3-joint shoulders,
// elbow, with hand and foot tips, and explicit link radii as robot collision capsules have.
engine::SkeletonSpec robot_skeleton();

}  // namespace declash::datasets
