// InputChecksum::frame_hash and its FrameHashLanes (the state that python/src/array_check.cpp feeds while it
// converts a frame) against FNV-1a written out here word by word: four lanes of FNV-1a (word i to lane
// i % 4, lane k starting from the offset basis xor k), then FNV-1a over the four lanes and the root hash.
// Odd and even joint counts (a frame of 2J words ends on lane 1 or lane 3) and float64 frames.

#include "engine/pipeline/input_checksum.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace declash::engine {
namespace {

constexpr std::uint64_t kBasis = 0xcbf29ce484222325ULL, kPrime = 0x100000001b3ULL;

std::uint64_t reference_hash(const std::vector<unsigned char>& bytes, std::uint64_t root_hash) {
  std::uint64_t lane[4] = {kBasis, kBasis ^ 1, kBasis ^ 2, kBasis ^ 3};
  for (std::size_t i = 0; i * 8 < bytes.size(); ++i) {
    std::uint64_t w;
    std::memcpy(&w, bytes.data() + 8 * i, 8);
    lane[i % 4] = (lane[i % 4] ^ w) * kPrime;
  }
  std::uint64_t h = kBasis;
  for (const std::uint64_t w : {lane[0], lane[1], lane[2], lane[3], root_hash}) h = (h ^ w) * kPrime;
  return h;
}

std::vector<unsigned char> bytes_of(std::size_t n, unsigned seed) {
  std::vector<unsigned char> b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<unsigned char>((i * 131 + seed * 7 + (i >> 3)) & 0xff);
  return b;
}

TEST(InputChecksum, FrameHashIsFourLanesOfFnv1a) {
  const std::uint64_t root = 0x0123456789abcdefULL;
  for (int joints = 1; joints <= 9; ++joints) {
    for (const std::size_t item : {std::size_t{4}, std::size_t{8}}) {  // float32, float64
      const std::vector<unsigned char> b = bytes_of(static_cast<std::size_t>(joints) * 4 * item, static_cast<unsigned>(joints));
      EXPECT_EQ(InputChecksum::frame_hash(b.data(), b.size(), root), reference_hash(b, root))
          << joints << " joints, " << item << "-byte values";
    }
  }
}

TEST(InputChecksum, FrameHashLanesFedAQuaternionAtATimeEqualFrameHash) {
  using Lanes = InputChecksum::FrameHashLanes;
  const std::uint64_t root = 0xfeedfacecafebeefULL;
  for (int joints = 1; joints <= 9; ++joints) {
    const std::vector<unsigned char> b = bytes_of(static_cast<std::size_t>(joints) * 16, 3u + static_cast<unsigned>(joints));
    Lanes h;
    for (int j = 0; j < joints; ++j) {  // float32 quaternion j: words 2j and 2j + 1
      std::uint64_t w0, w1;
      std::memcpy(&w0, b.data() + 16 * j, 8);
      std::memcpy(&w1, b.data() + 16 * j + 8, 8);
      if (j % 2 == 0) h.add_words_01(w0, w1);
      else h.add_words_23(w0, w1);
    }
    EXPECT_EQ(h.finish(root), reference_hash(b, root)) << joints << " joints";
    EXPECT_EQ(h.finish(root), InputChecksum::frame_hash(b.data(), b.size(), root)) << joints << " joints";
  }
}

}  // namespace
}  // namespace declash::engine
