#pragma once
// A whole motion dataset held in memory, and a FrameSource over it: what the BVH importer produces,
// and what tests feed the pipeline.

#include <algorithm>
#include <cstring>

#include "engine/pipeline/frame_io.hpp"

namespace declash::engine {

struct MotionData {
  MotionHeader header;
  FrameBlock frames;  // all header.num_frames frames, begin = 0
};

class MemorySource final : public FrameSource {
 public:
  explicit MemorySource(const MotionData& data, std::int64_t chunk_frames = 1024)
      : data_(data), chunk_frames_(chunk_frames) {}
  const MotionHeader& header() const override { return data_.header; }
  std::int64_t chunk_frames() const override { return chunk_frames_; }
  void read(std::int64_t begin, std::int64_t count, FrameBlock& out) override {
    const int joints = data_.header.num_joints();
    out.begin = begin;
    // coordinates only when the data holds them (a skeleton with joint frames may come without)
    const int coordinates = data_.frames.joint_position.empty() ? 0 : data_.header.num_coordinates();
    out.resize(count, joints, coordinates);
    const std::size_t rot = static_cast<std::size_t>(joints) * 4;
    std::copy_n(data_.frames.local_rotation.begin() + static_cast<std::ptrdiff_t>(begin * rot),
                static_cast<std::ptrdiff_t>(count * rot), out.local_rotation.begin());
    std::copy_n(data_.frames.root_translation.begin() + begin * 3, count * 3, out.root_translation.begin());
    std::copy_n(data_.frames.joint_position.begin() + begin * coordinates, count * coordinates,
                out.joint_position.begin());
  }

 private:
  const MotionData& data_;
  std::int64_t chunk_frames_;
};

}  // namespace declash::engine
