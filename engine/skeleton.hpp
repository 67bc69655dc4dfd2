#pragma once
// The immutable model of one body: topology, rest offsets, radii and the pair tables, built once
// per skeleton (or per clip, where clips carry their own bone offsets) and shared by every kernel.

#include <cstdint>
#include <string>
#include <vector>

#include "engine/joint_dof.hpp"
#include "engine/pair_rules.hpp"
#include "engine/params.hpp"

namespace declash::engine {

// What a file describes, before validation.
struct SkeletonSpec {
  std::vector<std::string> joint_name;   // [J]
  std::vector<std::int32_t> joint_parent;  // [J], -1 for the root (joint 0), parents before children
  std::vector<float> joint_offset;       // [J*3] rest local translations, meters; joint 0's is the rest root offset
  std::vector<float> joint_radius;       // [J] explicit sphere radii (meters), or empty for the rho rule
  // [J] explicit capsule radius of bone j (the segment [x_parent(j), x_j]), meters; entry 0 (the root,
  // no bone) is ignored. Empty: each bone takes its parent's sphere radius, as the seed does.
  std::vector<float> bone_radius;
  // [J] 0: joint j's sphere / bone j's capsule is no collider (shape "none"); empty: every shape collides.
  // Not stored in a file (a file stores radii); set by resolve_shapes for a run.
  std::vector<std::uint8_t> joint_collides;
  std::vector<std::uint8_t> bone_collides;
  // [J] joint frames and degrees of freedom (engine/joint_dof.hpp), or empty: a free root, ball joints
  std::vector<JointDof> joint_dof;
  // [J] the name of bone j's capsule in the pair table, or empty (or an empty entry): "Parent-Child".
  // Robot collision geoms are bones between fixed helper joints and keep the description's geom names.
  std::vector<std::string> bone_name;
  // a robot description's explicit collision pairs (shape names): when non-empty, exactly these pairs
  // are tested (PairRules::only), whatever the run's other rules
  std::vector<PairPattern> listed_pairs;
};

// A pair left out of the tables, and the rule that left it out (engine/pair_rules.hpp).
struct ExcludedPair {
  bool capsule = false;  // false: joints a, b (spheres); true: bones a, b (capsules)
  std::int32_t a = 0;
  std::int32_t b = 0;
  PairReason reason = PairReason::adjacent;
  std::string why;       // the matching rule's text (SRDF reason, pattern), or empty
};

// A pair of joints tested as spheres.
struct JointPair {
  std::int32_t i;
  std::int32_t j;
};

// A pair of bones tested as capsules; bone m is the segment [x_parent(m), x_m] of non-root joint m.
struct BonePair {
  std::int32_t m;
  std::int32_t n;
};

// Empty when the spec is a valid single tree in parents-first order with consistent sizes and finite,
// non-negative values; otherwise a message naming the offending joint, e.g.
// "joint 7 (L_Wrist): parent 9 does not come before it".
std::string validate_skeleton(const SkeletonSpec& spec);

// Number of edges between joints i and j in the tree.
int tree_distance(const std::vector<std::int32_t>& parent, int i, int j);

struct Skeleton {
  int num_joints = 0;
  std::vector<std::string> joint_name;
  std::vector<std::int32_t> joint_parent;
  std::vector<float> joint_offset;   // [J*3]
  std::vector<float> joint_radius;   // [J] sphere radius, meters
  std::vector<float> bone_radius;    // [J] capsule radius of bone j, meters; 0 for the root (no bone)
  std::vector<float> bone_length;    // [J] |offset_j| for non-root joints, 0 for the root
  std::vector<JointDof> joint_dof;   // [J] or empty (every joint a ball), as in the spec
  std::vector<std::string> bone_name;  // [J] or empty, as in the spec

  std::vector<JointPair> sphere_pairs;   // tree distance > exclude_depth, never siblings
  std::vector<BonePair> capsule_pairs;   // bones that share no joint
  // pairs removed because they overlap in the rest pose (only with Params::exclude_rest_overlaps)
  std::vector<JointPair> rest_excluded_sphere_pairs;
  std::vector<BonePair> rest_excluded_capsule_pairs;
  // every pair not in the tables with its reason, spheres then capsules, in index order
  std::vector<ExcludedPair> excluded_pairs;
  // pairs an include rule brought back (they are in the tables; listed for the pair table)
  std::vector<ExcludedPair> included_pairs;

  float capsule_radius(int bone) const { return bone_radius[bone]; }
  int num_pairs() const { return static_cast<int>(sphere_pairs.size() + capsule_pairs.size()); }
};

// Builds radii and pair tables. Precondition: validate_skeleton(spec) is empty (asserted).
// Rest-overlap exclusion is on when params.exclude_rest_overlaps or rules.rest_overlap is.
Skeleton build_skeleton(const SkeletonSpec& spec, const Params& params);
Skeleton build_skeleton(const SkeletonSpec& spec, const Params& params, const PairRules& rules);

// Shape names of the pair table: the joint's name for a sphere, "Parent-Child" for bone b's capsule.
std::string sphere_name(const Skeleton& skel, int joint);
std::string capsule_name(const Skeleton& skel, int bone);

// Human-readable name of pair index k in [0, num_pairs()): sphere pairs first, then capsule pairs,
// e.g. "L_Knee ~ R_Knee" or "L_Hip-L_Knee ~ R_Hip-R_Knee".
std::string pair_name(const Skeleton& skel, int k);

}  // namespace declash::engine
