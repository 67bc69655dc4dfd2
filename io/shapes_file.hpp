#pragma once
// The shapes file (README, "Collision shapes"): JSON rules giving joints' spheres and bones' capsules
// their own radii, or no shape, matched by exact name or glob, over a base of seed or body radii.
//
//   {"format": "declash.shapes", "version": 1, "base": "body",
//    "shapes": [{"joint": "*Twist*", "sphere": "none", "capsule": "none"},
//               {"joint": "L_Wrist", "sphere": 0.03, "capsule": 0.035}]}
//
// "capsule" is the bone ending at the joint (the pair table's "Parent-Child"). Radii are meters.

#include <string>

#include "engine/collision_shapes.hpp"

namespace declash::io {

// Parses the file at path into shapes (source file); throws io::Error naming the file and the entry
// (missing_input when unreadable, bad_data for bad JSON, unknown keys, negative or non-finite radii).
engine::CollisionShapes read_shapes_file(const std::string& path);

// The same from JSON text; `name` is used in messages.
engine::CollisionShapes parse_shapes_json(const std::string& text, const std::string& name);

}  // namespace declash::io
