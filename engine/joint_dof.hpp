#pragma once
// Joint frames and degrees of freedom: what a robot description adds to the skeleton model (README,
// "Robots"). Joint j's local rotation (relative to its parent's frame) is
//   local_j = frame_j * dof_j(coordinates),
// frame_j a fixed rotation (a URDF joint's origin rpy, an MJCF body's orientation) and dof_j the joint's
// own motion: a rotation about `axis` by the angle (hinge), a quaternion (ball, within a cone when it has a
// range), none (fixed, slide). A slide joint instead moves its child along `axis` (in the joint's frame):
//   x_j = x_p + R_p (t_j + s F_j axis),  R_j = R_p F_j,  s its position in meters.
// The root (joint 0) is free: its rotation and translation are the frame's own and a repair never moves
// them. A skeleton without joint_dof (BVH, SMPL, declash's own rigs) is a free root and ball joints.
//
// A skeleton's coordinates, in joint order, are MuJoCo's qpos without the root: one angle per hinge
// (radians), one position per slide (meters), four values (w, x, y, z) per ball joint, none for fixed
// joints and the root.

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace declash::engine {

enum class DofType : std::uint8_t { ball = 0, hinge = 1, slide = 2, fixed = 3, free = 4 };

// "ball", "hinge", "slide", "fixed", "free"
const char* dof_type_name(DofType type);
std::optional<DofType> parse_dof_type(std::string_view name);

struct JointDof {
  DofType type = DofType::ball;
  std::array<float, 3> axis{0.0f, 0.0f, 1.0f};   // hinge, slide: unit axis in the joint's frame
  // hinge: radians, slide: meters; ball: 0 and the cone's largest angle in radians (ball_has_cone)
  float lower = -std::numeric_limits<float>::infinity();
  float upper = std::numeric_limits<float>::infinity();
  std::array<float, 4> frame{1.0f, 0.0f, 0.0f, 0.0f};     // fixed rotation (w, x, y, z), unit

  bool limited() const { return lower > -std::numeric_limits<float>::infinity() || upper < std::numeric_limits<float>::infinity(); }
  // true when a repair may change this joint's rotation
  bool rotates() const { return type == DofType::ball || type == DofType::hinge; }
};

// Coordinates of one joint of this type: hinge and slide 1, ball 4, fixed and free 0.
int coordinate_count(DofType type);

// Offset of each joint's coordinates in a frame's coordinate row ([J]), and their total.
std::vector<int> coordinate_offsets(const std::vector<JointDof>& dofs, int* total = nullptr);

// Empty when dofs (sized J, or empty) is valid: the root free (or a ball, for skeletons written before
// joint frames existed), no other joint free, unit axes and frames, lower <= upper, nothing NaN.
// Otherwise a message naming the joint, e.g. "joint 4 (left_knee_joint): hinge axis is not a unit vector".
std::string validate_joint_dofs(const std::vector<JointDof>& dofs, const std::vector<std::string>& joint_name);

// Joint j's local rotation (w, x, y, z) from its coordinates (coordinate_count values at `coords`).
// A ball's quaternion is normalised; fixed and slide joints give their frame.
std::array<double, 4> joint_local_rotation(const JointDof& dof, const double* coords);

// The coordinates that give `local` (w, x, y, z): a hinge's angle is the twist of frame^-1 * local about
// its axis, taken within pi of `hint` (the angle it had before, so a continuous joint keeps its turns);
// a ball's quaternion is frame^-1 * local on the side of `hint` (4 values, or nullptr: w >= 0); slide
// joints keep *hint (0 without one).
void joint_coordinates(const JointDof& dof, const float* local, const double* hint, double* coords);

// How the repair kernels treat a joint: its quaternion moves freely (a ball without a range; the root,
// which no kernel writes), within a cone (a ball with a range: at most `upper` radians from its frame),
// along its hinge's circle, not at all (fixed), or as a slide on its chart (below).
enum JointMotion : std::int32_t { kMotionFree = 0, kMotionHinge = 1, kMotionNone = 2, kMotionCone = 3, kMotionSlide = 4 };
JointMotion joint_motion(const JointDof& dof);

// The slide chart. Inside the engine a slide joint's position s rides in its quaternion slot, as a point
// of a hinge's circle: q = cos(psi) F + sin(psi) A (A = F * (0, axis)) with s = L tan(psi), L =
// kSlideChartLength. Every repair method's steps, caps, blends and projections then move a slide exactly
// as they move a hinge, with no code of their own; FK reads the slot as the rotation F and the
// translation s along the axis, and the gradient along the circle is dE/ds ds/dpsi. The chart reaches
// |s| <= kSlideChartReach (an unbounded slide is bounded there). The pipeline puts each frame's slides on
// their charts before the engine sees it and takes them off after (engine/pipeline/slide_charts.hpp):
// files hold the rotation F in the slot and s in /frames/joint_position, as MuJoCo does.
inline constexpr double kSlideChartLength = 1.0;  // meters per unit of tan(psi)
inline constexpr double kSlideChartReach = 100.0; // meters
// The chart quaternion (w, x, y, z) of position s (clipped to the chart's reach).
std::array<double, 4> slide_chart_rotation(const JointDof& dof, double position);
// The position a chart quaternion stands for: L (A . q) / (F . q).
double slide_chart_position(const JointDof& dof, const float* q);

// A ball joint's range is a cone: lower is 0 and upper the largest angle (radians) it may turn from its
// frame, as MuJoCo's ball `range`. Below a half turn it limits the joint; at a half turn or more, or
// unbounded, it does not.
bool ball_has_cone(const JointDof& dof);

// The constants the kernels project a joint with, as floats. For every joint its frame F (w, x, y, z).
// A hinge: A = F * (0, axis), the range's centre half-angle (cos, sin), the cosine of its half-width in
// half-angles, the lower and upper bounds' half-angles (cos, sin each), and 1 when the range is narrower
// than a full turn (else 0). A cone: the cosine and sine of half its largest angle. A slide: a hinge's
// constants on its chart (its range [lower, upper] as the arc psi in [atan(lower / L), atan(upper / L)]),
// and its direction F axis in the parent's frame times L.
inline constexpr int kJointFloats = 20;
enum HingeField : int { kHingeF = 0, kHingeA = 4, kHingeCentre = 8, kHingeCosHalfWidth = 10, kHingeLower = 11,
                        kHingeUpper = 13, kHingeLimited = 15 };
enum SlideField : int { kSlideDirection = 16 };
enum ConeField : int { kConeF = 0, kConeCosHalf = 8, kConeSinHalf = 9 };
void joint_constants(const JointDof& dof, float* out);

// One frame's local rotations ([J][4] w, x, y, z) put on their joints' degrees of freedom, with the
// same float arithmetic as the batch kernels' projection (engine/joint_constraints_batch.cpp): hinges on
// their circles and within range (slides on their charts' arcs), balls within their cones, fixed joints at
// their frames. motion and constants as in BatchModel.
void project_frame_to_joints(int joints, const std::int32_t* motion, const float* constants, float* frame);

// Rewrites a frame's coordinates (as coordinate_offsets lays them out) from its local rotations ([J][4]
// w, x, y, z), each taken nearest its old value: after a repair moved the frame.
void refresh_coordinates(const std::vector<JointDof>& dofs, const std::vector<int>& offsets, const float* local_rotation,
                         double* coords);

}  // namespace declash::engine
