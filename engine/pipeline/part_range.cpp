#include "engine/pipeline/part_range.hpp"

#include <algorithm>
#include <vector>

#include "engine/assert.hpp"

namespace declash::engine {

PartRange part_range(const MotionHeader& header, int index, int count) {
  const auto clips = static_cast<std::int64_t>(header.clips.size());
  DECLASH_ASSERT(count >= 1 && index >= 0 && index < count && count <= std::max<std::int64_t>(1, clips));
  // the first clip of each part: the clip start nearest its share of the frames (ties to the earlier),
  // clamped so that every part before and after keeps at least one clip
  std::vector<std::int64_t> first(static_cast<std::size_t>(count) + 1, 0);
  first[static_cast<std::size_t>(count)] = clips;
  const std::int64_t frames = header.num_frames;
  for (int k = 1; k < count; ++k) {
    // floor(k * frames / count) without overflow: frames = q * count + r, and r * k < count^2
    const std::int64_t target = frames / count * k + frames % count * k / count;
    auto it = std::lower_bound(header.clips.begin(), header.clips.end(), target,
                               [](const ClipInfo& c, std::int64_t t) { return c.start < t; });
    std::int64_t c = it - header.clips.begin();
    if (c > 0 && (c == clips || target - header.clips[c - 1].start <= header.clips[c].start - target)) --c;
    c = std::clamp<std::int64_t>(c, first[static_cast<std::size_t>(k) - 1] + 1, clips - (count - k));
    first[static_cast<std::size_t>(k)] = c;
  }
  PartRange r;
  r.index = index;
  r.count = count;
  r.clip_begin = first[static_cast<std::size_t>(index)];
  r.clip_end = first[static_cast<std::size_t>(index) + 1];
  r.frame_begin = index == 0 ? 0 : header.clips[r.clip_begin].start;
  r.frame_end = index + 1 == count ? frames : header.clips[r.clip_end].start;
  return r;
}

}  // namespace declash::engine
