#pragma once
// Reads /frames/local_rotation without libhdf5, straight from the file with pread, when the dataset is
// stored so that this is the same as what H5Dread would return: float32 little-endian, no filters, and
// either contiguous or in chunks that each hold whole frames (chunk shape [C, J, 4]), all allocated,
// every byte inside the file, no user block. libhdf5 serialises every call behind one global lock,
// and it copies chunks through its own buffers; pread is thread-safe and writes into ours, so the
// pipeline's parallel stage reads its own shards and the serial stage is left with the small root
// translations.
//
// try_open checks all of that once, looks every chunk's address up (an index lookup per chunk, 8 bytes
// kept per chunk), and proves the result against H5Dread on the first and last frame; on any doubt it
// returns null and the caller keeps reading through libhdf5.

#include <hdf5.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace declash::io {

class DirectRotations {
 public:
  // Null when the dataset is not stored in a way this class reads (then use H5Dread).
  static std::unique_ptr<DirectRotations> try_open(const std::string& path, hid_t dataset, std::int64_t frames,
                                                   int joints);
  ~DirectRotations();
  DirectRotations(const DirectRotations&) = delete;
  DirectRotations& operator=(const DirectRotations&) = delete;

  // Frames [begin, begin + count) as stored, [count][J][4] floats, into out. Thread-safe. Throws
  // io::Error naming the file, the dataset and the frames on a read error or a short read.
  void read(std::int64_t begin, std::int64_t count, float* out) const;

 private:
  DirectRotations(std::string path, int fd, std::int64_t frames, int joints);
  void read_bytes(std::uint64_t address, std::size_t bytes, char* out, std::int64_t first_frame) const;

  std::string path_;
  int fd_;
  std::int64_t frames_;
  std::size_t frame_bytes_;
  std::int64_t chunk_frames_ = 0;        // 0: contiguous, at contiguous_address_
  std::uint64_t contiguous_address_ = 0;
  std::vector<std::uint64_t> chunk_address_;  // file offset of chunk k (frames [k C, (k + 1) C))
};

}  // namespace declash::io
