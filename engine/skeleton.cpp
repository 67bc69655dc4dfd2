#include "engine/skeleton.hpp"

#include <Eigen/Core>
#include <cmath>

#include "engine/assert.hpp"
#include "engine/segment_distance.hpp"

namespace declash::engine {
namespace {

std::string joint_label(const SkeletonSpec& spec, std::size_t j) {
  std::string label = "joint " + std::to_string(j);
  if (j < spec.joint_name.size()) label += " (" + spec.joint_name[j] + ")";
  return label;
}

Eigen::Vector3d offset_of(const std::vector<float>& offset, int j) {
  return {offset[3 * j], offset[3 * j + 1], offset[3 * j + 2]};
}

// rest pose (all rotations identity): each joint sits at the sum of offsets down from the root
std::vector<Eigen::Vector3d> rest_positions(const Skeleton& skel) {
  std::vector<Eigen::Vector3d> x(skel.num_joints, Eigen::Vector3d::Zero());
  for (int j = 1; j < skel.num_joints; ++j) x[j] = x[skel.joint_parent[j]] + offset_of(skel.joint_offset, j);
  return x;
}

bool bones_share_joint(const std::vector<std::int32_t>& parent, int m, int n) {
  return m == n || parent[m] == parent[n] || parent[m] == n || parent[n] == m;
}

}  // namespace

std::string validate_skeleton(const SkeletonSpec& spec) {
  const std::size_t joints = spec.joint_parent.size();
  if (joints == 0) return "the skeleton has no joints";
  if (spec.joint_name.size() != joints)
    return "expected " + std::to_string(joints) + " joint names, got " + std::to_string(spec.joint_name.size());
  if (spec.joint_offset.size() != 3 * joints)
    return "expected " + std::to_string(3 * joints) + " offset values, got " + std::to_string(spec.joint_offset.size());
  if (!spec.joint_radius.empty() && spec.joint_radius.size() != joints)
    return "expected " + std::to_string(joints) + " radii, got " + std::to_string(spec.joint_radius.size());
  if (spec.joint_parent[0] != -1)
    return joint_label(spec, 0) + ": the root must have parent -1, got " + std::to_string(spec.joint_parent[0]);
  for (std::size_t j = 1; j < joints; ++j) {
    const std::int32_t p = spec.joint_parent[j];
    if (p < 0 || static_cast<std::size_t>(p) >= joints)
      return joint_label(spec, j) + ": parent " + std::to_string(p) + " is not a joint index in [0, " +
             std::to_string(joints) + ") (only joint 0 may be a root)";
    if (static_cast<std::size_t>(p) >= j)
      return joint_label(spec, j) + ": parent " + std::to_string(p) +
             " does not come before it (parents must precede children)";
  }
  for (std::size_t k = 0; k < spec.joint_offset.size(); ++k)
    if (!std::isfinite(spec.joint_offset[k]))
      return joint_label(spec, k / 3) + ": offset component " + std::to_string(k % 3) + " is not finite";
  for (std::size_t j = 0; j < spec.joint_radius.size(); ++j)
    if (!std::isfinite(spec.joint_radius[j]) || spec.joint_radius[j] < 0.0f)
      return joint_label(spec, j) + ": sphere radius must be finite and >= 0";
  if (!spec.bone_radius.empty() && spec.bone_radius.size() != joints)
    return "expected " + std::to_string(joints) + " capsule radii, got " + std::to_string(spec.bone_radius.size());
  for (std::size_t j = 0; j < spec.bone_radius.size(); ++j)
    if (!std::isfinite(spec.bone_radius[j]) || spec.bone_radius[j] < 0.0f)
      return joint_label(spec, j) + ": capsule radius must be finite and >= 0";
  if (!spec.joint_collides.empty() && spec.joint_collides.size() != joints)
    return "expected " + std::to_string(joints) + " sphere collider flags, got " + std::to_string(spec.joint_collides.size());
  if (!spec.bone_collides.empty() && spec.bone_collides.size() != joints)
    return "expected " + std::to_string(joints) + " capsule collider flags, got " + std::to_string(spec.bone_collides.size());
  if (!spec.bone_name.empty() && spec.bone_name.size() != joints)
    return "expected " + std::to_string(joints) + " bone names, got " + std::to_string(spec.bone_name.size());
  return validate_joint_dofs(spec.joint_dof, spec.joint_name);
}

int tree_distance(const std::vector<std::int32_t>& parent, int i, int j) {
  // parents precede children, so the larger index is never an ancestor of the smaller: climb it
  int distance = 0;
  while (i != j) {
    if (i > j) i = parent[i];
    else j = parent[j];
    ++distance;
  }
  return distance;
}

Skeleton build_skeleton(const SkeletonSpec& spec, const Params& params) {
  return build_skeleton(spec, params, PairRules{});
}

Skeleton build_skeleton(const SkeletonSpec& spec, const Params& params, const PairRules& run_rules) {
  DECLASH_ASSERT(validate_skeleton(spec).empty());
  PairRules listed;
  if (!spec.listed_pairs.empty()) {
    listed = run_rules;
    listed.only.insert(listed.only.end(), spec.listed_pairs.begin(), spec.listed_pairs.end());
  }
  const PairRules& rules = spec.listed_pairs.empty() ? run_rules : listed;
  Skeleton skel;
  skel.num_joints = static_cast<int>(spec.joint_parent.size());
  skel.joint_name = spec.joint_name;
  skel.joint_parent = spec.joint_parent;
  skel.joint_offset = spec.joint_offset;
  skel.joint_dof = spec.joint_dof;
  skel.bone_name = spec.bone_name;
  const int joints = skel.num_joints;

  // radii: r_j = rho |t_j|; the root uses its rest offset, never a frame's root translation
  skel.joint_radius.resize(joints);
  skel.bone_length.assign(joints, 0.0f);
  for (int j = 0; j < joints; ++j) {
    const float length = static_cast<float>(offset_of(spec.joint_offset, j).norm());
    if (j > 0) skel.bone_length[j] = length;
    skel.joint_radius[j] = spec.joint_radius.empty() ? params.rho * length : spec.joint_radius[j];
  }
  // capsules: explicit per bone, or the parent's sphere radius (the seed's rule)
  skel.bone_radius.assign(joints, 0.0f);
  for (int j = 1; j < joints; ++j)
    skel.bone_radius[j] = spec.bone_radius.empty() ? skel.joint_radius[skel.joint_parent[j]] : spec.bone_radius[j];

  const std::vector<Eigen::Vector3d> rest = rest_positions(skel);
  auto sphere_overlaps_at_rest = [&](int i, int j) {
    return (rest[i] - rest[j]).norm() < double(skel.joint_radius[i]) + double(skel.joint_radius[j]);
  };
  auto capsule_overlaps_at_rest = [&](int m, int n) {
    const auto closest = closest_segment_segment<double>(rest[skel.joint_parent[m]], rest[m],
                                                         rest[skel.joint_parent[n]], rest[n]);
    return closest.distance < double(skel.capsule_radius(m)) + double(skel.capsule_radius(n));
  };
  auto sphere_collides = [&](int j) { return spec.joint_collides.empty() || spec.joint_collides[j] != 0; };
  auto capsule_collides = [&](int b) { return spec.bone_collides.empty() || spec.bone_collides[b] != 0; };
  // a joint on top of its parent, or a bone too short to have a direction: its parent's shape covers it
  auto degenerate = [&](int j) { return j > 0 && double(skel.bone_length[j]) < double(rules.degenerate_length); };
  const bool rest_rule = params.exclude_rest_overlaps || rules.rest_overlap;

  // the rules after adjacency and no_shape, in their order; included pairs come back
  auto decide = [&](const std::string& x, const std::string& y, bool is_degenerate, bool overlaps_at_rest,
                    std::string& why) {
    why.clear();
    PairReason reason = PairReason::active;
    if (rules.degenerate && is_degenerate) {
      reason = PairReason::degenerate;
    } else if (rest_rule && overlaps_at_rest) {
      reason = PairReason::rest_overlap;
    } else {
      for (const PairPattern& p : rules.rigid)
        if (pair_pattern_matches(p, x, y)) {
          reason = PairReason::rigid;
          why = p.why;
          break;
        }
      if (reason == PairReason::active)
        for (const PairPattern& p : rules.exclude)
          if (pair_pattern_matches(p, x, y)) {
            reason = PairReason::excluded;
            why = p.why;
            break;
          }
    }
    return reason;
  };
  auto included = [&](const std::string& x, const std::string& y, std::string& why) {
    for (const PairPattern& p : rules.include)
      if (pair_pattern_matches(p, x, y)) {
        why = p.why;
        return true;
      }
    return false;
  };

  // an explicit pair list (a robot description's <pair>s) replaces every other rule: exactly the listed
  // pairs of colliders are tested
  auto decide_listed = [&](bool capsule, int a, int b, bool both_collide, const std::string& x, const std::string& y) {
    if (!both_collide) {
      skel.excluded_pairs.push_back({capsule, a, b, PairReason::no_shape, {}});
      return;
    }
    for (const PairPattern& p : rules.exclude)
      if (pair_pattern_matches(p, x, y)) {
        skel.excluded_pairs.push_back({capsule, a, b, PairReason::excluded, p.why});
        return;
      }
    for (const PairPattern& p : rules.only)
      if (pair_pattern_matches(p, x, y)) {
        if (capsule) skel.capsule_pairs.push_back({a, b});
        else skel.sphere_pairs.push_back({a, b});
        return;
      }
    skel.excluded_pairs.push_back({capsule, a, b, PairReason::excluded, "not in the model's pair list"});
  };

  // joint pairs: far enough apart in the tree, and never siblings (they sit side by side by construction)
  for (int i = 0; i < joints; ++i) {
    for (int j = i + 1; j < joints; ++j) {
      if (!rules.only.empty()) {
        decide_listed(false, i, j, sphere_collides(i) && sphere_collides(j), skel.joint_name[i], skel.joint_name[j]);
        continue;
      }
      const bool siblings = i > 0 && skel.joint_parent[i] == skel.joint_parent[j];
      if (siblings || tree_distance(skel.joint_parent, i, j) <= params.exclude_depth) {
        skel.excluded_pairs.push_back({false, i, j, PairReason::adjacent, {}});
        continue;
      }
      if (!sphere_collides(i) || !sphere_collides(j)) {
        skel.excluded_pairs.push_back({false, i, j, PairReason::no_shape, {}});
        continue;
      }
      std::string why;
      const std::string x = skel.joint_name[i], y = skel.joint_name[j];
      const bool rest_overlap = rest_rule && sphere_overlaps_at_rest(i, j);
      const PairReason reason = decide(x, y, degenerate(i) || degenerate(j), rest_overlap, why);
      if (reason != PairReason::active) {
        std::string include_why;
        if (!included(x, y, include_why)) {
          if (reason == PairReason::rest_overlap) skel.rest_excluded_sphere_pairs.push_back({i, j});
          skel.excluded_pairs.push_back({false, i, j, reason, why});
          continue;
        }
        skel.included_pairs.push_back({false, i, j, reason, include_why});
      }
      skel.sphere_pairs.push_back({i, j});
    }
  }
  // bone pairs that share no joint
  for (int m = 1; m < joints; ++m) {
    for (int n = m + 1; n < joints; ++n) {
      if (!rules.only.empty()) {
        decide_listed(true, m, n, capsule_collides(m) && capsule_collides(n), capsule_name(skel, m), capsule_name(skel, n));
        continue;
      }
      if (bones_share_joint(skel.joint_parent, m, n)) {
        skel.excluded_pairs.push_back({true, m, n, PairReason::adjacent, {}});
        continue;
      }
      if (!capsule_collides(m) || !capsule_collides(n)) {
        skel.excluded_pairs.push_back({true, m, n, PairReason::no_shape, {}});
        continue;
      }
      std::string why;
      const std::string x = capsule_name(skel, m), y = capsule_name(skel, n);
      const bool rest_overlap = rest_rule && capsule_overlaps_at_rest(m, n);
      const PairReason reason = decide(x, y, degenerate(m) || degenerate(n), rest_overlap, why);
      if (reason != PairReason::active) {
        std::string include_why;
        if (!included(x, y, include_why)) {
          if (reason == PairReason::rest_overlap) skel.rest_excluded_capsule_pairs.push_back({m, n});
          skel.excluded_pairs.push_back({true, m, n, reason, why});
          continue;
        }
        skel.included_pairs.push_back({true, m, n, reason, include_why});
      }
      skel.capsule_pairs.push_back({m, n});
    }
  }
  return skel;
}

std::string sphere_name(const Skeleton& skel, int joint) { return skel.joint_name[joint]; }

std::string capsule_name(const Skeleton& skel, int bone) {
  if (static_cast<std::size_t>(bone) < skel.bone_name.size() && !skel.bone_name[bone].empty()) return skel.bone_name[bone];
  return skel.joint_name[skel.joint_parent[bone]] + "-" + skel.joint_name[bone];
}

std::string pair_name(const Skeleton& skel, int k) {
  const int spheres = static_cast<int>(skel.sphere_pairs.size());
  if (k < spheres) {
    const JointPair p = skel.sphere_pairs[k];
    return skel.joint_name[p.i] + " ~ " + skel.joint_name[p.j];
  }
  const BonePair p = skel.capsule_pairs[k - spheres];
  return capsule_name(skel, p.m) + " ~ " + capsule_name(skel, p.n);
}

}  // namespace declash::engine
