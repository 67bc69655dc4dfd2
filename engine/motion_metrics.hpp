#pragma once
// How a repair changed a motion dataset, from the frames before and after it: what the issue 7 table
// compares between methods. Pure computation on in-memory AoS arrays (quaternions [n][J][4] wxyz,
// root translations [n][3] meters); energies come from the caller (BatchEngine::check on each file).

#include <cstdint>
#include <span>
#include <vector>

#include "engine/frame_stats.hpp"
#include "engine/skeleton.hpp"

namespace declash::engine {

// Frames [start, start + length) of one clip, posed with `skeleton` (per-clip bone offsets).
struct ClipRange {
  const Skeleton* skeleton = nullptr;
  std::int64_t start = 0;
  std::int64_t length = 0;
};

struct MotionMetrics {
  std::int64_t frames = 0;
  std::int64_t frames_changed = 0;        // frames whose quaternions differ in any bit
  // of the frames colliding before (E > 0): how many end within 0.1 mm, within 1 mm, at exactly E = 0
  std::int64_t colliding_before = 0;
  std::int64_t within_0p1mm = 0;
  std::int64_t within_1mm = 0;
  std::int64_t zero_energy = 0;
  std::int64_t colliding_after = 0;       // frames with E > 0 after (any frame)
  // largest joint rotation change per frame (radians), over the frames colliding before
  double median_rotation_change = 0.0;
  double max_rotation_change = 0.0;
  // largest joint rotation change over frames that were clean before but changed (temporal falloff)
  double max_clean_rotation_change = 0.0;
  // mean over clips' interior frames and joints of |x(f+1) - 2 x(f) + x(f-1)|^2 of world joint
  // positions (m^2 per frame^2), before and after, and their relative change (0.01 = 1 % more jitter)
  double jitter_before = 0.0;
  double jitter_after = 0.0;
  double jitter_added = 0.0;
  // the same mean square of the second difference of the change itself, x_after - x_before, over
  // jitter_before: how much of a pop the correction carries, whatever the motion does
  double correction_jitter = 0.0;
};

// Metrics of one repair. Preconditions: both rotation arrays hold n frames of the skeletons' J joints,
// root_translation n frames, before/after n entries; clips are within [0, n) (frames outside every clip
// count for energies and rotation changes, not for jitter).
MotionMetrics compare_motion(std::span<const ClipRange> clips, int joints, std::span<const float> original,
                             std::span<const float> repaired, std::span<const float> root_translation,
                             std::span<const EnergyParts> before, std::span<const EnergyParts> after);

// Median of values (the mean of the two middle ones for an even count; 0 when empty). Reorders values.
double median_of(std::vector<double>& values);

}  // namespace declash::engine
