#pragma once
// Rigid attachments found in the data: a pair whose distance stays the same in every frame seen and
// whose shapes overlap is structural (a helper riding on its segment, eyes in the head), not a collision.
// Feeds PairRules::rigid (engine/pair_rules.hpp), in the pairs command and wherever a data pass runs.

#include <cstdint>
#include <vector>

#include "engine/pair_rules.hpp"
#include "engine/skeleton.hpp"

namespace declash::engine {

// Per-pair range of the distance (sphere centres; bone segments) over the frames added, for every
// pair of the skeleton's tables.
class PairDistanceRange {
 public:
  explicit PairDistanceRange(const Skeleton& skel);
  // moving_after: a pair whose range has grown past it is not measured in later frames (it moves, and
  // will: a range only grows), which skips most of the work after the first few frames of a real
  // motion. rigid_pairs(t) and moving_pairs(t) are then the same as when every frame is measured for any
  // t <= moving_after; only the recorded range of such a pair is short of the whole.
  PairDistanceRange(const Skeleton& skel, double moving_after);
  // One frame of local quaternions [J][4] wxyz (unit; an invalid frame is skipped).
  void add_frame(const float* local_rotation_wxyz);
  std::int64_t frames() const { return frames_; }
  // Pairs (shape names) whose distance range is within tolerance meters and whose shapes overlap in
  // every frame seen (distance < reach), with why "rigid: distance d +- x mm".
  std::vector<PairPattern> rigid_pairs(double tolerance) const;
  // Pairs whose distance range exceeds tolerance (the sample moves).
  int moving_pairs(double tolerance) const;

 private:
  const Skeleton& skel_;
  std::vector<double> min_, max_;
  double moving_after_;
  std::vector<std::int32_t> still_;  // the pairs not yet past moving_after_, ascending
  std::int64_t frames_ = 0;
};

}  // namespace declash::engine
