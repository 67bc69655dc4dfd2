#include "engine/collision_shapes.hpp"

#include <Eigen/Core>
#include <cmath>

#include "engine/assert.hpp"
#include "engine/body_shapes.hpp"

namespace declash::engine {
namespace {

float rest_length(const SkeletonSpec& spec, std::size_t j) {
  const float* t = &spec.joint_offset[3 * j];
  // as build_skeleton computes it, so the seed radii come out bit for bit
  return static_cast<float>(Eigen::Vector3d(t[0], t[1], t[2]).norm());
}

bool has_glob(const std::string& pattern) { return pattern.find_first_of("*?[") != std::string::npos; }

// the seed's radii: the file's explicit ones where it has them, else rho |t_j|; capsule = parent's sphere
void seed_radii(const SkeletonSpec& spec, float rho, ResolvedShapes& out) {
  const std::size_t joints = spec.joint_parent.size();
  for (std::size_t j = 0; j < joints; ++j)
    out.sphere_radius[j] = spec.joint_radius.empty() ? rho * rest_length(spec, j) : spec.joint_radius[j];
  for (std::size_t j = 1; j < joints; ++j)
    out.capsule_radius[j] = spec.bone_radius.empty() ? out.sphere_radius[static_cast<std::size_t>(spec.joint_parent[j])]
                                                     : spec.bone_radius[j];
}

void body_radii(const SkeletonSpec& spec, float rho, ResolvedShapes& out) {
  const std::size_t joints = spec.joint_parent.size();
  const std::vector<BodySegment> segment = classify_body_segments(spec);
  out.body_height = estimate_body_height(spec, segment);
  seed_radii(spec, rho, out);  // the fallback of every joint it cannot place
  for (std::size_t j = 0; j < joints; ++j) out.segment[j] = body_segment_name(segment[j]);
  if (out.body_height <= 0.0f) {  // no limb to scale by: the rho rule everywhere
    for (std::size_t j = 0; j < joints; ++j) out.fallback_joints.push_back(spec.joint_name[j]);
    return;
  }
  const float scale = out.body_height / kBodyReferenceHeight;
  auto is_body = [](BodySegment s) { return s != BodySegment::unknown && s != BodySegment::none && s != BodySegment::end; };

  for (std::size_t j = 0; j < joints; ++j) {
    const BodySegment s = segment[j];
    if (is_body(s)) {
      out.sphere_radius[j] = scale * body_segment_radius(s).sphere;
    } else if (s == BodySegment::none) {
      out.sphere_collides[j] = 0;
      out.sphere_radius[j] = 0.0f;
    } else if (s == BodySegment::end && j > 0 && is_body(segment[static_cast<std::size_t>(spec.joint_parent[j])])) {
      // a tip closes its parent's segment
      out.sphere_radius[j] = scale * body_segment_radius(segment[static_cast<std::size_t>(spec.joint_parent[j])]).capsule;
    } else {
      out.fallback_joints.push_back(spec.joint_name[j]);
    }
  }
  for (std::size_t j = 1; j < joints; ++j) {
    const BodySegment from = segment[static_cast<std::size_t>(spec.joint_parent[j])];
    const BodySegment to = segment[j];
    // a bone into a helper, face or finger bone is no shape, except the palm (hand to a finger's base)
    const bool into_nothing = to == BodySegment::none && from != BodySegment::hand;
    if (from == BodySegment::none || from == BodySegment::end || into_nothing) {
      out.capsule_collides[j] = 0;
      out.capsule_radius[j] = 0.0f;
    } else if (is_body(from)) {
      out.capsule_radius[j] = scale * body_segment_radius(from).capsule;
    }  // else: an unplaced parent keeps the rho rule (its joint is already in fallback_joints)
  }
}

// the rule that decides a joint: an exact name first, then the first glob that matches, in file order
const ShapeRule* find_rule(const std::vector<ShapeRule>& rules, const std::string& name, bool sphere) {
  auto sets = [&](const ShapeRule& r) {
    return sphere ? (r.sphere >= 0.0f || r.sphere_none) : (r.capsule >= 0.0f || r.capsule_none);
  };
  for (const ShapeRule& r : rules)
    if (!has_glob(r.pattern) && r.pattern == name && sets(r)) return &r;
  for (const ShapeRule& r : rules)
    if (has_glob(r.pattern) && sets(r) && glob_match(r.pattern, name)) return &r;
  return nullptr;
}

// one [..] class at pattern[p] (p at '['): sets matched, returns the index after ']' or npos if unclosed
std::size_t match_class(const std::string& pattern, std::size_t p, char c, bool& matched) {
  std::size_t i = p + 1;
  const bool negate = i < pattern.size() && (pattern[i] == '!' || pattern[i] == '^');
  if (negate) ++i;
  bool hit = false;
  bool first = true;
  for (; i < pattern.size() && (first || pattern[i] != ']'); ++i, first = false) {
    if (i + 2 < pattern.size() && pattern[i + 1] == '-' && pattern[i + 2] != ']') {
      if (pattern[i] <= c && c <= pattern[i + 2]) hit = true;
      i += 2;
    } else if (pattern[i] == c) {
      hit = true;
    }
  }
  if (i >= pattern.size()) return std::string::npos;
  matched = hit != negate;
  return i + 1;
}

}  // namespace

const char* shape_source_name(ShapeSource s) {
  switch (s) {
    case ShapeSource::seed: return "seed";
    case ShapeSource::body: return "body";
    case ShapeSource::file: return "file";
  }
  return "seed";
}

bool glob_match(const std::string& pattern, const std::string& name) {
  // iterative wildcard matching with one backtrack point for the last '*'
  std::size_t p = 0, n = 0, star = std::string::npos, resume = 0;
  while (n < name.size()) {
    if (p < pattern.size() && pattern[p] == '*') {
      star = p++;
      resume = n;
      continue;
    }
    if (p < pattern.size()) {
      if (pattern[p] == '?') {
        ++p;
        ++n;
        continue;
      }
      if (pattern[p] == '[') {
        bool matched = false;
        const std::size_t after = match_class(pattern, p, name[n], matched);
        if (after != std::string::npos && matched) {
          p = after;
          ++n;
          continue;
        }
        if (after == std::string::npos && name[n] == '[') {  // an unclosed '[' is a literal
          ++p;
          ++n;
          continue;
        }
      } else if (pattern[p] == name[n]) {
        ++p;
        ++n;
        continue;
      }
    }
    if (star == std::string::npos) return false;
    p = star + 1;
    n = ++resume;
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

ResolvedShapes resolve_shapes(const SkeletonSpec& spec, const CollisionShapes& shapes, float rho) {
  DECLASH_ASSERT(validate_skeleton(spec).empty());
  DECLASH_ASSERT(shapes.scale > 0.0f);
  const std::size_t joints = spec.joint_parent.size();
  ResolvedShapes out;
  out.sphere_radius.assign(joints, 0.0f);
  out.capsule_radius.assign(joints, 0.0f);
  out.sphere_collides.assign(joints, 1);
  out.capsule_collides.assign(joints, 1);
  out.capsule_collides[0] = 0;  // the root has no bone
  out.segment.assign(joints, std::string());

  const ShapeSource base = shapes.source == ShapeSource::file ? shapes.base : shapes.source;
  if (base == ShapeSource::body) body_radii(spec, rho, out);
  else seed_radii(spec, rho, out);

  if (shapes.source == ShapeSource::file) {
    for (std::size_t j = 0; j < joints; ++j) {
      if (const ShapeRule* r = find_rule(shapes.rules, spec.joint_name[j], true)) {
        out.sphere_collides[j] = r->sphere_none ? 0 : 1;
        out.sphere_radius[j] = r->sphere_none ? 0.0f : r->sphere;
      }
      if (j == 0) continue;
      if (const ShapeRule* r = find_rule(shapes.rules, spec.joint_name[j], false)) {
        out.capsule_collides[j] = r->capsule_none ? 0 : 1;
        out.capsule_radius[j] = r->capsule_none ? 0.0f : r->capsule;
      }
    }
  }
  for (std::size_t j = 0; j < joints; ++j) {
    out.sphere_radius[j] *= shapes.scale;
    out.capsule_radius[j] *= shapes.scale;
  }
  return out;
}

void apply_shapes(SkeletonSpec& spec, const ResolvedShapes& resolved) {
  spec.joint_radius = resolved.sphere_radius;
  spec.bone_radius = resolved.capsule_radius;
  spec.joint_collides = resolved.sphere_collides;
  spec.bone_collides = resolved.capsule_collides;
}

}  // namespace declash::engine
