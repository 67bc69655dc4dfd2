#include "engine/pair_rules.hpp"

#include "engine/collision_shapes.hpp"

namespace declash::engine {

const char* pair_reason_name(PairReason r) {
  switch (r) {
    case PairReason::active: return "active";
    case PairReason::adjacent: return "adjacent";
    case PairReason::no_shape: return "no shape";
    case PairReason::degenerate: return "degenerate";
    case PairReason::rest_overlap: return "rest overlap";
    case PairReason::rigid: return "rigid";
    case PairReason::excluded: return "excluded";
  }
  return "active";
}

bool pair_pattern_matches(const PairPattern& p, const std::string& x, const std::string& y) {
  return (glob_match(p.a, x) && glob_match(p.b, y)) || (glob_match(p.a, y) && glob_match(p.b, x));
}

}  // namespace declash::engine
