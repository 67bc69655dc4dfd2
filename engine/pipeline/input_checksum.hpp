#pragma once
// The input checksum recorded in provenance: FNV-1a over 64-bit words of the skeleton as stored, combined with
// FNV-1a over the per-frame hashes in frame order. Hashing each frame on its own lets the parallel stage
// do the work, and makes the value independent of how frames are split into shards. A frame is hashed
// as its source stores it (an HDF5 file: its own precision and component order, so a float64 file
// hashes its float64 values), which a source hands over in FrameBlock::stored_hash.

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
  // The skeleton as its source stores it (MotionHeader::stored_skeleton_hash, the same StreamHash over
  // the stored bytes), else over its values: int32 parents, then float32 offsets, radii, per-clip offsets.
  void add_skeleton(const MotionHeader& header) {
    if (header.stored_skeleton_hash) {
      skeleton_ = *header.stored_skeleton_hash;
      return;
    }
    const SkeletonSpec& s = header.skeleton;
    StreamHash h;
    h.add_bytes(s.joint_parent.data(), s.joint_parent.size() * sizeof(std::int32_t));
    h.add_bytes(s.joint_offset.data(), s.joint_offset.size() * sizeof(float));
    h.add_bytes(s.joint_radius.data(), s.joint_radius.size() * sizeof(float));
    h.add_bytes(s.bone_radius.data(), s.bone_radius.size() * sizeof(float));  // nothing when absent
    h.add_bytes(header.clip_joint_offset.data(), header.clip_joint_offset.size() * sizeof(float));
    skeleton_ = h.value();
  }

  // The hash of one frame as stored: FNV-1a over the 64-bit words of its rotation bytes (J quaternions,
  // 16 bytes each in float32, 32 in float64) in four interleaved lanes (word i to lane i % 4, so four
  // multiply chains run side by side instead of one), then the four lanes and root_hash folded by
  // StreamHash. Computed off the serial reader where the source allows it. rotation_bytes % 8 == 0.
  static std::uint64_t frame_hash(const void* rotation, std::size_t rotation_bytes, std::uint64_t root_hash) {
    const auto* bytes = static_cast<const unsigned char*>(rotation);
    FrameHashLanes h;
    auto word = [bytes](std::size_t i) {
      std::uint64_t w;
      std::memcpy(&w, bytes + 8 * i, sizeof w);
      return w;
    };
    const std::size_t words = rotation_bytes / 8;
    std::size_t i = 0;
    for (; i + 4 <= words; i += 4) {
      h.add_words_01(word(i), word(i + 1));
      h.add_words_23(word(i + 2), word(i + 3));
    }
    if (i < words) h.l0 = (h.l0 ^ word(i++)) * FrameHashLanes::kPrime;
    if (i < words) h.l1 = (h.l1 ^ word(i++)) * FrameHashLanes::kPrime;
    if (i < words) h.l2 = (h.l2 ^ word(i++)) * FrameHashLanes::kPrime;
    return h.finish(root_hash);
  }

  // frame_hash's state, for a caller that hashes a frame while it makes it (python/src/array_check.cpp
  // converts and hashes in one pass): the four lanes (locals of the caller, so they stay in registers),
  // fed two words at a time; a float32 quaternion j is words 2j and 2j + 1, so an even j goes to lanes
  // 0 and 1 and an odd j to lanes 2 and 3. finish() folds them as frame_hash does.
  struct FrameHashLanes {
    static constexpr std::uint64_t kBasis = 0xcbf29ce484222325ULL, kPrime = 0x100000001b3ULL;
    std::uint64_t l0 = kBasis, l1 = kBasis ^ 1, l2 = kBasis ^ 2, l3 = kBasis ^ 3;
    void add_words_01(std::uint64_t a, std::uint64_t b) {
      l0 = (l0 ^ a) * kPrime;
      l1 = (l1 ^ b) * kPrime;
    }
    void add_words_23(std::uint64_t a, std::uint64_t b) {
      l2 = (l2 ^ a) * kPrime;
      l3 = (l3 ^ b) * kPrime;
    }
    // StreamHash over the four lanes and root_hash: five whole words, so no partial word to pad
    std::uint64_t finish(std::uint64_t root_hash) const {
      std::uint64_t h = kBasis;
      for (const std::uint64_t w : {l0, l1, l2, l3, root_hash}) h = (h ^ w) * kPrime;
      return h;
    }
  };

  // The hash of one frame's root translation as stored (3 float32 or 3 float64), for frame_hash.
  static std::uint64_t root_hash(const void* root_translation, std::size_t bytes) {
    StreamHash h;
    h.add_bytes(root_translation, bytes);
    return h.value();
  }

  // A frame held as the engine's float32 values (a source without stored bytes of its own).
  static std::uint64_t frame_hash(const float* rotation, int joints, const float* root_translation) {
    return frame_hash(rotation, static_cast<std::size_t>(joints) * 4 * sizeof(float),
                      root_hash(root_translation, 3 * sizeof(float)));
  }

  // out[i] = the hash of frame first + i of block, i < count: the source's hash of its stored bytes
  // where it gave one (FrameBlock::stored_hash), else the hash of the float32 values in the block.
  static void hash_frames(const FrameBlock& block, int joints, std::int64_t first, std::int64_t count,
                          std::uint64_t* out) {
    const auto skip = static_cast<std::size_t>(first - block.begin);
    const auto n = static_cast<std::size_t>(count);
    if (block.stored_hash.size() == static_cast<std::size_t>(block.count)) {
      std::memcpy(out, block.stored_hash.data() + skip, n * sizeof(std::uint64_t));
      return;
    }
    const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
    for (std::size_t f = 0; f < n; ++f)
      out[f] = frame_hash(block.local_rotation.data() + (skip + f) * per_frame, joints,
                          block.root_translation.data() + (skip + f) * 3);
  }

  // The skeleton part alone, recorded by a part of a split run and restored by merge (whose part files
  // may carry the run's shapes instead of the input's radii).
  std::uint64_t skeleton_hash() const { return skeleton_; }
  void set_skeleton_hash(std::uint64_t hash) { skeleton_ = hash; }

  // Frame hashes must arrive in frame order, each frame once.
  void add_frame_hash(std::uint64_t hash) { frames_.add_bytes(&hash, sizeof hash); }
  void add_frame_hashes(const std::uint64_t* hashes, std::size_t count) {
    frames_.add_bytes(hashes, count * sizeof(std::uint64_t));
  }

  std::uint64_t value() const {
    StreamHash combined;
    const std::uint64_t parts[2] = {skeleton_, frames_.value()};
    combined.add_bytes(parts, sizeof parts);
    return combined.value();
  }

 private:
  std::uint64_t skeleton_ = StreamHash().value();
  StreamHash frames_;
};

}  // namespace declash::engine
