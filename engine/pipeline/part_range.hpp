#pragma once
// Part K of N of a dataset, for runs spread over a cluster (`--part K/N`, `declash merge`): a contiguous
// range of whole clips, chosen from the clip table alone, so every machine computes the same split.
// Boundaries fall on clip starts nearest to k * frames / N (balanced by frame count); part 0 starts at
// frame 0 and part N-1 ends at the last frame, so frames outside every clip belong to the part whose
// range holds them. Every part gets at least one clip.

#include <cstdint>
#include <string>

#include "engine/pipeline/motion.hpp"

namespace declash::engine {

struct PartRange {
  int index = 0;                  // 0-based: shown as K = index + 1
  int count = 1;                  // N
  std::int64_t clip_begin = 0;    // clips [clip_begin, clip_end) of header.clips (sorted by start)
  std::int64_t clip_end = 0;
  std::int64_t frame_begin = 0;   // frames [frame_begin, frame_end)
  std::int64_t frame_end = 0;
  std::int64_t frames() const { return frame_end - frame_begin; }
};

// Part `index` of `count` of header. Requires 0 <= index < count <= header.clips.size() (callers check
// and report); clips sorted by start, as the reader guarantees.
PartRange part_range(const MotionHeader& header, int index, int count);

}  // namespace declash::engine
