#include "engine/skeleton.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace declash::engine {
namespace {

// pelvis(0) -> spine(1) -> head(2); pelvis -> hip_l(3) -> knee_l(4); pelvis -> hip_r(5) -> knee_r(6)
SkeletonSpec small_body() {
  SkeletonSpec spec;
  spec.joint_name = {"pelvis", "spine", "head", "hip_l", "knee_l", "hip_r", "knee_r"};
  spec.joint_parent = {-1, 0, 1, 0, 3, 0, 5};
  spec.joint_offset = {0, 0, 1,  0, 0, 0.5f,  0, 0, 0.3f,  0.1f, 0, 0,  0, 0, -0.4f,  -0.1f, 0, 0,  0, 0, -0.4f};
  return spec;
}

bool has_sphere_pair(const Skeleton& s, int i, int j) {
  return std::any_of(s.sphere_pairs.begin(), s.sphere_pairs.end(),
                     [&](JointPair p) { return (p.i == i && p.j == j) || (p.i == j && p.j == i); });
}
bool has_capsule_pair(const Skeleton& s, int m, int n) {
  return std::any_of(s.capsule_pairs.begin(), s.capsule_pairs.end(),
                     [&](BonePair p) { return (p.m == m && p.n == n) || (p.m == n && p.n == m); });
}

TEST(Skeleton, RadiiFollowRhoRuleWithRootFromRestOffset) {
  const Skeleton s = build_skeleton(small_body(), Params{});
  EXPECT_FLOAT_EQ(s.joint_radius[0], 0.04f * 1.0f);  // rest root offset (0,0,1)
  EXPECT_FLOAT_EQ(s.joint_radius[1], 0.04f * 0.5f);
  EXPECT_FLOAT_EQ(s.joint_radius[4], 0.04f * 0.4f);
  EXPECT_FLOAT_EQ(s.capsule_radius(4), s.joint_radius[3]);
}

TEST(Skeleton, ExplicitRadiiOverrideTheRule) {
  SkeletonSpec spec = small_body();
  spec.joint_radius = {1, 2, 3, 4, 5, 6, 7};
  const Skeleton s = build_skeleton(spec, Params{});
  EXPECT_EQ(s.joint_radius[5], 6.0f);
}

TEST(Skeleton, PairTablesExcludeNearJointsAndSiblingsAndSharedBones) {
  const Skeleton s = build_skeleton(small_body(), Params{});
  EXPECT_FALSE(has_sphere_pair(s, 0, 1));  // parent-child
  EXPECT_FALSE(has_sphere_pair(s, 0, 2));  // grandparent
  EXPECT_FALSE(has_sphere_pair(s, 1, 3));  // siblings
  EXPECT_TRUE(has_sphere_pair(s, 4, 6));   // knee-knee: distance 4
  EXPECT_TRUE(has_sphere_pair(s, 2, 4));   // head-knee: distance 4
  EXPECT_TRUE(has_sphere_pair(s, 1, 4));   // spine-knee: distance 3
  EXPECT_FALSE(has_capsule_pair(s, 1, 3)); // both bones start at the pelvis
  EXPECT_FALSE(has_capsule_pair(s, 3, 4)); // thigh bone and its parent bone share hip_l
  EXPECT_TRUE(has_capsule_pair(s, 4, 6));  // thigh-thigh
  EXPECT_TRUE(has_capsule_pair(s, 2, 4));
  // every pair once
  EXPECT_EQ(s.num_pairs(), static_cast<int>(s.sphere_pairs.size() + s.capsule_pairs.size()));
}

TEST(Skeleton, ExclusionDepthIsAParameter) {
  Params params;
  params.exclude_depth = 3;
  const Skeleton s = build_skeleton(small_body(), params);
  EXPECT_FALSE(has_sphere_pair(s, 1, 4));
  EXPECT_TRUE(has_sphere_pair(s, 4, 6));
}

TEST(Skeleton, TreeDistanceCountsEdges) {
  const auto parent = small_body().joint_parent;
  EXPECT_EQ(tree_distance(parent, 4, 6), 4);
  EXPECT_EQ(tree_distance(parent, 2, 0), 2);
  EXPECT_EQ(tree_distance(parent, 3, 3), 0);
}

TEST(Skeleton, ValidationNamesTheOffendingJoint) {
  SkeletonSpec spec = small_body();
  spec.joint_parent[4] = 6;
  EXPECT_NE(validate_skeleton(spec).find("joint 4 (knee_l)"), std::string::npos) << validate_skeleton(spec);
  spec = small_body();
  spec.joint_parent[2] = 17;
  EXPECT_NE(validate_skeleton(spec).find("joint 2 (head)"), std::string::npos);
  spec = small_body();
  spec.joint_parent[0] = 0;
  EXPECT_NE(validate_skeleton(spec).find("root"), std::string::npos);
  spec = small_body();
  spec.joint_parent[3] = -1;  // a second root: not one tree
  EXPECT_FALSE(validate_skeleton(spec).empty());
  spec = small_body();
  spec.joint_offset[7] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(validate_skeleton(spec).find("joint 2"), std::string::npos);
  EXPECT_TRUE(validate_skeleton(small_body()).empty());
}

TEST(Skeleton, RestOverlapRuleListsWhatItExcludes) {
  SkeletonSpec spec = small_body();
  spec.joint_offset[3 * 5] = 0.09f;   // right hip almost on the left one: the knees overlap at rest
  Params params;
  params.exclude_rest_overlaps = true;
  const Skeleton s = build_skeleton(spec, params);
  EXPECT_FALSE(has_sphere_pair(s, 4, 6));
  ASSERT_FALSE(s.rest_excluded_sphere_pairs.empty());
  EXPECT_TRUE(has_capsule_pair(s, 4, 6));  // thin thigh capsules (r = rho * hip offset) stay 1 cm apart
  EXPECT_EQ(build_skeleton(spec, Params{}).num_pairs(),
            s.num_pairs() + static_cast<int>(s.rest_excluded_sphere_pairs.size() + s.rest_excluded_capsule_pairs.size()));
}

}  // namespace
}  // namespace declash::engine

namespace declash::engine {
namespace {

const ExcludedPair* find_excluded(const Skeleton& s, bool capsule, int a, int b) {
  for (const ExcludedPair& e : s.excluded_pairs)
    if (e.capsule == capsule && ((e.a == a && e.b == b) || (e.a == b && e.b == a))) return &e;
  return nullptr;
}

// every pair of the kind is either tested or excluded with one reason, never both, never lost
void expect_partition(const Skeleton& s) {
  const int joints = s.num_joints;
  EXPECT_EQ(s.sphere_pairs.size() + s.capsule_pairs.size() + s.excluded_pairs.size(),
            static_cast<std::size_t>(joints * (joints - 1) / 2 + (joints - 1) * (joints - 2) / 2));
}

TEST(PairRules, EveryPairIsTestedOrExcludedWithOneReason) {
  expect_partition(build_skeleton(small_body(), Params{}));
  PairRules rules;
  rules.degenerate = true;
  rules.rest_overlap = true;
  expect_partition(build_skeleton(small_body(), Params{}, rules));
}

TEST(PairRules, DegenerateBonesAndCoincidentJointsAreExcludedWithTheirReason) {
  // a zero-length bone under the pelvis (as CMU's LHipJoint): its capsule is a point on the pelvis
  SkeletonSpec spec = small_body();
  spec.joint_name.push_back("hip_dup");
  spec.joint_parent.push_back(0);
  spec.joint_offset.insert(spec.joint_offset.end(), {0.0f, 0.0f, 0.0f});
  spec.joint_name.push_back("leg_dup");
  spec.joint_parent.push_back(7);
  spec.joint_offset.insert(spec.joint_offset.end(), {0.0f, 0.0f, -0.4f});
  const Skeleton seed = build_skeleton(spec, Params{});
  PairRules rules;
  rules.degenerate = true;
  const Skeleton s = build_skeleton(spec, Params{}, rules);
  expect_partition(s);
  // bone 7 (pelvis-hip_dup) against the knee bone 4: tested by the seed, degenerate now
  EXPECT_TRUE(has_capsule_pair(seed, 4, 7));
  EXPECT_FALSE(has_capsule_pair(s, 4, 7));
  const ExcludedPair* e = find_excluded(s, true, 4, 7);
  ASSERT_NE(e, nullptr);
  EXPECT_EQ(e->reason, PairReason::degenerate);
  // a sound bone below it still collides
  EXPECT_TRUE(has_capsule_pair(s, 4, 8));
}

TEST(PairRules, ExcludeAndIncludeByNameAndGlob) {
  PairRules rules;
  rules.exclude.push_back({"knee_*", "knee_*", "user"});
  rules.exclude.push_back({"hip_l-knee_l", "hip_r-knee_r", "srdf: Never"});
  const Skeleton s = build_skeleton(small_body(), Params{}, rules);
  expect_partition(s);
  EXPECT_FALSE(has_sphere_pair(s, 4, 6));
  EXPECT_FALSE(has_capsule_pair(s, 4, 6));
  ASSERT_NE(find_excluded(s, false, 4, 6), nullptr);
  EXPECT_EQ(find_excluded(s, false, 4, 6)->why, "user");
  EXPECT_EQ(find_excluded(s, true, 4, 6)->why, "srdf: Never");
  EXPECT_TRUE(has_sphere_pair(s, 2, 4));  // untouched pairs stay
  // an include brings an excluded pair back, but never an adjacent one
  rules.include.push_back({"knee_l", "knee_r", "user"});
  rules.include.push_back({"pelvis", "spine", "user"});
  const Skeleton back = build_skeleton(small_body(), Params{}, rules);
  EXPECT_TRUE(has_sphere_pair(back, 4, 6));
  EXPECT_FALSE(has_sphere_pair(back, 0, 1));
  EXPECT_EQ(back.included_pairs.size(), 1u);
}

TEST(PairRules, OwnCapsuleRadiiDecideRestOverlaps) {
  // the thighs' capsules alone made thick: they overlap at rest, the spheres do not
  SkeletonSpec spec = small_body();
  spec.bone_radius.assign(spec.joint_parent.size(), 0.01f);
  spec.bone_radius[4] = spec.bone_radius[6] = 0.15f;
  PairRules rules;
  rules.rest_overlap = true;
  const Skeleton s = build_skeleton(spec, Params{}, rules);
  EXPECT_FLOAT_EQ(s.capsule_radius(4), 0.15f);
  ASSERT_NE(find_excluded(s, true, 4, 6), nullptr);
  EXPECT_EQ(find_excluded(s, true, 4, 6)->reason, PairReason::rest_overlap);
  EXPECT_TRUE(has_sphere_pair(s, 4, 6));
}

}  // namespace
}  // namespace declash::engine
