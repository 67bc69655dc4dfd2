#pragma once
// Reads a float32 frame dataset ([N, ...] rows, /frames/local_rotation above all) without libhdf5,
// straight from the file with pread, when the dataset is stored so that this gives what H5Dread would
// return: float32 little-endian, either contiguous and unfiltered or in chunks that each hold whole rows
// (chunk shape [C, ...the row's dims]), all allocated, every byte inside the file, no user block, and
// either no filters or deflate / shuffle + deflate (decoded by io/deflate_chunks.hpp). libhdf5
// serialises every call behind one global lock (inflate included), and it copies chunks through its own
// buffers; pread is thread-safe and writes into ours, so the pipeline's parallel stage reads (and
// inflates) its own shards and the serial stage is left with the small root translations.
//
// try_open checks all of that once, reads every chunk's address from one walk of the chunk index
// (io/hdf5_chunk_btree.hpp, checked against libhdf5; 16 bytes kept per chunk), and proves the result
// against H5Dread on the first and last frame; on any doubt
// it returns null and the caller keeps reading through libhdf5 (other filters, e.g. fletcher32, szip or
// a filter plugin, always do: slower, as inflate then runs on one core).

#include <hdf5.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/deflate_chunks.hpp"

namespace declash::io {

// A chunked dataset's filter pipeline (its creation plist) when it is one decode_chunk_bytes undoes: none,
// deflate, or shuffle (of 4-byte elements) then deflate; false for anything else (fletcher32, szip,
// n-bit, scale-offset, plugins, other orders).
bool decodable_pipeline(hid_t dcpl, ChunkPipeline& pipeline);

class DirectRotations {
 public:
  // Null when the dataset is not stored in a way this class reads (then use H5Dread). name is the
  // dataset's path, for error messages; each frame is a row of row_floats floats.
  static std::unique_ptr<DirectRotations> try_open(const std::string& path, hid_t dataset, const std::string& name,
                                                   std::int64_t frames, std::size_t row_floats);
  // /frames/local_rotation, J joints: rows of J x 4 floats
  static std::unique_ptr<DirectRotations> try_open(const std::string& path, hid_t dataset, std::int64_t frames,
                                                   int joints);
  ~DirectRotations();
  DirectRotations(const DirectRotations&) = delete;
  DirectRotations& operator=(const DirectRotations&) = delete;

  // Frames [begin, begin + count) as stored, [count][row] floats, into out. Thread-safe; allocates
  // nothing after a thread's first chunk. Throws io::Error (bad data) naming the file, the dataset and
  // the frames on a read error or a short read, and the chunk when its stored bytes do not decode.
  void read(std::int64_t begin, std::int64_t count, float* out) const;
  // Whether chunks are inflated here (deflate or shuffle + deflate), for tests and benchmarks.
  bool inflates() const { return pipeline_.deflate; }

 private:
  struct Chunk {
    std::uint64_t address = 0;  // file offset of the stored bytes
    std::uint32_t bytes = 0;    // stored size
    std::uint32_t mask = 0;     // H5Dget_chunk_info's filter_mask: bit i set = filter i skipped
  };
  static_assert(sizeof(Chunk) == 16);

  DirectRotations(std::string path, std::string name, int fd, std::int64_t frames, std::size_t row_floats);
  void read_bytes(std::uint64_t address, std::size_t bytes, char* out, std::int64_t first_frame, std::int64_t chunk) const;
  bool stored_plain(const Chunk& c) const;  // every filter skipped: the stored bytes are the rows

  std::string path_;
  std::string name_;
  int fd_;
  std::int64_t frames_;
  std::size_t frame_bytes_;
  std::int64_t chunk_frames_ = 0;        // 0: contiguous, at contiguous_address_
  std::uint64_t contiguous_address_ = 0;
  ChunkPipeline pipeline_;               // no filters, deflate, or shuffle + deflate
  std::vector<Chunk> chunk_;             // chunk k holds frames [k C, (k + 1) C)
};

}  // namespace declash::io
