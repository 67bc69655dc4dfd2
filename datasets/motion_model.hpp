#pragma once
// The closed-form body motion behind the synthetic corpora: a rig that maps anatomical angles (hip
// flexion, elbow flexion, spine twist...) onto the joints of a built-in skeleton, a periodic walking /
// dancing motion per clip, and the target poses of the self-collisions the generator blends in.
//
// Angles are radians and follow anatomy, the same for both skeletons: flexion moves a limb forward
// (the knee and elbow bend), abduction moves it away from the midline, internal rotation turns its front
// towards the midline. Side index 0 is the subject's left, 1 the right. The rig expresses each angle as a
// rotation about one of the body axes (left, up, forward), which are the skeleton's own axes: SMPL is
// Y up with +X left and +Z forward, the robot Z up with +Y left and +X forward.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "engine/skeleton.hpp"

namespace declash::datasets {

enum class SkeletonKind : std::uint8_t {
  smpl24,  // SMPL-like 24 joints, Y up, radii from the rho rule
  robot,   // H1-like humanoid robot, Z up, explicit link radii
};

const char* skeleton_kind_name(SkeletonKind kind);
engine::SkeletonSpec skeleton_spec(SkeletonKind kind);

// One pose in anatomical terms, radians. [2] arrays are (left, right).
struct BodyAngles {
  double hip_flex[2] = {0, 0};
  double hip_abduct[2] = {0, 0};
  double hip_rotate[2] = {0, 0};       // internal rotation
  double knee_flex[2] = {0, 0};        // >= 0
  double ankle_flex[2] = {0, 0};
  double collar_raise[2] = {0, 0};     // shrug (SMPL only)
  double shoulder_flex[2] = {0, 0};    // arm forward from hanging at the side
  double shoulder_abduct[2] = {0, 0};  // arm sideways from hanging at the side
  double shoulder_rotate[2] = {0, 0};  // internal rotation
  double elbow_flex[2] = {0, 0};       // 0 = straight arm, pi/2 = forearm forward
  double spine_twist = 0;              // about the up axis, spread over the spine joints
  double spine_lean = 0;               // forward
  double spine_bend = 0;               // sideways, towards the left
  double neck_nod = 0;                 // forward (SMPL only)
  double head_turn = 0;                // towards the left (SMPL only)
};

// Body parts, to say which joints a collision pose takes over (bit 1 << part).
enum BodyPart : std::uint8_t { part_root = 0, part_legs, part_spine, part_neck, part_left_arm, part_right_arm };

// Where each anatomical angle acts on one skeleton. Joint indices are -1 where the skeleton has none.
struct Rig {
  SkeletonKind kind = SkeletonKind::smpl24;
  int num_joints = 0;
  Eigen::Vector3d left, up, forward;   // body axes in skeleton coordinates, right-handed (left x up = forward)
  double standing_height = 0;          // rest pelvis height above the feet, meters
  int hip_flex[2], hip_abduct[2], hip_rotate[2], knee[2], ankle[2];
  int collar[2], shoulder_flex[2], shoulder_abduct[2], shoulder_rotate[2], elbow[2];
  int spine[3];
  int num_spine = 0;
  int neck = -1;
  bool arms_rest_sideways = false;     // SMPL's T-pose: the rest arm points along +-left
  bool elbows_rest_flexed = false;     // the robot's rest forearm points forward
  std::vector<std::uint8_t> joint_part;  // [J] BodyPart of each joint
};

Rig make_rig(SkeletonKind kind);

// Local joint rotations of a pose: local[0] (the root) is the identity, every other joint gets the
// product of its angles' rotations. local has rig.num_joints entries.
void pose_from_angles(const Rig& rig, const BodyAngles& angles, Eigen::Quaterniond* local);

// A relaxed standing pose: arms slightly away from the body, elbows and knees a little bent.
BodyAngles neutral_angles();

// The seeded parameters of one clip's motion (all angles radians, frequencies rad/s, lengths meters).
struct ClipMotion {
  double gait_rate = 0;        // rad/s of the gait phase
  double gait_phase = 0;
  double hip_flex_bias = 0, hip_flex_amp = 0;
  double knee_bias = 0, knee_amp = 0, knee_lag = 0;
  double hip_abduct_bias = 0, hip_abduct_amp = 0;
  double hip_rotate_amp = 0;
  double ankle_amp = 0;
  double arm_swing_amp = 0, arm_swing_bias = 0;
  double arm_abduct_bias = 0, arm_abduct_amp = 0;
  double arm_rotate_bias = 0, arm_rotate_amp = 0;
  double elbow_bias = 0, elbow_amp = 0;
  double collar_amp = 0;
  double dance_rate = 0, dance_phase = 0;  // a second, slower rhythm for arms, spine and head
  double twist_amp = 0, lean_bias = 0, bend_amp = 0;
  double nod_amp = 0, turn_amp = 0;
  // root path: a wobbly circle of radius path_radius around path_center, walked at path_rate rad/s
  double path_center_f = 0, path_center_l = 0;
  double path_radius = 0, path_rate = 0, path_angle = 0;
  double path_wobble = 0, path_wobble_rate = 0, path_wobble_phase = 0;
  double radius_wobble = 0, radius_wobble_rate = 0, radius_wobble_phase = 0;
  double bob_amp = 0, sink = 0;
};

// Draws clip `clip`'s parameters from the seed; walking-like and dancing-like styles mix per clip.
ClipMotion random_clip_motion(std::uint64_t seed, std::int64_t clip);

// The pose at time t seconds into the clip.
BodyAngles base_angles(const ClipMotion& motion, double t);

// Root rotation (heading along the path, small sway) and root translation at time t.
void root_pose(const Rig& rig, const ClipMotion& motion, double t, Eigen::Quaterniond& rotation,
               Eigen::Vector3d& translation);

// The self-collisions the generator blends in.
enum class CollisionKind : std::uint8_t {
  legs_cross_left,      // left leg adducts across the right
  legs_cross_right,
  forearm_torso_left,   // left forearm swings through the belly
  forearm_torso_right,
  forearms_cross,       // both forearms cross in front of the body
  hand_head_left,       // left hand into the face
  hand_head_right,
  hand_thigh_left,      // left hand pushes into the left thigh
  hand_thigh_right,
};
inline constexpr int kCollisionKindCount = 9;
// Eigen's slerp with the portable transcendentals (engine/portable_math.hpp): the same bits on every CPU
Eigen::Quaterniond slerp(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to, double t);

const char* collision_kind_name(CollisionKind kind);

// Target pose of a collision at intensity u in [0, 1]: the penetration grows with u (after first contact).
// Only the parts in collision_parts(kind) are taken from it; the rest of the body keeps moving.
BodyAngles collision_target(CollisionKind kind, double u);
// Bit mask (1 << BodyPart) of the parts a collision takes over: every joint between the colliding limbs,
// so that the depth of the targeted contact does not depend on the rest of the motion.
unsigned collision_parts(CollisionKind kind);

}  // namespace declash::datasets
