#pragma once
// The input checksum recorded in provenance: FNV-1a over 64-bit words of the skeleton, combined with
// FNV-1a over the per-frame hashes in frame order. Hashing each frame on its own lets the parallel stage
// do the work, and makes the value independent of how frames are split into shards.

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

  // The hash of one frame: FNV-1a over the 64-bit words of its J quaternions in four interleaved lanes
  // (word i to lane i % 4, so four multiply chains run side by side instead of one), then the four
  // lanes and the root translation folded by StreamHash. Computed by the parallel stage, so the serial
  // reader does not pay for hashing.
  static std::uint64_t frame_hash(const float* rotation, int joints, const float* root_translation) {
    constexpr std::uint64_t kBasis = 0xcbf29ce484222325ULL, kPrime = 0x100000001b3ULL;
    std::uint64_t lane[4] = {kBasis, kBasis ^ 1, kBasis ^ 2, kBasis ^ 3};
    const std::size_t words = static_cast<std::size_t>(joints) * 2;  // 16 bytes per quaternion
    std::size_t i = 0;
    for (; i + 4 <= words; i += 4) {
      std::uint64_t w[4];
      std::memcpy(w, rotation + 2 * i, sizeof w);
      for (std::size_t k = 0; k < 4; ++k) lane[k] = (lane[k] ^ w[k]) * kPrime;
    }
    for (; i < words; ++i) {
      std::uint64_t w;
      std::memcpy(&w, rotation + 2 * i, sizeof w);
      lane[i % 4] = (lane[i % 4] ^ w) * kPrime;
    }
    StreamHash h;
    h.add_bytes(lane, sizeof lane);
    h.add_bytes(root_translation, 3 * sizeof(float));
    return h.value();
  }

  // Frame hashes must arrive in frame order, each frame once.
  void add_frame_hash(std::uint64_t hash) { frames_.add_bytes(&hash, sizeof hash); }

  std::uint64_t value() const {
    StreamHash combined;
    const std::uint64_t parts[2] = {skeleton_.value(), frames_.value()};
    combined.add_bytes(parts, sizeof parts);
    return combined.value();
  }

 private:
  StreamHash skeleton_, frames_;
};

}  // namespace declash::engine
