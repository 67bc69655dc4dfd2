#pragma once
// Splits a frame range into runs that lie in one clip each (or outside every clip), so that each run is
// computed with its clip's skeleton.

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "engine/pipeline/motion.hpp"

namespace declash::engine {

class ClipSegments {
 public:
  explicit ClipSegments(const MotionHeader& header) : clips_(header.clips) {
    order_.resize(clips_.size());
    std::iota(order_.begin(), order_.end(), 0);
    std::sort(order_.begin(), order_.end(), [&](int a, int b) { return clips_[a].start < clips_[b].start; });
  }

  // Calls fn(first, count, clip) for consecutive runs covering [begin, begin + count); clip is the index
  // into header.clips, or -1 for frames outside every clip. Clips must not overlap (the reader checks).
  template <class Fn>
  void for_each(std::int64_t begin, std::int64_t count, Fn&& fn) const {
    const std::int64_t end = begin + count;
    std::int64_t at = begin;
    // first clip that ends after `at`
    auto it = std::partition_point(order_.begin(), order_.end(),
                                   [&](int k) { return clips_[k].start + clips_[k].length <= at; });
    while (at < end) {
      if (it == order_.end()) {
        fn(at, end - at, -1);
        return;
      }
      const ClipInfo& clip = clips_[*it];
      if (clip.length == 0 || clip.start + clip.length <= at) {
        ++it;
        continue;
      }
      if (clip.start > at) {
        const std::int64_t gap_end = std::min(end, clip.start);
        fn(at, gap_end - at, -1);
        at = gap_end;
        continue;
      }
      const std::int64_t run_end = std::min(end, clip.start + clip.length);
      fn(at, run_end - at, *it);
      at = run_end;
      ++it;
    }
  }

 private:
  std::vector<ClipInfo> clips_;
  std::vector<int> order_;
};

}  // namespace declash::engine
