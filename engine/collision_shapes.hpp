#pragma once
// Which collision shapes a run uses, kept apart from engine::Params (the collision model's numbers):
// the seed's rho rule, anthropometric body radii found by joint-name patterns, or a user's rules, all
// scaled by one factor. resolve_shapes turns a choice into explicit per-joint sphere and per-bone
// capsule radii on a SkeletonSpec, so every kernel and format sees plain radii.
//
// Bone j is the segment [x_parent(j), x_j]; the pair table and the shapes file name it "Parent-Child".

#include <cstdint>
#include <string>
#include <vector>

#include "engine/skeleton.hpp"

namespace declash::engine {

enum class ShapeSource : std::uint8_t {
  seed,  // r_j = rho |t_j|, capsule = parent's sphere (DESIGN §1.2-1.3); a file's explicit radii win
  body,  // anthropometric radii for human rigs (engine/body_shapes.cpp), rho rule where a joint is unknown
  file,  // rules from a shapes file over a base of seed or body
};

const char* shape_source_name(ShapeSource s);

// One rule of a shapes file: joints whose name matches `pattern` (exact, or a glob with * ? [..]) get
// these radii. A negative radius leaves that shape to the next rule or the base; `none` makes the shape
// no collider at all.
struct ShapeRule {
  std::string pattern;
  float sphere = -1.0f;        // meters; < 0: not set by this rule
  float capsule = -1.0f;       // meters, the bone [parent, joint]; < 0: not set
  bool sphere_none = false;    // the joint's sphere is not a collider
  bool capsule_none = false;   // the bone ending at this joint is not a collider
};

struct CollisionShapes {
  ShapeSource source = ShapeSource::seed;
  ShapeSource base = ShapeSource::seed;  // source file: the radii where no rule matches (seed or body)
  std::string file;                      // source file: its path, for provenance and messages
  std::vector<ShapeRule> rules;          // source file: exact names first, then the first matching glob
  float scale = 1.0f;                    // every radius times this (> 0)

  // the seed's model exactly: nothing to resolve, the file's own radii (or the rho rule) stand
  bool is_seed() const { return source == ShapeSource::seed && scale == 1.0f; }
};

// What resolve_shapes decided, per joint, for the pair table and the report.
struct ResolvedShapes {
  std::vector<float> sphere_radius;           // [J] meters
  std::vector<float> capsule_radius;          // [J] meters, bone [parent(j), j]; 0 for the root
  std::vector<std::uint8_t> sphere_collides;  // [J] 0: no shape (none, a helper or facial bone)
  std::vector<std::uint8_t> capsule_collides; // [J] 0 for the root and for bones that are no shape
  std::vector<std::string> segment;           // [J] body: the segment each joint starts (e.g. "forearm"), or ""
  std::vector<std::string> fallback_joints;   // body: joints it could not place (rho rule used)
  float body_height = 0.0f;                   // body: the stature estimated from the rig's limbs, meters
};

// True when name matches the glob pattern (* any run, ? one character, [abc] / [a-z] / [!a] classes),
// case-sensitively, over the whole name.
bool glob_match(const std::string& pattern, const std::string& name);

// The radii of `shapes` for the skeleton `spec` (validated), with rho the seed rule's factor.
ResolvedShapes resolve_shapes(const SkeletonSpec& spec, const CollisionShapes& shapes, float rho);

// spec with explicit radii from resolved (sphere_radius and bone_radius set; non-colliders get 0 and are
// left out of the pair table through their masks).
void apply_shapes(SkeletonSpec& spec, const ResolvedShapes& resolved);

}  // namespace declash::engine
