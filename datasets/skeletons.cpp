#include "datasets/skeletons.hpp"

namespace declash::datasets {

engine::SkeletonSpec smpl24_skeleton() {
  engine::SkeletonSpec spec;
  spec.joint_name = {"Pelvis", "L_Hip", "R_Hip", "Spine1", "L_Knee", "R_Knee", "Spine2", "L_Ankle",
                     "R_Ankle", "Spine3", "L_Foot", "R_Foot", "Neck", "L_Collar", "R_Collar", "Head",
                     "L_Shoulder", "R_Shoulder", "L_Elbow", "R_Elbow", "L_Wrist", "R_Wrist", "L_Hand", "R_Hand"};
  spec.joint_parent = {-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19, 20, 21};
  spec.joint_offset = {
      0.0f, 0.93f, 0.0f,  // pelvis at standing height (SMPL's own table has 0 here)
      0.05858135f, -0.08228004f, -0.01766408f,
      -0.06030973f, -0.09051332f, -0.01354254f,
      0.00443945f, 0.12440352f, -0.03838522f,
      0.04345142f, -0.38646945f, 0.008037f,
      -0.04325663f, -0.38368791f, -0.00484304f,
      0.00448844f, 0.1379564f, 0.02682033f,
      -0.01479032f, -0.42687458f, -0.037428f,
      0.01905555f, -0.4200455f, -0.03456167f,
      -0.00226458f, 0.05603239f, 0.00285505f,
      0.04105436f, -0.06028581f, 0.12204243f,
      -0.03483987f, -0.06210566f, 0.13032329f,
      -0.0133902f, 0.21163553f, -0.03346758f,
      0.07170245f, 0.11399969f, -0.01889817f,
      -0.08295366f, 0.11247234f, -0.02370739f,
      0.01011321f, 0.08893734f, 0.05040987f,
      0.12292141f, 0.04520509f, -0.019046f,
      -0.11322832f, 0.04685326f, -0.00847207f,
      0.2553319f, -0.01564902f, -0.02294649f,
      -0.26012748f, -0.01436928f, -0.03126873f,
      0.26570925f, 0.01269811f, -0.00737473f,
      -0.26910836f, 0.00679372f, -0.00602676f,
      0.08669055f, -0.01063603f, -0.01559429f,
      -0.0887537f, -0.00865157f, -0.01010708f,
  };
  return spec;
}

engine::SkeletonSpec robot_skeleton() {
  engine::SkeletonSpec spec;
  // joint, parent, offset (meters, Z up), link radius. A joint's radius is its sphere and the capsule
  // radius of the bones to its children, so the short motor links (hip yaw/roll, shoulder pitch/roll)
  // and the pelvis and torso struts get thin radii: with thick ones neighbouring links overlap at rest.
  // The torso joint sits 10 cm above the pelvis (H1 has it at the pelvis) so that the torso and hip
  // struts do not meet in a point, which would collide in every pose.
  struct Joint {
    const char* name;
    int parent;
    float x, y, z, radius;
  };
  const Joint joints[] = {
      {"pelvis", -1, 0.0f, 0.0f, 1.05f, 0.03f},
      {"left_hip_yaw", 0, 0.0f, 0.0875f, -0.1742f, 0.03f},
      {"left_hip_roll", 1, 0.0395f, 0.0f, 0.0f, 0.008f},
      {"left_hip_pitch", 2, 0.0f, 0.1154f, 0.0f, 0.06f},
      {"left_knee", 3, 0.0f, 0.0f, -0.4f, 0.05f},
      {"left_ankle", 4, 0.0f, 0.0f, -0.4f, 0.04f},
      {"left_toe", 5, 0.12f, 0.0f, -0.06f, 0.03f},
      {"right_hip_yaw", 0, 0.0f, -0.0875f, -0.1742f, 0.03f},
      {"right_hip_roll", 7, 0.0395f, 0.0f, 0.0f, 0.008f},
      {"right_hip_pitch", 8, 0.0f, -0.1154f, 0.0f, 0.06f},
      {"right_knee", 9, 0.0f, 0.0f, -0.4f, 0.05f},
      {"right_ankle", 10, 0.0f, 0.0f, -0.4f, 0.04f},
      {"right_toe", 11, 0.12f, 0.0f, -0.06f, 0.03f},
      {"torso", 0, 0.0f, 0.0f, 0.1f, 0.03f},
      {"head", 13, 0.0f, 0.0f, 0.52f, 0.09f},
      {"left_shoulder_pitch", 13, 0.0055f, 0.1554f, 0.33f, 0.04f},
      {"left_shoulder_roll", 15, -0.0055f, 0.0565f, -0.0165f, 0.02f},
      {"left_shoulder_yaw", 16, 0.0f, 0.0f, -0.1343f, 0.045f},
      {"left_elbow", 17, 0.0185f, 0.0f, -0.198f, 0.04f},
      {"left_hand", 18, 0.25f, 0.0f, 0.0f, 0.035f},
      {"right_shoulder_pitch", 13, 0.0055f, -0.1554f, 0.33f, 0.04f},
      {"right_shoulder_roll", 20, -0.0055f, -0.0565f, -0.0165f, 0.02f},
      {"right_shoulder_yaw", 21, 0.0f, 0.0f, -0.1343f, 0.045f},
      {"right_elbow", 22, 0.0185f, 0.0f, -0.198f, 0.04f},
      {"right_hand", 23, 0.25f, 0.0f, 0.0f, 0.035f},
  };
  for (const Joint& j : joints) {
    spec.joint_name.emplace_back(j.name);
    spec.joint_parent.push_back(j.parent);
    spec.joint_offset.insert(spec.joint_offset.end(), {j.x, j.y, j.z});
    spec.joint_radius.push_back(j.radius);
  }
  return spec;
}

}  // namespace declash::datasets
