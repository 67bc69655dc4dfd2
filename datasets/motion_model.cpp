#include "datasets/motion_model.hpp"

// Every angle becomes a rotation about one body axis. With (left, up, forward) right-handed, a rotation
// by +a about `left` turns up towards forward, about `up` turns forward towards left, about `forward`
// turns left towards up. So a hanging limb (-up) swings forward under a negative turn about `left`, a
// left limb moves outwards under a positive turn about `forward` (a right limb under a negative one), and
// a left limb's front turns inwards under a negative turn about `up`. Hence the sigma = +1 / -1 factors.

#include <cmath>
#include <limits>
#include <numbers>

#include "datasets/seeded_random.hpp"
#include "datasets/skeletons.hpp"
#include "engine/portable_math.hpp"

namespace declash::datasets {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

constexpr double kPi = std::numbers::pi;

// Eigen::AngleAxisd's formula, with the portable sin and cos (libm's differ between CPUs in the last bit)
Quaterniond turn(const Vector3d& axis, double angle) {
  double s, c;
  engine::portable::sin_cos(0.5 * angle, s, c);
  return Quaterniond(c, s * axis.x(), s * axis.y(), s * axis.z());
}

// multiplies joint's local rotation by q on the right (a joint may carry several angles)
void apply(Quaterniond* local, int joint, const Quaterniond& q) {
  if (joint >= 0) local[joint] = local[joint] * q;
}

void set_parts(Rig& rig, std::initializer_list<int> joints, BodyPart part) {
  for (int j : joints) rig.joint_part[j] = part;
}

}  // namespace

const char* skeleton_kind_name(SkeletonKind kind) { return kind == SkeletonKind::robot ? "robot" : "smpl24"; }

engine::SkeletonSpec skeleton_spec(SkeletonKind kind) {
  return kind == SkeletonKind::robot ? robot_skeleton() : smpl24_skeleton();
}

Rig make_rig(SkeletonKind kind) {
  Rig rig;
  rig.kind = kind;
  if (kind == SkeletonKind::smpl24) {
    // joint indices of datasets/skeletons.cpp's SMPL table; each limb angle acts on one joint
    rig.num_joints = 24;
    rig.left = {1, 0, 0};
    rig.up = {0, 1, 0};
    rig.forward = {0, 0, 1};
    rig.standing_height = 0.93;
    for (int s = 0; s < 2; ++s) {
      rig.hip_flex[s] = rig.hip_abduct[s] = rig.hip_rotate[s] = 1 + s;
      rig.knee[s] = 4 + s;
      rig.ankle[s] = 7 + s;
      rig.collar[s] = 13 + s;
      rig.shoulder_flex[s] = rig.shoulder_abduct[s] = rig.shoulder_rotate[s] = 16 + s;
      rig.elbow[s] = 18 + s;
    }
    rig.spine[0] = 3;
    rig.spine[1] = 6;
    rig.spine[2] = 9;
    rig.num_spine = 3;
    rig.neck = 12;
    rig.arms_rest_sideways = true;
    rig.joint_part.assign(24, part_root);
    set_parts(rig, {1, 2, 4, 5, 7, 8, 10, 11}, part_legs);
    set_parts(rig, {3, 6, 9}, part_spine);
    set_parts(rig, {12, 15}, part_neck);
    set_parts(rig, {13, 16, 18, 20, 22}, part_left_arm);
    set_parts(rig, {14, 17, 19, 21, 23}, part_right_arm);
  } else {
    // the robot has one joint per angle, as its actuators do
    rig.num_joints = 25;
    rig.left = {0, 1, 0};
    rig.up = {0, 0, 1};
    rig.forward = {1, 0, 0};
    rig.standing_height = 1.05;
    for (int s = 0; s < 2; ++s) {
      const int leg = 6 * s;
      rig.hip_rotate[s] = 1 + leg;
      rig.hip_abduct[s] = 2 + leg;
      rig.hip_flex[s] = 3 + leg;
      rig.knee[s] = 4 + leg;
      rig.ankle[s] = 5 + leg;
      const int arm = 5 * s;
      rig.collar[s] = -1;
      rig.shoulder_flex[s] = 15 + arm;
      rig.shoulder_abduct[s] = 16 + arm;
      rig.shoulder_rotate[s] = 17 + arm;
      rig.elbow[s] = 18 + arm;
    }
    rig.spine[0] = 13;
    rig.spine[1] = rig.spine[2] = -1;
    rig.num_spine = 1;
    rig.neck = -1;
    rig.elbows_rest_flexed = true;
    rig.joint_part.assign(25, part_root);
    set_parts(rig, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, part_legs);
    set_parts(rig, {13}, part_spine);
    set_parts(rig, {14}, part_neck);
    set_parts(rig, {15, 16, 17, 18, 19}, part_left_arm);
    set_parts(rig, {20, 21, 22, 23, 24}, part_right_arm);
  }
  return rig;
}

void pose_from_angles(const Rig& rig, const BodyAngles& a, Quaterniond* local) {
  for (int j = 0; j < rig.num_joints; ++j) local[j] = Quaterniond::Identity();
  for (int s = 0; s < 2; ++s) {
    const double sigma = s == 0 ? 1.0 : -1.0;
    // legs: flexion, abduction, internal rotation, then knee and ankle
    apply(local, rig.hip_flex[s], turn(rig.left, -a.hip_flex[s]));
    apply(local, rig.hip_abduct[s], turn(rig.forward, sigma * a.hip_abduct[s]));
    apply(local, rig.hip_rotate[s], turn(rig.up, -sigma * a.hip_rotate[s]));
    apply(local, rig.knee[s], turn(rig.left, a.knee_flex[s]));
    apply(local, rig.ankle[s], turn(rig.left, -a.ankle_flex[s]));

    // arms: angles are relative to an arm hanging at the side with its elbow axis along `left`
    apply(local, rig.collar[s], turn(rig.forward, sigma * a.collar_raise[s]));
    apply(local, rig.shoulder_flex[s], turn(rig.left, -a.shoulder_flex[s]));
    apply(local, rig.shoulder_abduct[s], turn(rig.forward, sigma * a.shoulder_abduct[s]));
    apply(local, rig.shoulder_rotate[s], turn(rig.up, -sigma * a.shoulder_rotate[s]));
    if (rig.arms_rest_sideways) {
      // SMPL's rest arm points sideways: bring it down first, then the elbow flexes about `up` locally
      apply(local, rig.shoulder_rotate[s], turn(rig.forward, -sigma * kPi / 2));
      apply(local, rig.elbow[s], turn(rig.up, -sigma * a.elbow_flex[s]));
    } else if (rig.elbows_rest_flexed) {
      // the robot's rest forearm points forward, i.e. is already flexed by pi/2
      apply(local, rig.elbow[s], turn(rig.left, kPi / 2 - a.elbow_flex[s]));
    }
  }
  // spine: the bend is spread evenly over the spine joints
  const double n = rig.num_spine;
  for (int k = 0; k < rig.num_spine; ++k) {
    apply(local, rig.spine[k], turn(rig.left, -a.spine_lean / n));
    apply(local, rig.spine[k], turn(rig.forward, -a.spine_bend / n));
    apply(local, rig.spine[k], turn(rig.up, a.spine_twist / n));
  }
  apply(local, rig.neck, turn(rig.left, -a.neck_nod));
  apply(local, rig.neck, turn(rig.up, a.head_turn));
}

BodyAngles neutral_angles() {
  BodyAngles a;
  for (int s = 0; s < 2; ++s) {
    a.hip_flex[s] = 0.05;
    a.hip_abduct[s] = 0.05;
    a.knee_flex[s] = 0.1;
    a.shoulder_flex[s] = 0.05;
    a.shoulder_abduct[s] = 0.25;
    a.elbow_flex[s] = 0.3;
  }
  return a;
}

ClipMotion random_clip_motion(std::uint64_t seed, std::int64_t clip) {
  SeededRandom rng(seed, 0x6d6f74696f6eull /* "motion" */, static_cast<std::uint64_t>(clip));
  ClipMotion m;
  // 0 = walking, 1 = dancing: dancing swings the arms and torso more and travels less
  const double style = rng.uniform();
  m.gait_rate = 2 * kPi * rng.uniform(0.75, 1.1);
  m.gait_phase = rng.uniform(0, 2 * kPi);
  m.dance_rate = 2 * kPi * rng.uniform(0.3, 0.7);
  m.dance_phase = rng.uniform(0, 2 * kPi);

  m.hip_flex_bias = rng.uniform(0.02, 0.12);
  m.hip_flex_amp = rng.uniform(0.2, 0.45) * (1 - 0.4 * style);
  m.knee_bias = rng.uniform(0.05, 0.15);
  m.knee_amp = rng.uniform(0.3, 0.7);
  m.knee_lag = rng.uniform(0.8, 1.4);
  m.hip_abduct_bias = rng.uniform(0.03, 0.08);
  m.hip_abduct_amp = rng.uniform(0.0, 0.03);
  m.hip_rotate_amp = rng.uniform(0.0, 0.1);
  m.ankle_amp = rng.uniform(0.05, 0.2);

  m.arm_swing_amp = rng.uniform(0.1, 0.4) + style * rng.uniform(0.0, 0.4);
  m.arm_swing_bias = rng.uniform(-0.05, 0.15);
  m.arm_abduct_bias = rng.uniform(0.2, 0.35);
  m.arm_abduct_amp = style * rng.uniform(0.0, 0.3);
  m.arm_rotate_bias = rng.uniform(-0.1, 0.15);
  m.arm_rotate_amp = rng.uniform(0.0, 0.15);
  m.elbow_bias = rng.uniform(0.25, 0.6) + 0.3 * style;
  // keep the elbow flexed by at least 0.05 rad: never hyperextended
  m.elbow_amp = std::min(rng.uniform(0.05, 0.25) + 0.3 * style, m.elbow_bias - 0.05);
  m.collar_amp = rng.uniform(0.0, 0.06);

  m.twist_amp = rng.uniform(0.05, 0.15) + 0.15 * style;
  m.lean_bias = rng.uniform(0.0, 0.08);
  m.bend_amp = rng.uniform(0.0, 0.06) + 0.06 * style;
  m.nod_amp = rng.uniform(0.0, 0.12);
  m.turn_amp = rng.uniform(0.0, 0.3) + 0.2 * style;

  // the path: a circle a few meters across, somewhere within a few meters of the origin; its angular
  // wobble stays below half the mean rate, so the walker never stops or turns back
  m.path_center_f = rng.uniform(-4, 4);
  m.path_center_l = rng.uniform(-4, 4);
  m.path_radius = rng.uniform(2, 5);
  const double speed = rng.uniform(0.8, 1.4) * (1 - 0.6 * style);
  m.path_rate = rng.sign() * speed / m.path_radius;
  m.path_angle = rng.uniform(0, 2 * kPi);
  m.path_wobble_rate = rng.uniform(0.1, 0.3);
  m.path_wobble = rng.uniform(0.0, 0.5) * std::abs(m.path_rate) / m.path_wobble_rate;
  m.path_wobble_phase = rng.uniform(0, 2 * kPi);
  m.radius_wobble = rng.uniform(0.0, 0.5);
  m.radius_wobble_rate = rng.uniform(0.05, 0.2);
  m.radius_wobble_phase = rng.uniform(0, 2 * kPi);
  m.bob_amp = rng.uniform(0.01, 0.03);
  m.sink = rng.uniform(0.0, 0.03);
  return m;
}

BodyAngles base_angles(const ClipMotion& m, double t) {
  BodyAngles a;
  const double gait = m.gait_rate * t + m.gait_phase;
  const double dance = m.dance_rate * t + m.dance_phase;
  for (int s = 0; s < 2; ++s) {
    // the right side runs half a gait cycle behind the left
    const double phase = gait + s * kPi;
    a.hip_flex[s] = m.hip_flex_bias + m.hip_flex_amp * engine::portable::sin(phase);
    a.knee_flex[s] = m.knee_bias + m.knee_amp * 0.5 * (1 + engine::portable::sin(phase + m.knee_lag));
    a.hip_abduct[s] = m.hip_abduct_bias + m.hip_abduct_amp * engine::portable::sin(phase + 0.5);
    a.hip_rotate[s] = m.hip_rotate_amp * engine::portable::sin(phase + 1.0);
    a.ankle_flex[s] = m.ankle_amp * engine::portable::sin(phase - 0.6);
    // arms swing against the leg of their own side
    a.shoulder_flex[s] = m.arm_swing_bias - m.arm_swing_amp * engine::portable::sin(phase);
    a.shoulder_abduct[s] = m.arm_abduct_bias + m.arm_abduct_amp * 0.5 * (1 + engine::portable::sin(dance + s * kPi / 2));
    a.shoulder_rotate[s] = m.arm_rotate_bias + m.arm_rotate_amp * engine::portable::sin(dance + s);
    a.elbow_flex[s] = m.elbow_bias + m.elbow_amp * engine::portable::sin(phase + 0.4);
    a.collar_raise[s] = m.collar_amp * engine::portable::sin(dance + s * kPi);
  }
  a.spine_twist = m.twist_amp * engine::portable::sin(gait);
  a.spine_lean = m.lean_bias + 0.02 * engine::portable::sin(2 * gait);
  a.spine_bend = m.bend_amp * engine::portable::sin(dance);
  a.neck_nod = m.nod_amp * engine::portable::sin(2 * gait + 0.3);
  a.head_turn = m.turn_amp * engine::portable::sin(0.5 * dance + 1.0);
  return a;
}

void root_pose(const Rig& rig, const ClipMotion& m, double t, Quaterniond& rotation, Vector3d& translation) {
  // position on the wobbly circle and its velocity, both in closed form
  const double wobble_arg = m.path_wobble_rate * t + m.path_wobble_phase;
  const double radius_arg = m.radius_wobble_rate * t + m.radius_wobble_phase;
  const double angle = m.path_angle + m.path_rate * t + m.path_wobble * engine::portable::sin(wobble_arg);
  const double angle_rate = m.path_rate + m.path_wobble * m.path_wobble_rate * engine::portable::cos(wobble_arg);
  const double radius = m.path_radius + m.radius_wobble * engine::portable::sin(radius_arg);
  const double radius_rate = m.radius_wobble * m.radius_wobble_rate * engine::portable::cos(radius_arg);
  const double c = engine::portable::cos(angle), s = engine::portable::sin(angle);
  const double pos_f = m.path_center_f + radius * c;
  const double pos_l = m.path_center_l + radius * s;
  const double vel_f = radius_rate * c - radius * s * angle_rate;
  const double vel_l = radius_rate * s + radius * c * angle_rate;

  // face along the velocity; the pelvis bobs twice per gait cycle and sways a little
  const double gait = m.gait_rate * t + m.gait_phase;
  const double heading = engine::portable::atan2(vel_l, vel_f);
  rotation = turn(rig.up, heading) * turn(rig.forward, 0.04 * engine::portable::sin(gait)) *
             turn(rig.left, -0.02 * engine::portable::sin(2 * gait));
  const double height = rig.standing_height - m.sink + m.bob_amp * engine::portable::cos(2 * gait);
  translation = pos_f * rig.forward + pos_l * rig.left + height * rig.up;
}

Quaterniond slerp(const Quaterniond& from, const Quaterniond& to, double t) {
  // Eigen's Quaternion::slerp, step for step, with acos(d) as atan2(sqrt(1 - d^2), d) (both exact
  // operations but the portable atan2) and the portable sin
  constexpr double one = 1.0 - std::numeric_limits<double>::epsilon();
  const double d = from.dot(to);
  const double abs_d = std::abs(d);
  double scale0 = 1.0 - t, scale1 = t;
  if (abs_d < one) {
    const double theta = engine::portable::atan2(std::sqrt((1.0 - abs_d) * (1.0 + abs_d)), abs_d);
    const double sin_theta = engine::portable::sin(theta);
    scale0 = engine::portable::sin((1.0 - t) * theta) / sin_theta;
    scale1 = engine::portable::sin(t * theta) / sin_theta;
  }
  if (d < 0.0) scale1 = -scale1;
  return Quaterniond(scale0 * from.coeffs() + scale1 * to.coeffs());
}

const char* collision_kind_name(CollisionKind kind) {
  switch (kind) {
    case CollisionKind::legs_cross_left: return "legs_cross_left";
    case CollisionKind::legs_cross_right: return "legs_cross_right";
    case CollisionKind::forearm_torso_left: return "forearm_torso_left";
    case CollisionKind::forearm_torso_right: return "forearm_torso_right";
    case CollisionKind::forearms_cross: return "forearms_cross";
    case CollisionKind::hand_head_left: return "hand_head_left";
    case CollisionKind::hand_head_right: return "hand_head_right";
    case CollisionKind::hand_thigh_left: return "hand_thigh_left";
    case CollisionKind::hand_thigh_right: return "hand_thigh_right";
  }
  return "unknown";
}

BodyAngles collision_target(CollisionKind kind, double u) {
  BodyAngles a = neutral_angles();
  switch (kind) {
    case CollisionKind::legs_cross_left:
    case CollisionKind::legs_cross_right: {
      // one leg adducts across the other, just in front of it
      const int s = kind == CollisionKind::legs_cross_left ? 0 : 1;
      const int o = 1 - s;
      a.hip_flex[s] = 0.1;
      a.hip_abduct[s] = 0.05 - 0.7 * u;
      a.knee_flex[s] = 0.1;
      a.hip_flex[o] = 0.06;
      a.hip_abduct[o] = 0.03;
      a.knee_flex[o] = 0.05;
      break;
    }
    case CollisionKind::forearm_torso_left:
    case CollisionKind::forearm_torso_right: {
      // forearm forward at belly height, then turned inwards through the trunk
      const int s = kind == CollisionKind::forearm_torso_left ? 0 : 1;
      a.shoulder_flex[s] = 0.15;
      a.shoulder_abduct[s] = 0.1;
      a.shoulder_rotate[s] = -0.2 + 1.9 * u;
      a.elbow_flex[s] = 1.35;
      break;
    }
    case CollisionKind::forearms_cross: {
      // both forearms turn inwards, one a little lower, until they cross
      for (int s = 0; s < 2; ++s) {
        a.shoulder_flex[s] = 0.35;
        a.shoulder_abduct[s] = 0.1;
        a.shoulder_rotate[s] = -0.2 + 1.6 * u;
      }
      a.elbow_flex[0] = 1.45;
      a.elbow_flex[1] = 1.5;
      break;
    }
    case CollisionKind::hand_head_left:
    case CollisionKind::hand_head_right: {
      // upper arm forward, elbow folded so the hand is by the face, then swung across into it
      const int s = kind == CollisionKind::hand_head_left ? 0 : 1;
      a.shoulder_flex[s] = 1.6;
      a.shoulder_abduct[s] = -0.5 - 1.1 * u;
      a.shoulder_rotate[s] = 0.0;
      a.elbow_flex[s] = 2.45;
      break;
    }
    case CollisionKind::hand_thigh_left:
    case CollisionKind::hand_thigh_right: {
      // the thigh lifts forward and the arm reaches across its front
      const int s = kind == CollisionKind::hand_thigh_left ? 0 : 1;
      a.shoulder_flex[s] = 0.1;
      a.shoulder_abduct[s] = 0.1 - 0.8 * u;
      a.elbow_flex[s] = 0.1;
      a.hip_flex[s] = 0.6;
      a.knee_flex[s] = 0.6;
      a.spine_lean = 0.15;
      break;
    }
  }
  return a;
}

unsigned collision_parts(CollisionKind kind) {
  constexpr unsigned legs = 1u << part_legs, spine = 1u << part_spine, neck = 1u << part_neck;
  constexpr unsigned left = 1u << part_left_arm, right = 1u << part_right_arm;
  switch (kind) {
    case CollisionKind::legs_cross_left:
    case CollisionKind::legs_cross_right: return legs;
    case CollisionKind::forearm_torso_left: return spine | left;
    case CollisionKind::forearm_torso_right: return spine | right;
    case CollisionKind::forearms_cross: return left | right;
    case CollisionKind::hand_head_left: return neck | left;
    case CollisionKind::hand_head_right: return neck | right;
    case CollisionKind::hand_thigh_left: return spine | legs | left;
    case CollisionKind::hand_thigh_right: return spine | legs | right;
  }
  return 0;
}

}  // namespace declash::datasets
