#pragma once
// The input checksum recorded in provenance: FNV-1a over 64-bit words (word-wise, so hashing keeps up
// with the reader) of three byte streams, the skeleton, the quaternions and the root translations, each
// in frame order. Separate streams make the value independent of how frames are split into shards.

#include <cstdint>
#include <cstring>

#include "engine/pipeline/motion.hpp"

namespace declash::engine {

// FNV-1a over the 64-bit words of one byte stream; the value does not depend on how bytes are split.
class StreamHash {
 public:
  void add_bytes(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size;) {
      if (pending_size_ == 0 && size - i >= 8) {
        std::uint64_t word;
        std::memcpy(&word, bytes + i, 8);
        mix(word);
        i += 8;
        continue;
      }
      pending_[pending_size_++] = bytes[i++];
      if (pending_size_ == 8) {
        std::uint64_t word;
        std::memcpy(&word, pending_, 8);
        mix(word);
        pending_size_ = 0;
      }
    }
  }

  // The hash of everything added so far; a partial last word is padded with zeros and its length.
  std::uint64_t value() const {
    if (pending_size_ == 0) return hash_;
    std::uint64_t tail = 0;
    std::memcpy(&tail, pending_, pending_size_);
    return (hash_ ^ tail ^ (static_cast<std::uint64_t>(pending_size_) << 56)) * kPrime;
  }

 private:
  static constexpr std::uint64_t kPrime = 0x100000001b3ULL;
  void mix(std::uint64_t word) {
    hash_ ^= word;
    hash_ *= kPrime;
  }
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
  unsigned char pending_[8] = {};
  std::size_t pending_size_ = 0;
};

class InputChecksum {
 public:
  void add_skeleton(const MotionHeader& header) {
    const SkeletonSpec& s = header.skeleton;
    skeleton_.add_bytes(s.joint_parent.data(), s.joint_parent.size() * sizeof(std::int32_t));
    skeleton_.add_bytes(s.joint_offset.data(), s.joint_offset.size() * sizeof(float));
    skeleton_.add_bytes(s.joint_radius.data(), s.joint_radius.size() * sizeof(float));
    skeleton_.add_bytes(header.clip_joint_offset.data(), header.clip_joint_offset.size() * sizeof(float));
  }

  // Frames [skip, skip + count) of block, which must follow the frames added before.
  void add_frames(const FrameBlock& block, std::int64_t skip, std::int64_t count, int joints) {
    const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
    rotations_.add_bytes(block.local_rotation.data() + static_cast<std::size_t>(skip) * per_frame,
                         static_cast<std::size_t>(count) * per_frame * sizeof(float));
    roots_.add_bytes(block.root_translation.data() + static_cast<std::size_t>(skip) * 3,
                     static_cast<std::size_t>(count) * 3 * sizeof(float));
  }

  std::uint64_t value() const {
    StreamHash combined;
    const std::uint64_t parts[3] = {skeleton_.value(), rotations_.value(), roots_.value()};
    combined.add_bytes(parts, sizeof parts);
    return combined.value();
  }

 private:
  StreamHash skeleton_, rotations_, roots_;
};

}  // namespace declash::engine
