#pragma once
// Reads a declash.motion v1 file (DESIGN §2) as a FrameSource, streaming frame ranges by hyperslab.
// The constructor opens the file read-only and validates everything that does not need the frames:
// root attributes, every dataset's type and shape, the skeleton (a tree in parents-first order), the
// clip table (no overlaps, nothing past N). read() validates the frames it returns (finite root
// translations); quaternion validity is left to the engine (a per-frame `invalid` status).
// Every failure throws io::Error naming the file, the dataset and the index.

#include <cstdint>
#include <memory>
#include <string>

#include "engine/pipeline/frame_io.hpp"
#include "io/quat_order.hpp"

namespace declash::io {

// What the reader accepts beyond the format's types and shapes (README, "File format"). A header that
// claims more is bad data, refused with the dataset named before anything is allocated for it.
inline constexpr std::int64_t kMaxJoints = 1024;         // J: the pair tables grow as J^2
inline constexpr std::int64_t kMaxClips = 10'000'000;    // K: the clip table is held in memory
inline constexpr float kMaxLengthMeters = 1000.0f;       // |offset component| and sphere radius, m
// Deflate (gzip) cannot shrink data more than about 1032:1, so a dataset that is only deflated (and
// shuffled or checksummed) cannot hold more than this many times the file's size.
inline constexpr std::uint64_t kMaxDeflateRatio = 1032;

// How /frames datasets are stored; a repaired file copies it from its input.
struct FrameLayout {
  std::int64_t chunk_frames = 1024;  // chunk length along N
  int gzip_level = -1;               // -1: no compression; 0..9: deflate
  bool shuffle = false;              // byte shuffle before deflate
};

class Hdf5Reader final : public engine::FrameSource {
 public:
  explicit Hdf5Reader(const std::string& path);
  // direct_rotations = false: never the direct reader (whose chunk lookups can cost more than a few
  // sampled frames of an uncompressed file read through libhdf5)
  Hdf5Reader(const std::string& path, bool direct_rotations);
  ~Hdf5Reader() override;
  Hdf5Reader(const Hdf5Reader&) = delete;
  Hdf5Reader& operator=(const Hdf5Reader&) = delete;

  const engine::MotionHeader& header() const override;
  std::int64_t chunk_frames() const override;
  void read(std::int64_t begin, std::int64_t count, engine::FrameBlock& out) override;
  // Where the file allows it (io/direct_rotations.hpp), start_read leaves the quaternions (and float32
  // root translations) to finish_read, which reads them without libhdf5 and so can run on many threads
  // at once.
  void start_read(std::int64_t begin, std::int64_t count, engine::FrameBlock& out) override;
  void finish_read(engine::FrameBlock& out) const override;
  // Whether quaternions, and float32 root translations, are read without libhdf5 (for tests and benchmarks).
  bool reads_rotations_directly() const;
  bool reads_translations_directly() const;

  const std::string& path() const;
  QuatOrder quat_order() const;
  const FrameLayout& layout() const;

  struct Impl;
  const Impl& impl() const { return *impl_; }  // for Hdf5Writer's copy of everything else

 private:
  std::unique_ptr<Impl> impl_;
};

// The skeleton and clip table of a file that has no /frames (a check --frames-out statistics file),
// validated as the constructor validates them; N is the caller's (the length of /stats/frames).
engine::MotionHeader read_header_without_frames(const std::string& path, std::int64_t num_frames);

}  // namespace declash::io
