// declash_inflate_bound FILE [DATASET]: the speed limit that inflating a gzip file's chunks sets.
//
// Reads every stored chunk of DATASET (default /frames/local_rotation) of a deflate or shuffle + deflate
// file into memory with H5Dread_chunk, then times, on one thread, over all of them (best of 3, in the
// thread's CPU time, so that a loaded machine's waits are not counted):
//   - zlib's uncompress (what libhdf5's deflate filter runs),
//   - libdeflate_zlib_decompress (what io/deflate_chunks runs),
//   - io::decode_chunk_bytes, declash's whole decode (libdeflate, then the unshuffle into place).
// Prints one JSON line per decoder with the inflated bytes and frames per second of one core; the
// 24-joint body's 384 bytes per frame turn bytes into frames. No file reads are timed.

#include <hdf5.h>
#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <ctime>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "io/deflate_chunks.hpp"

namespace {

struct Chunk {
  std::vector<unsigned char> bytes;
  unsigned mask = 0;
};

// this thread's CPU time in seconds: on a shared machine, the time it ran, not the time it waited
double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

template <class Decode>
double best_seconds(const std::vector<Chunk>& chunks, Decode decode) {
  double best = 1e30;
  for (int rep = 0; rep < 3; ++rep) {
    const double t0 = thread_seconds();
    for (const Chunk& c : chunks)
      if (!decode(c)) return -1.0;
    best = std::min(best, thread_seconds() - t0);
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: declash_inflate_bound FILE [DATASET]\n");
    return 64;
  }
  const char* name = argc > 2 ? argv[2] : "/frames/local_rotation";
  const hid_t file = H5Fopen(argv[1], H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t dataset = file >= 0 ? H5Dopen2(file, name, H5P_DEFAULT) : -1;
  if (dataset < 0) return 66;
  const hid_t dcpl = H5Dget_create_plist(dataset);
  const hid_t space = H5Dget_space(dataset);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank)), chunk(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  if (H5Pget_chunk(dcpl, rank, chunk.data()) != rank) return 65;
  declash::io::ChunkPipeline pipeline;
  for (int i = 0; i < H5Pget_nfilters(dcpl); ++i) {
    unsigned flags = 0, config = 0, values[8] = {0};
    std::size_t count = 8;
    const H5Z_filter_t id = H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &count, values, 0, nullptr, &config);
    if (id == H5Z_FILTER_SHUFFLE) pipeline.shuffle = true;
    else if (id == H5Z_FILTER_DEFLATE) pipeline.deflate = true;
    else return 65;
  }
  if (!pipeline.deflate) return 65;
  std::size_t chunk_bytes = sizeof(float), row_bytes = sizeof(float);
  for (int i = 0; i < rank; ++i) chunk_bytes *= static_cast<std::size_t>(chunk[static_cast<std::size_t>(i)]);
  for (int i = 1; i < rank; ++i) row_bytes *= static_cast<std::size_t>(dims[static_cast<std::size_t>(i)]);

  // every stored chunk, in order (chunks that skipped deflate would time nothing: they are counted apart)
  std::vector<Chunk> chunks;
  std::size_t stored = 0, skipped = 0;
  std::vector<hsize_t> offset(static_cast<std::size_t>(rank), 0);
  for (hsize_t f = 0; f < dims[0]; f += chunk[0]) {
    offset[0] = f;
    hsize_t size = 0;
    if (H5Dget_chunk_storage_size(dataset, offset.data(), &size) < 0) return 65;
    Chunk c;
    c.bytes.resize(size);
    std::uint32_t mask = 0;
    if (H5Dread_chunk(dataset, H5P_DEFAULT, offset.data(), &mask, c.bytes.data()) < 0) return 65;
    c.mask = mask;
    if (mask != 0) {
      ++skipped;
      continue;
    }
    stored += size;
    chunks.push_back(std::move(c));
  }
  H5Sclose(space);
  H5Pclose(dcpl);
  H5Dclose(dataset);
  H5Fclose(file);

  std::vector<unsigned char> out(chunk_bytes), inflated(chunk_bytes);
  libdeflate_decompressor* decompressor = libdeflate_alloc_decompressor();
  const double zlib = best_seconds(chunks, [&](const Chunk& c) {
    uLongf length = static_cast<uLongf>(chunk_bytes);
    return uncompress(out.data(), &length, c.bytes.data(), static_cast<uLong>(c.bytes.size())) == Z_OK &&
           length == chunk_bytes;
  });
  const double libdeflate = best_seconds(chunks, [&](const Chunk& c) {
    return libdeflate_zlib_decompress(decompressor, c.bytes.data(), c.bytes.size(), out.data(), chunk_bytes, nullptr) ==
           LIBDEFLATE_SUCCESS;
  });
  const double declash = best_seconds(chunks, [&](const Chunk& c) {
    return declash::io::decode_chunk_bytes(pipeline, c.mask, c.bytes.data(), c.bytes.size(), chunk_bytes, 0, chunk_bytes,
                                           out.data())
        .empty();
  });
  libdeflate_free_decompressor(decompressor);

  const double bytes = static_cast<double>(chunks.size() * chunk_bytes);
  std::printf("{\"dataset\": \"%s\", \"chunks\": %zu, \"skipped_deflate\": %zu, \"ratio\": %.3f, \"shuffle\": %s}\n",
              name, chunks.size(), skipped, bytes / static_cast<double>(stored), pipeline.shuffle ? "true" : "false");
  for (const auto& [decoder, seconds] : {std::pair{"zlib", zlib}, {"libdeflate", libdeflate}, {"declash_decode", declash}}) {
    if (seconds <= 0) {
      std::printf("{\"decoder\": \"%s\", \"failed\": true}\n", decoder);
      continue;
    }
    std::printf("{\"decoder\": \"%s\", \"seconds\": %.4f, \"bytes_per_second\": %.4g, \"frames_per_second\": %.4g}\n",
                decoder, seconds, bytes / seconds, bytes / static_cast<double>(row_bytes) / seconds);
  }
  return 0;
}
