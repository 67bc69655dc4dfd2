#pragma once
// The input checksum recorded in provenance: FNV-1a over 64-bit words of the skeleton and of every frame
// as read, in frame order (word-wise, so hashing keeps up with the reader).

#include <cstdint>
#include <cstring>

#include "engine/pipeline/motion.hpp"

namespace declash::engine {

class InputChecksum {
 public:
  void add_bytes(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    std::size_t i = 0;
    for (; i + 8 <= size; i += 8) {
      std::uint64_t word;
      std::memcpy(&word, bytes + i, 8);
      mix(word);
    }
    if (i == size) return;
    std::uint64_t tail = 0;
    std::memcpy(&tail, bytes + i, size - i);
    mix(tail ^ (static_cast<std::uint64_t>(size - i) << 56));
  }

  void add_skeleton(const MotionHeader& header) {
    const SkeletonSpec& s = header.skeleton;
    add_bytes(s.joint_parent.data(), s.joint_parent.size() * sizeof(std::int32_t));
    add_bytes(s.joint_offset.data(), s.joint_offset.size() * sizeof(float));
    add_bytes(s.joint_radius.data(), s.joint_radius.size() * sizeof(float));
    add_bytes(header.clip_joint_offset.data(), header.clip_joint_offset.size() * sizeof(float));
  }

  // Frames [skip, skip + count) of block.
  void add_frames(const FrameBlock& block, std::int64_t skip, std::int64_t count, int joints) {
    const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
    add_bytes(block.local_rotation.data() + static_cast<std::size_t>(skip) * per_frame,
              static_cast<std::size_t>(count) * per_frame * sizeof(float));
    add_bytes(block.root_translation.data() + static_cast<std::size_t>(skip) * 3,
              static_cast<std::size_t>(count) * 3 * sizeof(float));
  }

  std::uint64_t value() const { return hash_; }

 private:
  void mix(std::uint64_t word) {
    hash_ ^= word;
    hash_ *= 0x100000001b3ULL;
  }
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

}  // namespace declash::engine
