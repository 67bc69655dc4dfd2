#pragma once
// Which shape pairs are tested, and why the others are not (README, "Pair rules"). The rules run in
// one order, and the first that excludes a pair gives its reason:
//   adjacent      joints within exclude_depth in the tree, siblings, bones sharing a joint (the seed's rule)
//   no_shape      one side is no collider (shape "none": helper, facial and finger bones under --shapes body)
//   degenerate    a bone shorter than degenerate_length, or a joint on top of its parent (coincident joints):
//                 its shape is covered by its parent's
//   rest_overlap  the pair already overlaps in the rest pose (MoveIt's "Default")
//   rigid         the pair's distance never changes across the data and they overlap (structural)
//   excluded      an explicit exclude rule (by name or glob) or an SRDF <disable_collisions>
// and an explicit include rule brings back a pair any rule but adjacent and no_shape took out. An explicit
// pair list (PairRules::only, a robot's pairs) replaces all of them but excluded.
//
// Shape names: a sphere is named by its joint ("L_Wrist"), a capsule by its bone "Parent-Child"
// ("L_Elbow-L_Wrist"), as in the pair table.

#include <cstdint>
#include <string>
#include <vector>

namespace declash::engine {

enum class PairReason : std::uint8_t { active, adjacent, no_shape, degenerate, rest_overlap, rigid, excluded };

// "active", "adjacent", "no shape", "degenerate", "rest overlap", "rigid", "excluded"
const char* pair_reason_name(PairReason r);

// One include or exclude rule: a pair matches when one shape matches `a` and the other `b` (globs, or
// exact names), in either order. `why` is shown in the pair table (an SRDF reason, "user", ...).
struct PairPattern {
  std::string a;
  std::string b;
  std::string why;
};

struct PairRules {
  bool rest_overlap = false;      // also exclude pairs overlapping in the rest pose
  bool degenerate = false;        // exclude pairs of zero-length bones and coincident joints
  float degenerate_length = 1e-3f;  // meters: a bone this short (or a joint this close to its parent) is degenerate
  std::vector<PairPattern> exclude;  // explicit excludes (user rules, SRDF)
  std::vector<PairPattern> include;  // explicit includes, applied last
  std::vector<PairPattern> rigid;    // pairs a data pass found rigid (exact names), applied after rest_overlap
  // non-empty: exactly these pairs (of colliders) are tested, less any an exclude rule names; the other
  // rules are off, and unlisted pairs are `excluded` ("not in the model's pair list"). A robot's pairs.
  std::vector<PairPattern> only;
};

// True when the pair (x, y) of shape names matches p in either order.
bool pair_pattern_matches(const PairPattern& p, const std::string& x, const std::string& y);

}  // namespace declash::engine
