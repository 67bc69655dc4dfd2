#pragma once
// Anthropometric collision radii for human rigs, by joint-name patterns (README, "Collision shapes").
//
// Each joint is classified as the body segment that starts at it (BVH and Mixamo name a joint after
// the bone that leaves it: LeftForeArm sits at the elbow; SMPL names the joint itself: L_Elbow also
// starts the forearm), so joint j's sphere takes that segment's radius and bone [parent(j), j] takes
// its parent's segment radius. Radii are ANSUR II male means for a 1.756 m stature, scaled by the
// stature the rig's own limb lengths imply (Winter's segment-length fractions of height).

#include <string>
#include <vector>

#include "engine/skeleton.hpp"

namespace declash::engine {

enum class BodySegment : int {
  unknown,   // not placed: the rho rule, with a warning
  none,      // placed but no collider: helper (twist, share, roll), facial, finger bones, a static root
  end,       // an end site or tip: the sphere of its parent's segment, no segment of its own
  pelvis, trunk, neck, head, clavicle, upper_arm, forearm, hand, thigh, shin, foot, toe,
};

const char* body_segment_name(BodySegment s);

struct BodySegmentRadius {
  float sphere;   // meters at the reference stature, at the joint that starts the segment
  float capsule;  // meters at the reference stature, along the segment
};

// Radii of a segment at the reference stature (kBodyReferenceHeight); zero for unknown/none/end.
BodySegmentRadius body_segment_radius(BodySegment s);
inline constexpr float kBodyReferenceHeight = 1.756f;

// Classifies every joint of a rig by its name (and its neighbours' names, where a family's words are
// ambiguous: SMPL's L_Shoulder starts the upper arm, Mixamo's LeftShoulder the clavicle).
std::vector<BodySegment> classify_body_segments(const SkeletonSpec& spec);

// The stature the rig's limbs imply, meters: the median over its upper arms, forearms, thighs and shins
// (a bone from a segment's start to the next segment's start) of length / Winter's fraction of height;
// 0 when the rig has none of them.
float estimate_body_height(const SkeletonSpec& spec, const std::vector<BodySegment>& segment);

}  // namespace declash::engine
