#include "report/frame_pass.hpp"

#include <algorithm>
#include <span>
#include <stdexcept>

#include "engine/frame_stats.hpp"

namespace declash::report {
namespace {

using engine::FrameStatus;

constexpr double kDegrees = 180.0 / 3.14159265358979323846;
constexpr std::int64_t kBlockFrames = 64 * 1024;  // a multiple of the writer's 1,024-frame chunks

std::size_t at(std::int64_t i) { return static_cast<std::size_t>(i); }

bool moved(FrameStatus s, float rotation_change) { return rotation_change > 0.0f || engine::pose_moved(s); }

}  // namespace

FramePassBuilder::FramePassBuilder(const engine::MotionHeader& header, int buckets) : header_(header) {
  const std::size_t clips = header.clips.size();
  p_.buckets = buckets;
  p_.deepest.assign(clips, 0);
  p_.stretches.resize(clips);
  for (const engine::ClipInfo& c : header.clips) {
    p_.before.emplace_back(c.length, buckets);
    p_.after.emplace_back(c.length, buckets);
    p_.status.emplace_back(c.length, buckets);
  }
  // the clips in frame order (they do not overlap: io/hdf5_reader.cpp checks)
  for (std::size_t k = 0; k < clips; ++k)
    if (header.clips[k].length > 0) order_.push_back(k);
  std::sort(order_.begin(), order_.end(),
            [&](std::size_t a, std::size_t b) { return header.clips[a].start < header.clips[b].start; });
  deepest_value_.assign(clips, 0.0f);
  run_start_.assign(clips, -1);
}

void FramePassBuilder::add(const io::FrameStatsBlock& b) {
  if (b.begin != next_frame_) throw std::logic_error("FramePassBuilder: blocks out of order");
  const std::int64_t begin = b.begin, count = b.count;
  next_frame_ += count;
  FramePass& p = p_;
  // every frame: the headline's counts, the deepest-frame candidates, the rotation change
  for (std::size_t i = 0; i < at(count); ++i) {
    const std::int64_t f = begin + static_cast<std::int64_t>(i);
    if (b.energy_before[i] > 0.0f) {  // run_pipeline's rule for "colliding before"
      p.within_0p1 += b.penetration_after[i] <= 1e-4f;
      p.within_1 += b.penetration_after[i] <= 1e-3f;
      p.zero += b.energy_after[i] == 0.0f;
    }
    if (b.penetration_before[i] > 0.0f) {
      p.colliding.frame.push_back(f);
      p.colliding.before.push_back(b.penetration_before[i]);
      p.colliding.after.push_back(b.penetration_after[i]);
      p.colliding.status.push_back(b.status[i]);
    }
    const auto st = static_cast<FrameStatus>(b.status[i]);
    if (moved(st, b.rotation_change[i])) {
      const double degrees = static_cast<double>(b.rotation_change[i]) * kDegrees;
      p.rotation_change[st == FrameStatus::smoothed ? 1 : st == FrameStatus::repaired ? 0 : 2].push_back(degrees);
      p.largest_rotation_change = std::max(p.largest_rotation_change, degrees);
    }
  }
  // each clip's part of the block: timelines, its deepest frame, its runs of moved frames
  for (std::size_t o = next_clip_; o < order_.size(); ++o) {
    const std::size_t k = order_[o];
    const engine::ClipInfo& c = header_.clips[k];
    const std::int64_t from = std::max(begin, c.start), to = std::min(begin + count, c.start + c.length);
    if (from >= begin + count) break;
    const std::size_t i0 = at(from - begin), n = at(to - from);
    p.before[k].add(std::span<const float>(b.penetration_before.data() + i0, n));
    p.after[k].add(std::span<const float>(b.penetration_after.data() + i0, n));
    p.status[k].add(std::span<const std::uint8_t>(b.status.data() + i0, n));
    for (std::int64_t f = from; f < to; ++f) {
      const std::size_t i = at(f - begin);
      // std::max_element's pick: the first of the largest
      if (f == c.start || deepest_value_[k] < b.penetration_before[i]) {
        deepest_value_[k] = b.penetration_before[i];
        p.deepest[k] = f - c.start;
      }
      if (moved(static_cast<FrameStatus>(b.status[i]), b.rotation_change[i])) {
        if (run_start_[k] < 0) run_start_[k] = f;
      } else if (run_start_[k] >= 0) {
        p.stretches[k].push_back({static_cast<int>(k), std::max(c.start, run_start_[k] - 2), std::min(c.start + c.length, f + 2)});
        run_start_[k] = -1;
      }
    }
    if (to == c.start + c.length) {  // the clip ends in this block
      if (run_start_[k] >= 0) p.stretches[k].push_back({static_cast<int>(k), std::max(c.start, run_start_[k] - 2), to});
      run_start_[k] = -1;
      if (o == next_clip_) ++next_clip_;
    }
  }
}

FramePass FramePassBuilder::finish() {
  if (next_frame_ != header_.num_frames) throw std::logic_error("FramePassBuilder: not every frame was added");
  return std::move(p_);
}

FramePass stream_frame_pass(const std::string& path, const engine::MotionHeader& header, int buckets) {
  FramePassBuilder builder(header, buckets);
  io::FrameStatsReader reader(path, header.num_frames);
  io::FrameStatsBlock block;
  for (std::int64_t begin = 0; begin < header.num_frames; begin += kBlockFrames) {
    reader.read(begin, std::min(kBlockFrames, header.num_frames - begin), block);
    builder.add(block);
  }
  return builder.finish();
}

}  // namespace declash::report
