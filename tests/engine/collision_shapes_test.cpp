#include "engine/collision_shapes.hpp"

#include <fnmatch.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstring>

#include "datasets/skeletons.hpp"
#include "engine/body_shapes.hpp"
#include "engine/params.hpp"

namespace declash::engine {
namespace {

// a chain of named joints with given parents and offsets (meters)
SkeletonSpec rig(const std::vector<std::string>& names, const std::vector<int>& parents,
                 const std::vector<std::array<float, 3>>& offsets) {
  SkeletonSpec spec;
  spec.joint_name = names;
  for (int p : parents) spec.joint_parent.push_back(p);
  for (const auto& t : offsets) spec.joint_offset.insert(spec.joint_offset.end(), t.begin(), t.end());
  return spec;
}

// an arm and a leg in one naming family, at a 1.756 m body's Winter lengths
SkeletonSpec family_rig(const std::vector<std::string>& names) {
  // hips, spine, clavicle, upper arm, forearm, hand, hand end, thigh, shin, foot, twist helper, jaw
  return rig(names, {-1, 0, 1, 2, 3, 4, 5, 0, 7, 8, 3, 1},
             {{{0, 0, 1}}, {{0, 0, 0.2f}}, {{0.05f, 0, 0.2f}}, {{0.1f, 0, 0}}, {{0.326616f, 0, 0}},
              {{0.256376f, 0, 0}}, {{0.1f, 0, 0}}, {{0.09f, 0, -0.05f}}, {{0, 0, -0.43022f}}, {{0, 0, -0.431976f}},
              {{0.15f, 0, 0}}, {{0, 0.05f, 0.3f}}});
}

TEST(CollisionShapes, GlobMatchesAsFnmatch) {
  // fnmatch(3) without flags is the independent reference for * ? and [..] classes
  const char* patterns[] = {"*", "L_*", "*Twist*", "?_Hip", "[LR]_Knee", "[!L]_Knee", "*_end", "a*b*c", "[a-c]x",
                            "L_Wrist", "*[0-9]", "[", "x[", "**Hand*"};
  const char* names[] = {"L_Hip", "R_Knee", "L_Knee", "L_UpperarmTwist01", "Hand_end", "abbbc", "bx", "L_Wrist",
                         "Spine1", "[", "x[", "LeftHand", "", "ac"};
  for (const char* p : patterns)
    for (const char* n : names)
      EXPECT_EQ(glob_match(p, n), fnmatch(p, n, 0) == 0) << "pattern " << p << " name " << n;
}

TEST(CollisionShapes, BodyPlacesEveryNamingFamily) {
  struct Family {
    const char* what;
    std::vector<std::string> names;
  };
  const std::vector<Family> families = {
      {"SMPL", {"Pelvis", "Spine1", "L_Collar", "L_Shoulder", "L_Elbow", "L_Wrist", "L_Hand", "L_Hip", "L_Knee", "L_Ankle", "L_ElbowTwist", "Jaw"}},
      {"Mixamo", {"mixamorig:Hips", "mixamorig:Spine", "mixamorig:LeftShoulder", "mixamorig:LeftArm", "mixamorig:LeftForeArm",
                  "mixamorig:LeftHand", "mixamorig:LeftHand_End", "mixamorig:LeftUpLeg", "mixamorig:LeftLeg", "mixamorig:LeftFoot",
                  "mixamorig:LeftForeArmTwist", "mixamorig:Jaw"}},
      {"CMU ASF", {"root", "lowerback", "lclavicle", "lhumerus", "lradius", "lwrist", "lhand_end", "lfemur", "ltibia", "lfoot", "lradius_roll", "jaw"}},
      {"Bandai", {"Hips", "Spine", "Shoulder_L", "UpperArm_L", "LowerArm_L", "Hand_L", "Hand_L_End", "UpperLeg_L", "LowerLeg_L", "Foot_L", "LowerArmTwist_L", "Jaw"}},
      {"Daz", {"hip", "abdomenLower", "lCollar", "lShldrBend", "lForearmBend", "lHand", "lHand_end", "lThighBend", "lShin", "lFoot", "lShldrTwist", "lowerJaw"}},
      {"Character Creator", {"CC_Base_Hip", "CC_Base_Spine01", "CC_Base_L_Clavicle", "CC_Base_L_Upperarm", "CC_Base_L_Forearm", "CC_Base_L_Hand",
                             "CC_Base_L_Hand_End", "CC_Base_L_Thigh", "CC_Base_L_Calf", "CC_Base_L_Foot", "CC_Base_L_UpperarmTwist01", "CC_Base_JawRoot"}},
      {"Xsens MVN", {"Pelvis", "L5", "LeftShoulder", "LeftUpperArm", "LeftForeArm", "LeftHand", "LeftHand_end", "LeftUpperLeg", "LeftLowerLeg",
                     "LeftFoot", "LeftForeArmTwist", "Jaw"}},
  };
  const std::vector<std::string> want = {"pelvis", "trunk", "clavicle", "upper_arm", "forearm", "hand", "end",
                                         "thigh", "shin", "foot", "none", "none"};
  for (const Family& f : families) {
    SCOPED_TRACE(f.what);
    const SkeletonSpec spec = family_rig(f.names);
    const std::vector<BodySegment> segment = classify_body_segments(spec);
    for (std::size_t j = 0; j < want.size(); ++j) {
      // CMU's root and SMPL's L_Hand (a tip beside L_Wrist) are named apart; the rest must match
      if (std::string(f.what) == "CMU ASF" && j == 0) continue;
      if (std::string(f.what) == "SMPL" && j == 6) continue;
      EXPECT_EQ(body_segment_name(segment[j]), want[j]) << f.names[j];
    }
    // the limbs are Winter's lengths of a 1.756 m body: the stature comes back
    EXPECT_NEAR(estimate_body_height(spec, segment), 1.756, 1e-3);
  }
}

TEST(CollisionShapes, BodyRadiiScaleWithTheRigAndHelpersAreNoShape) {
  SkeletonSpec spec = family_rig({"Hips", "Spine", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftHand_End",
                                  "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftForeArmTwist", "Jaw"});
  CollisionShapes body;
  body.source = ShapeSource::body;
  const ResolvedShapes full = resolve_shapes(spec, body, 0.04f);
  for (float& v : spec.joint_offset) v *= 0.5f;  // a body half as tall
  const ResolvedShapes half = resolve_shapes(spec, body, 0.04f);
  EXPECT_TRUE(full.fallback_joints.empty());
  // bone LeftArm-LeftForeArm is the upper arm: its radius is the upper arm's, at the estimated stature
  EXPECT_NEAR(full.capsule_radius[4], body_segment_radius(BodySegment::upper_arm).capsule, 1e-5);
  EXPECT_NEAR(half.capsule_radius[4], 0.5f * full.capsule_radius[4], 1e-6);
  EXPECT_NEAR(full.sphere_radius[4], body_segment_radius(BodySegment::forearm).sphere, 1e-5);
  // the hand's end site closes the hand with the hand's radius
  EXPECT_NEAR(full.sphere_radius[6], body_segment_radius(BodySegment::hand).capsule, 1e-5);
  EXPECT_EQ(full.sphere_collides[10], 0);  // twist helper
  EXPECT_EQ(full.capsule_collides[10], 0);
  EXPECT_EQ(full.sphere_collides[11], 0);  // jaw
  EXPECT_EQ(full.capsule_collides[0], 0);  // the root has no bone
  // a body's radii are not the rho rule's: a forearm is several centimetres thick
  EXPECT_GT(full.capsule_radius[5], 0.03f);
}

TEST(CollisionShapes, BodyFallsBackToRhoForJointsItCannotPlace) {
  const SkeletonSpec spec = datasets::robot_skeleton();
  CollisionShapes body;
  body.source = ShapeSource::body;
  const ResolvedShapes r = resolve_shapes(spec, body, 0.04f);
  const Skeleton seed = build_skeleton(spec, Params{});
  ASSERT_FALSE(r.fallback_joints.empty());
  if (r.body_height == 0.0f) {
    EXPECT_EQ(r.fallback_joints.size(), spec.joint_name.size());
    EXPECT_EQ(r.sphere_radius, seed.joint_radius);
  }
}

TEST(CollisionShapes, SeedShapesScaledByOneAreTheSeedRadiiBitForBit) {
  const SkeletonSpec spec = datasets::smpl24_skeleton();
  CollisionShapes file;
  file.source = ShapeSource::file;  // no rules: the seed base, resolved explicitly
  SkeletonSpec explicit_spec = spec;
  apply_shapes(explicit_spec, resolve_shapes(spec, file, 0.04f));
  const Skeleton a = build_skeleton(spec, Params{});
  const Skeleton b = build_skeleton(explicit_spec, Params{});
  ASSERT_EQ(a.joint_radius.size(), b.joint_radius.size());
  EXPECT_EQ(0, std::memcmp(a.joint_radius.data(), b.joint_radius.data(), a.joint_radius.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(a.bone_radius.data(), b.bone_radius.data(), a.bone_radius.size() * sizeof(float)));
  EXPECT_EQ(a.num_pairs(), b.num_pairs());
}

TEST(CollisionShapes, FileRulesExactNamesBeforeGlobsAndScale) {
  const SkeletonSpec spec = datasets::smpl24_skeleton();
  CollisionShapes file;
  file.source = ShapeSource::file;
  file.rules = {{"L_*", 0.02f, -1.0f, false, false},
                {"L_Knee", 0.05f, 0.04f, false, false},
                {"*Hand", -1.0f, -1.0f, true, true}};
  file.scale = 2.0f;
  const ResolvedShapes r = resolve_shapes(spec, file, 0.04f);
  auto index = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(spec.joint_name.begin(), spec.joint_name.end(), name) - spec.joint_name.begin());
  };
  EXPECT_FLOAT_EQ(r.sphere_radius[index("L_Knee")], 0.10f);   // exact rule, scaled
  EXPECT_FLOAT_EQ(r.capsule_radius[index("L_Knee")], 0.08f);
  EXPECT_FLOAT_EQ(r.sphere_radius[index("L_Ankle")], 0.04f);  // first glob
  EXPECT_EQ(r.sphere_collides[index("R_Hand")], 0);
  EXPECT_EQ(r.capsule_collides[index("L_Hand")], 0);
  // a none shape leaves every pair of it out, with its reason
  SkeletonSpec with = spec;
  apply_shapes(with, r);
  const Skeleton skel = build_skeleton(with, Params{});
  const int hand = static_cast<int>(index("R_Hand"));
  for (const JointPair p : skel.sphere_pairs) EXPECT_TRUE(p.i != hand && p.j != hand);
  const bool listed = std::any_of(skel.excluded_pairs.begin(), skel.excluded_pairs.end(), [&](const ExcludedPair& e) {
    return !e.capsule && (e.a == hand || e.b == hand) && e.reason == PairReason::no_shape;
  });
  EXPECT_TRUE(listed);
}

}  // namespace
}  // namespace declash::engine
