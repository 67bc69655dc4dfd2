#pragma once
// Decodes HDF5 chunks stored through the deflate filter, or shuffle then deflate (what h5py's
// compression="gzip", shuffle=True and `declash generate --compression gzip` write), without libhdf5.
// libhdf5 decodes chunks inside its global lock, so a gzip file inflates on one core whatever the
// thread count; this decodes on the calling thread, so the pipeline's workers inflate their own shards.
//
// Inflate is libdeflate's (libdeflate_zlib_decompress: HDF5's deflate filter writes zlib streams),
// 2.1x zlib's inflate on these chunks, 1.2x ISA-L's (perf/RESULTS.md, "Compressed chunks on the workers").
// Each thread keeps one decompressor and one chunk buffer, grown to the largest chunk it has seen and
// then reused: after the first chunk, decoding allocates nothing.

#include <cstddef>
#include <cstdint>
#include <string>

namespace declash::io {

// The filters of a chunked dataset's pipeline that decode_chunk_bytes undoes, in HDF5's order: shuffle
// (filter 0, when present) before deflate (the last filter). No other filter is decoded here.
struct ChunkPipeline {
  bool shuffle = false;            // byte shuffle of element_bytes-wide elements
  bool deflate = false;            // zlib stream
  std::size_t element_bytes = 4;   // the shuffle's element size (the dataset's type size)
  int deflate_level = -1;          // deflate's level (0-9) when its one parameter is one, else -1
  unsigned shuffle_bit() const { return shuffle ? 1u : 0u; }           // filter_mask bit of the shuffle
  unsigned deflate_bit() const { return shuffle ? 2u : deflate ? 1u : 0u; }  // and of deflate
};

// Bytes [first, first + bytes) of one chunk as libhdf5 would return it (chunk_bytes long decoded) into
// out, from its stored bytes. filter_mask is H5Dget_chunk_info's: bit i set means filter i of the
// pipeline was skipped for this chunk (an optional filter that failed; the chunk is stored without it).
// Requires first and bytes to be multiples of element_bytes when the shuffle applies. Thread-safe.
// Returns an empty string, or what is wrong with the stored bytes (corrupt stream, wrong length).
std::string decode_chunk_bytes(const ChunkPipeline& pipeline, unsigned filter_mask, const unsigned char* stored,
                               std::size_t stored_bytes, std::size_t chunk_bytes, std::size_t first, std::size_t bytes,
                               unsigned char* out);

// The calling thread's buffer for stored (still filtered) chunk bytes, at least `bytes` long. Reused
// by every later call on the same thread; decode_chunk_bytes uses a second buffer of its own.
unsigned char* stored_chunk_buffer(std::size_t bytes);

}  // namespace declash::io
