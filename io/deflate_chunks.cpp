#include "io/deflate_chunks.hpp"

#include <libdeflate.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <vector>

namespace declash::io {
namespace {

struct DecompressorDeleter {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// one per thread: allocated on the thread's first chunk, reused for every later one
struct ThreadScratch {
  std::unique_ptr<libdeflate_decompressor, DecompressorDeleter> decompressor{libdeflate_alloc_decompressor()};
  std::vector<unsigned char> stored;    // stored_chunk_buffer
  std::vector<unsigned char> inflated;  // a whole inflated chunk, when only part of it is wanted or shuffled
};

ThreadScratch& scratch() {
  thread_local ThreadScratch s;
  return s;
}

unsigned char* grown(std::vector<unsigned char>& buffer, std::size_t bytes) {
  if (buffer.size() < bytes) buffer.resize(bytes);
  return buffer.data();
}

// elements [e0, e0 + count) of a shuffled run of n elements of w bytes (byte b of element i at
// in[b n + i]) back in element order into out. Four-byte elements (float32), the common case, get a
// loop GCC vectorises.
void unshuffle(const unsigned char* __restrict in, std::size_t n, std::size_t w, std::size_t e0, std::size_t count,
               unsigned char* __restrict out) {
  if (w == 4) {
    const unsigned char* __restrict b0 = in + e0;
    const unsigned char* __restrict b1 = in + n + e0;
    const unsigned char* __restrict b2 = in + 2 * n + e0;
    const unsigned char* __restrict b3 = in + 3 * n + e0;
    for (std::size_t i = 0; i < count; ++i) {
      out[4 * i] = b0[i];
      out[4 * i + 1] = b1[i];
      out[4 * i + 2] = b2[i];
      out[4 * i + 3] = b3[i];
    }
    return;
  }
  for (std::size_t b = 0; b < w; ++b)
    for (std::size_t i = 0; i < count; ++i) out[i * w + b] = in[b * n + e0 + i];
}

const char* libdeflate_reason(libdeflate_result r) {
  switch (r) {
    case LIBDEFLATE_BAD_DATA: return "not a valid zlib stream";
    case LIBDEFLATE_SHORT_OUTPUT: return "inflates to fewer bytes than a chunk";
    case LIBDEFLATE_INSUFFICIENT_SPACE: return "inflates to more bytes than a chunk";
    default: return "inflate failed";
  }
}

}  // namespace

unsigned char* stored_chunk_buffer(std::size_t bytes) { return grown(scratch().stored, bytes); }

std::string decode_chunk_bytes(const ChunkPipeline& pipeline, unsigned filter_mask, const unsigned char* stored,
                               std::size_t stored_bytes, std::size_t chunk_bytes, std::size_t first, std::size_t bytes,
                               unsigned char* out) {
  const bool deflated = pipeline.deflate && (filter_mask & pipeline.deflate_bit()) == 0;
  const bool shuffled = pipeline.shuffle && (filter_mask & pipeline.shuffle_bit()) == 0 && pipeline.element_bytes > 1 &&
                        chunk_bytes >= pipeline.element_bytes;  // HDF5's shuffle leaves such chunks as they are
  if (first > chunk_bytes || bytes > chunk_bytes - first) return "a range outside the chunk was asked for";

  // the chunk's unfiltered-by-deflate bytes: inflated (straight into out when all of it is wanted as is)
  const unsigned char* plain = stored;
  if (deflated) {
    ThreadScratch& s = scratch();
    if (s.decompressor == nullptr) return "libdeflate could not allocate a decompressor";
    const bool direct = !shuffled && first == 0 && bytes == chunk_bytes;
    unsigned char* target = direct ? out : grown(s.inflated, chunk_bytes);
    // no actual-size pointer: libdeflate then insists on exactly chunk_bytes (LIBDEFLATE_SHORT_OUTPUT)
    const libdeflate_result r =
        libdeflate_zlib_decompress(s.decompressor.get(), stored, stored_bytes, target, chunk_bytes, nullptr);
    if (r != LIBDEFLATE_SUCCESS) return std::string("deflate: ") + libdeflate_reason(r);
    if (direct) return {};
    plain = target;
  } else if (stored_bytes != chunk_bytes) {
    return "stored without deflate in " + std::to_string(stored_bytes) + " bytes, not " + std::to_string(chunk_bytes);
  }

  if (!shuffled) {
    std::memcpy(out, plain + first, bytes);
    return {};
  }
  const std::size_t w = pipeline.element_bytes;
  if (first % w != 0 || bytes % w != 0) return "a range that cuts elements was asked for";
  // HDF5 shuffles the whole elements and leaves the trailing chunk_bytes % w bytes in place
  const std::size_t n = chunk_bytes / w;
  const std::size_t whole = std::min(bytes, n * w - std::min(first, n * w));
  unshuffle(plain, n, w, first / w, whole / w, out);
  if (whole < bytes) std::memcpy(out + whole, plain + first + whole, bytes - whole);
  return {};
}

}  // namespace declash::io
