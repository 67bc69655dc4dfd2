// io/direct_rotations and io/deflate_chunks: frames read with pread (and inflated by libdeflate) are the
// bytes H5Dread returns, for every pipeline declash decodes itself and every filter mask a chunk can
// carry; a corrupt chunk is bad data naming the file, the dataset and the chunk; any other filter is
// left to libhdf5.

#include "io/direct_rotations.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

#include "io/deflate_chunks.hpp"
#include "io/error.hpp"
#include "io/hdf5_reader.hpp"
#include "tests/io/hdf5_test_files.hpp"

namespace declash::io {
namespace {

using testing::RawFile;
using testing::TempDir;

constexpr int kJoints = 24;
constexpr std::size_t kRow = kJoints * 4;

// SMPL-24 motion whose quaternions are rounded to 1/256 (so that deflate always shrinks a chunk and no
// chunk is stored without it; rounding leaves them off unit length, which the reader does not check)
engine::MotionData compressible_motion(std::uint32_t seed, const std::vector<std::int64_t>& clips) {
  engine::MotionData data = testing::random_motion(seed, clips);
  for (float& q : data.frames.local_rotation) q = std::round(q * 256.0f) / 256.0f;
  return data;
}

// a file whose two frame datasets are chunked by `chunk` with the given filters
std::string write_motion(const TempDir& dir, const engine::MotionData& data, hsize_t chunk, int gzip, bool shuffle,
                         bool fletcher32 = false, const std::string& name = "walk.h5") {
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  for (const char* dataset : {"/frames/local_rotation", "/frames/root_translation"}) {
    raw.dataset(dataset).chunk = chunk;
    raw.dataset(dataset).gzip = gzip;
    raw.dataset(dataset).shuffle = shuffle;
    raw.dataset(dataset).fletcher32 = fletcher32;
  }
  const std::string path = dir.file(name);
  testing::write_raw(path, raw);
  return path;
}

// an open dataset of a file, closed with the file
struct OpenDataset {
  hid_t file = -1, dataset = -1;
  OpenDataset(const std::string& path, const char* name) {
    file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    dataset = H5Dopen2(file, name, H5P_DEFAULT);
  }
  ~OpenDataset() {
    H5Dclose(dataset);
    H5Fclose(file);
  }
};

// frames [begin, begin + count) of an [N, row] float dataset (row = a x b) through H5Dread: the reference
std::vector<float> h5dread(hid_t dataset, std::int64_t begin, std::int64_t count) {
  const hid_t space = H5Dget_space(dataset);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  std::vector<hsize_t> start(dims.size(), 0), extent = dims;
  start[0] = static_cast<hsize_t>(begin);
  extent[0] = static_cast<hsize_t>(count);
  std::size_t floats = 1;
  for (const hsize_t d : extent) floats *= static_cast<std::size_t>(d);
  std::vector<float> out(floats);
  H5Sselect_hyperslab(space, H5S_SELECT_SET, start.data(), nullptr, extent.data(), nullptr);
  const hid_t memory = H5Screate_simple(rank, extent.data(), nullptr);
  EXPECT_GE(H5Dread(dataset, H5T_NATIVE_FLOAT, memory, space, H5P_DEFAULT, out.data()), 0);
  H5Sclose(memory);
  H5Sclose(space);
  return out;
}

// every block of a seeded random partition of [0, N), and the whole range, read both ways: equal bytes
void expect_reads_equal_h5dread(const DirectRotations& direct, hid_t dataset, std::int64_t frames, std::size_t row,
                                std::uint32_t seed) {
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::int64_t> length(1, 40);
  std::vector<float> mine;
  for (std::int64_t begin = 0; begin < frames;) {
    const std::int64_t count = std::min(length(rng), frames - begin);
    mine.assign(static_cast<std::size_t>(count) * row, -1.0f);
    direct.read(begin, count, mine.data());
    const std::vector<float> theirs = h5dread(dataset, begin, count);
    ASSERT_EQ(std::memcmp(mine.data(), theirs.data(), mine.size() * sizeof(float)), 0) << "frames from " << begin;
    begin += count;
  }
  mine.assign(static_cast<std::size_t>(frames) * row, -1.0f);
  direct.read(0, frames, mine.data());
  const std::vector<float> theirs = h5dread(dataset, 0, frames);
  EXPECT_EQ(std::memcmp(mine.data(), theirs.data(), mine.size() * sizeof(float)), 0);
}

// filter masks of every chunk of a dataset
std::vector<unsigned> chunk_masks(hid_t dataset, std::int64_t frames, hsize_t chunk) {
  std::vector<unsigned> masks;
  for (hsize_t f = 0; f < static_cast<hsize_t>(frames); f += chunk) {
    const hsize_t offset[3] = {f, 0, 0};
    unsigned mask = 0;
    haddr_t address = 0;
    hsize_t size = 0;
    EXPECT_GE(H5Dget_chunk_info_by_coord(dataset, offset, &mask, &address, &size), 0);
    masks.push_back(mask);
  }
  return masks;
}

TEST(DirectRotations, InflatedChunksEqualH5DreadBitForBit) {
  // 100 frames: chunks of 16 leave a partial last chunk; chunks of 7 cut every block differently
  const engine::MotionData smooth = compressible_motion(21, {60, 40});
  const engine::MotionData noisy = testing::random_motion(22, {60, 40});
  TempDir dir;
  for (const bool shuffle : {false, true}) {
    for (const hsize_t chunk : {hsize_t{16}, hsize_t{7}, hsize_t{100}}) {
      for (const engine::MotionData* data : {&smooth, &noisy}) {
        SCOPED_TRACE(std::string(shuffle ? "shuffle + deflate" : "deflate") + ", chunk " + std::to_string(chunk) +
                     (data == &smooth ? ", compressible" : ", random floats"));
        const std::string path = write_motion(dir, *data, chunk, 6, shuffle);
        const std::int64_t frames = data->header.num_frames;
        {
          const OpenDataset d(path, "/frames/local_rotation");
          // the compressible motion is deflated in every chunk (so the inflate path is what is tested)
          if (data == &smooth) {
            for (const unsigned mask : chunk_masks(d.dataset, frames, chunk)) EXPECT_EQ(mask, 0u);
          }
          const auto direct = DirectRotations::try_open(path, d.dataset, frames, kJoints);
          ASSERT_NE(direct, nullptr);
          EXPECT_TRUE(direct->inflates());
          expect_reads_equal_h5dread(*direct, d.dataset, frames, kRow, static_cast<std::uint32_t>(chunk));
        }
        {
          const OpenDataset d(path, "/frames/root_translation");
          const auto direct = DirectRotations::try_open(path, d.dataset, "/frames/root_translation", frames, 3);
          ASSERT_NE(direct, nullptr);
          expect_reads_equal_h5dread(*direct, d.dataset, frames, 3, 5);
        }
        // and through the reader: what it hands out, stored hashes included, is what it hands out when
        // libhdf5 reads everything (read in two uneven pieces, the second starting inside a chunk)
        Hdf5Reader reader(path);
        EXPECT_TRUE(reader.reads_rotations_directly());
        EXPECT_TRUE(reader.reads_translations_directly());
        Hdf5Reader through_libhdf5(path, false);
        EXPECT_FALSE(through_libhdf5.reads_translations_directly());
        for (const auto& [begin, count] : {std::pair<std::int64_t, std::int64_t>{0, 37}, {37, frames - 37}}) {
          engine::FrameBlock mine, theirs;
          reader.read(begin, count, mine);
          through_libhdf5.read(begin, count, theirs);
          EXPECT_EQ(mine.local_rotation, theirs.local_rotation);
          EXPECT_EQ(mine.root_translation, theirs.root_translation);
          EXPECT_EQ(mine.stored_hash, theirs.stored_hash);
        }
      }
    }
  }
}

// HDF5 shuffle of 4-byte elements, written out plainly: byte b of element i goes to b n + i
std::vector<unsigned char> shuffled(const unsigned char* bytes, std::size_t size) {
  const std::size_t n = size / 4;
  std::vector<unsigned char> out(size);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t b = 0; b < 4; ++b) out[b * n + i] = bytes[4 * i + b];
  return out;
}

std::vector<unsigned char> zlib_compressed(const std::vector<unsigned char>& bytes) {
  uLongf size = compressBound(static_cast<uLong>(bytes.size()));
  std::vector<unsigned char> out(size);
  EXPECT_EQ(compress2(out.data(), &size, bytes.data(), static_cast<uLong>(bytes.size()), 6), Z_OK);
  out.resize(size);
  return out;
}

TEST(DirectRotations, ChunksThatSkippedAFilterAreDecodedAsLibhdf5DecodesThem) {
  // shuffle + deflate, then chunks 1-3 rewritten with a filter mask: 1 = shuffle skipped (deflated
  // only), 2 = deflate skipped (shuffled only), 3 = both skipped (stored as is), as an optional filter
  // that failed leaves them; H5Dread honours the mask, and so must the direct reader
  const engine::MotionData data = compressible_motion(31, {80});
  TempDir dir;
  const hsize_t chunk = 16;
  const std::string path = write_motion(dir, data, chunk, 4, true);
  const std::size_t chunk_bytes = chunk * kRow * sizeof(float);
  {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t dataset = H5Dopen2(file, "/frames/local_rotation", H5P_DEFAULT);
    const std::vector<float> frames = h5dread(dataset, 0, 80);
    for (const unsigned mask : {1u, 2u, 3u}) {
      const auto* raw = reinterpret_cast<const unsigned char*>(frames.data() + mask * chunk * kRow);
      std::vector<unsigned char> stored(raw, raw + chunk_bytes);
      if ((mask & 1u) == 0) stored = shuffled(stored.data(), stored.size());
      if ((mask & 2u) == 0) stored = zlib_compressed(stored);
      const hsize_t offset[3] = {mask * chunk, 0, 0};
      ASSERT_GE(H5Dwrite_chunk(dataset, H5P_DEFAULT, mask, offset, stored.size(), stored.data()), 0);
    }
    H5Dclose(dataset);
    H5Fclose(file);
  }
  const OpenDataset d(path, "/frames/local_rotation");
  EXPECT_EQ(chunk_masks(d.dataset, 80, chunk), (std::vector<unsigned>{0, 1, 2, 3, 0}));
  const auto direct = DirectRotations::try_open(path, d.dataset, 80, kJoints);
  ASSERT_NE(direct, nullptr);
  expect_reads_equal_h5dread(*direct, d.dataset, 80, kRow, 3);
  // and the frames are still the file's
  std::vector<float> all(80 * kRow);
  direct->read(0, 80, all.data());
  for (std::size_t i = 0; i < all.size(); i += 4) {
    const float* q = data.frames.local_rotation.data() + i;  // wxyz; stored xyzw
    ASSERT_EQ(all[i + 3], q[0]) << "float " << i;
    ASSERT_EQ(all[i], q[1]) << "float " << i;
  }
}

// flips `count` bytes in the middle of the stored bytes of one chunk of /frames/local_rotation
void corrupt_chunk(const std::string& path, hsize_t first_frame, std::size_t count) {
  haddr_t address = 0;
  hsize_t size = 0;
  {
    const OpenDataset d(path, "/frames/local_rotation");
    const hsize_t offset[3] = {first_frame, 0, 0};
    unsigned mask = 1;
    ASSERT_GE(H5Dget_chunk_info_by_coord(d.dataset, offset, &mask, &address, &size), 0);
    ASSERT_EQ(mask, 0u);
    ASSERT_GT(size, count + 16);
  }
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  std::vector<char> bytes(count);
  const auto at = static_cast<std::streamoff>(address + size / 2);
  file.seekg(at);
  file.read(bytes.data(), static_cast<std::streamsize>(count));
  for (char& b : bytes) b = static_cast<char>(~b);
  file.seekp(at);
  file.write(bytes.data(), static_cast<std::streamsize>(count));
  ASSERT_TRUE(file.good());
}

TEST(DirectRotations, CorruptDeflateChunkIsBadDataNamingTheDatasetAndChunk) {
  const engine::MotionData data = compressible_motion(41, {50, 30});
  TempDir dir;
  for (const bool shuffle : {false, true}) {
    SCOPED_TRACE(shuffle ? "shuffle + deflate" : "deflate");
    const std::string path = write_motion(dir, data, 16, 6, shuffle);
    corrupt_chunk(path, 32, 8);  // chunk 2: frames [32, 48)
    Hdf5Reader reader(path);
    // chunks 0 and 4 (the proof's first and last frames) are intact: the direct reader is used
    ASSERT_TRUE(reader.reads_rotations_directly());
    engine::FrameBlock block;
    reader.read(0, 32, block);  // chunks 0 and 1 read fine
    EXPECT_EQ(block.count, 32);
    for (const auto& [begin, count] : {std::pair<std::int64_t, std::int64_t>{32, 16}, {40, 1}, {20, 40}}) {
      try {
        reader.read(begin, count, block);
        ADD_FAILURE() << "frames from " << begin << " were read";
      } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::bad_data);
        const std::string message = e.what();
        EXPECT_NE(message.find("walk.h5:/frames/local_rotation: chunk 2 (frames [32, 48)"), std::string::npos) << message;
        EXPECT_NE(message.find("is corrupt"), std::string::npos) << message;
      }
    }
  }
}

TEST(DirectRotations, CorruptFirstChunkFallsBackToLibhdf5WhichRefusesItToo) {
  // the proof on the first frame fails: libhdf5 reads, and its own inflate refuses the chunk
  const engine::MotionData data = compressible_motion(42, {40});
  TempDir dir;
  const std::string path = write_motion(dir, data, 16, 6, true);
  corrupt_chunk(path, 0, 64);
  try {
    Hdf5Reader reader(path);
    EXPECT_FALSE(reader.reads_rotations_directly());
    engine::FrameBlock block;
    reader.read(0, 16, block);
    ADD_FAILURE() << "a corrupt chunk was read";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    EXPECT_NE(std::string(e.what()).find("/frames/local_rotation"), std::string::npos) << e.what();
  }
}

TEST(DirectRotations, OtherFiltersAreLeftToLibhdf5) {
  // fletcher32 after shuffle + deflate, and shuffle alone: libhdf5 decodes, the frames are the same
  const engine::MotionData data = compressible_motion(51, {30, 20});
  TempDir dir;
  struct Case {
    const char* name;
    int gzip;
    bool shuffle, fletcher32;
  };
  for (const Case c : {Case{"shuffle + deflate + fletcher32", 4, true, true}, Case{"fletcher32", -1, false, true},
                       Case{"shuffle only", -1, true, false}}) {
    SCOPED_TRACE(c.name);
    const std::string path = write_motion(dir, data, 16, c.gzip, c.shuffle, c.fletcher32);
    {
      const OpenDataset d(path, "/frames/local_rotation");
      EXPECT_EQ(DirectRotations::try_open(path, d.dataset, 50, kJoints), nullptr);
    }
    Hdf5Reader reader(path);
    EXPECT_FALSE(reader.reads_rotations_directly());
    engine::FrameBlock block;
    reader.read(0, 50, block);
    EXPECT_EQ(block.local_rotation, data.frames.local_rotation);
    EXPECT_EQ(block.root_translation, data.frames.root_translation);
  }
}

TEST(DirectRotations, NonFiniteRootTranslationInAGzipFileIsRefusedNamingTheFrame) {
  // the root translations are inflated and checked on the workers with the quaternions (finish_read)
  engine::MotionData data = compressible_motion(61, {50});
  data.frames.root_translation[3 * 37 + 1] = std::numeric_limits<float>::quiet_NaN();
  TempDir dir;
  const std::string path = write_motion(dir, data, 16, 4, true);
  Hdf5Reader reader(path);
  ASSERT_TRUE(reader.reads_rotations_directly());
  ASSERT_TRUE(reader.reads_translations_directly());
  engine::FrameBlock block;
  reader.read(0, 32, block);
  try {
    reader.read(30, 20, block);
    ADD_FAILURE() << "a NaN root translation was read";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    EXPECT_NE(std::string(e.what()).find("walk.h5:/frames/root_translation: frame 37 is not finite"), std::string::npos)
        << e.what();
  }
}

TEST(DeflateChunks, DecodeRefusesStreamsOfTheWrongLength) {
  // a zlib stream of 100 bytes is not a chunk of 96 or of 104: both are refused, never overrun
  std::vector<unsigned char> plain(100);
  for (std::size_t i = 0; i < plain.size(); ++i) plain[i] = static_cast<unsigned char>(i * 7);
  const std::vector<unsigned char> stored = zlib_compressed(plain);
  ChunkPipeline deflate;
  deflate.deflate = true;
  std::vector<unsigned char> out(104, 0xAB);
  EXPECT_NE(decode_chunk_bytes(deflate, 0, stored.data(), stored.size(), 104, 0, 104, out.data()), "");
  EXPECT_NE(decode_chunk_bytes(deflate, 0, stored.data(), stored.size(), 96, 0, 96, out.data()), "");
  EXPECT_EQ(out[100], 0xAB);
  EXPECT_EQ(decode_chunk_bytes(deflate, 0, stored.data(), stored.size(), 100, 0, 100, out.data()), "");
  EXPECT_TRUE(std::equal(plain.begin(), plain.end(), out.begin()));
  // a slice, shuffled: the elements [5, 20) of 25
  ChunkPipeline both = deflate;
  both.shuffle = true;
  const std::vector<unsigned char> stored_shuffled = zlib_compressed(shuffled(plain.data(), plain.size()));
  EXPECT_EQ(decode_chunk_bytes(both, 0, stored_shuffled.data(), stored_shuffled.size(), 100, 20, 60, out.data()), "");
  EXPECT_TRUE(std::equal(plain.begin() + 20, plain.begin() + 80, out.begin()));
  // a range past the chunk, or cutting elements, is refused
  EXPECT_NE(decode_chunk_bytes(both, 0, stored_shuffled.data(), stored_shuffled.size(), 100, 96, 8, out.data()), "");
  EXPECT_NE(decode_chunk_bytes(both, 0, stored_shuffled.data(), stored_shuffled.size(), 100, 2, 8, out.data()), "");
  // stored as is (mask: deflate skipped) must be exactly a chunk long
  EXPECT_NE(decode_chunk_bytes(deflate, 1, plain.data(), 99, 100, 0, 100, out.data()), "");
}

}  // namespace
}  // namespace declash::io
