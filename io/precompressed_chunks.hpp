#pragma once
// Chunks deflated on the pipeline's workers for libhdf5 to write, with the file's bytes unchanged.
//
// libhdf5 runs a dataset's filters inside H5Dwrite (and at chunk-cache eviction), serially behind its
// global lock: in a gzip repair, zlib's compress2 on /frames/local_rotation was half of the CPU time, all
// of it on one thread. Writing those chunks with H5Dwrite_chunk instead would allocate them in another
// order than the chunk cache does, so the file's bytes would change. Instead a worker compresses a chunk
// ahead exactly as libhdf5's deflate filter will (the same bytes in, compress2 at the same level), and
// declash defines zlib's compress2 itself: called by libhdf5's filter with bytes a worker already
// compressed at that level (compared byte for byte), it hands out that result, else it calls zlib's. The
// output is compress2's either way, so the file is the same whether or not a chunk was found.
//
// That needs the process's compress2 to be this one: true in declash's executables, which libhdf5's
// references bind to (the dynamic linker looks in the executable first); not in a module dlopen-ed by
// another program (Python), where nothing is precompressed and libhdf5 deflates as before.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace declash::io {

// Whether libhdf5's compress2 calls reach declash's (else precompress_chunk would be wasted work).
bool precompression_reaches_libhdf5();

// Compresses what libhdf5's deflate filter will be given for a chunk (its bytes after the filters
// before deflate: HDF5's byte shuffle, when the dataset has it) at `level`, and keeps the result until
// compress2 is asked for exactly these bytes or owner forgets them. Thread-safe; at most a bounded number
// of bytes wait (beyond that a chunk is left for compress2 to compress when libhdf5 asks).
void precompress_chunk(std::uint64_t owner, int level, std::vector<unsigned char> filter_input);
// Drops what owner left unclaimed (a writer that finished or failed).
void forget_precompressed(std::uint64_t owner);

// How many compress2 calls were answered from a worker's result, and how many went to zlib (for tests).
struct PrecompressionCounts {
  std::int64_t found = 0;
  std::int64_t compressed = 0;
};
PrecompressionCounts precompression_counts();

// HDF5's shuffle filter for elements of `element_bytes` bytes, as H5Z_filter_shuffle does it: byte b of
// element i goes to b n + i (n whole elements) and trailing bytes stay where they are.
std::vector<unsigned char> hdf5_shuffled(const unsigned char* bytes, std::size_t size, std::size_t element_bytes);

}  // namespace declash::io
