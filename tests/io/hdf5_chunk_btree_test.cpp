// io/hdf5_chunk_btree: one walk of a dataset's chunk B-tree gives, for every chunk, the record libhdf5's
// H5Dget_chunk_info_by_coord gives (address, stored size, filter mask), on trees of several levels,
// a partial last chunk and chunks rewritten elsewhere with a filter skipped; the direct reader built on
// it reads every frame as H5Dread does; index formats it does not read are left to libhdf5.

#include "io/hdf5_chunk_btree.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstring>

#include "io/direct_rotations.hpp"
#include "tests/io/hdf5_test_files.hpp"

namespace declash::io {
namespace {

using testing::TempDir;

constexpr int kJoints = 24;
constexpr std::size_t kRow = kJoints * 4;

// 1000 frames of SMPL-24 in chunks of `chunk` frames (1000 = 142 x 7 + 6: a partial last chunk)
std::string write_file(const TempDir& dir, const std::string& name, hsize_t chunk, int gzip, hid_t fapl = H5P_DEFAULT) {
  engine::MotionData data = testing::random_motion(7, {600, 400});
  for (float& q : data.frames.local_rotation) q = std::round(q * 256.0f) / 256.0f;  // deflate always shrinks
  testing::RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/frames/local_rotation").chunk = chunk;
  raw.dataset("/frames/local_rotation").gzip = gzip;
  raw.dataset("/frames/local_rotation").shuffle = gzip >= 0;
  const std::string path = dir.file(name);
  testing::write_raw(path, raw, fapl);
  return path;
}

struct Open {
  hid_t file, dataset;
  int fd;
  std::uint64_t size = 0;
  explicit Open(const std::string& path, unsigned flags = H5F_ACC_RDONLY)
      : file(H5Fopen(path.c_str(), flags, H5P_DEFAULT)),
        dataset(H5Dopen2(file, "/frames/local_rotation", H5P_DEFAULT)),
        fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC)) {
    struct stat st {};
    if (fd >= 0 && ::fstat(fd, &st) == 0) size = static_cast<std::uint64_t>(st.st_size);
  }
  ~Open() {
    ::close(fd);
    H5Dclose(dataset);
    H5Fclose(file);
  }
};

std::vector<float> h5dread(hid_t dataset, hsize_t frames) {
  std::vector<float> out(frames * kRow);
  EXPECT_GE(H5Dread(dataset, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), 0);
  return out;
}

// chunks 1, 2 and 3 rewritten as a failed optional filter leaves them (mask 1: shuffle skipped, 2:
// deflate skipped, 3: both) with H5Dwrite_chunk: their stored sizes change, so libhdf5 moves them
void rewrite_with_masks(const std::string& path, hsize_t chunk) {
  const Open o(path, H5F_ACC_RDWR);
  const std::vector<float> frames = h5dread(o.dataset, 1000);
  const std::size_t bytes = chunk * kRow * sizeof(float);
  for (const unsigned mask : {1u, 2u, 3u}) {
    const auto* raw = reinterpret_cast<const unsigned char*>(frames.data() + mask * chunk * kRow);
    std::vector<unsigned char> stored(raw, raw + bytes);
    if ((mask & 1u) == 0) {  // shuffle of 4-byte elements: byte b of element i goes to b n + i
      const std::size_t n = bytes / 4;
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t b = 0; b < 4; ++b) stored[b * n + i] = raw[4 * i + b];
    }
    if ((mask & 2u) == 0) {
      uLongf size = compressBound(static_cast<uLong>(stored.size()));
      std::vector<unsigned char> deflated(size);
      ASSERT_EQ(compress2(deflated.data(), &size, stored.data(), static_cast<uLong>(stored.size()), 6), Z_OK);
      deflated.resize(size);
      stored = deflated;
    }
    const hsize_t offset[3] = {mask * chunk, 0, 0};
    ASSERT_GE(H5Dwrite_chunk(o.dataset, H5P_DEFAULT, mask, offset, stored.size(), stored.data()), 0);
  }
}

// every chunk's walked record against libhdf5's by-coordinate lookup, then every frame of the direct
// reader against H5Dread (the whole range at once, and in blocks of 5 that straddle chunk edges)
void expect_walk_and_reads_match(const std::string& path, hsize_t chunk, bool masks_rewritten) {
  const Open o(path);
  const std::vector<hsize_t> shape = {chunk, kJoints, 4};
  const std::size_t chunks = (1000 + chunk - 1) / chunk;
  std::vector<IndexedChunk> walked;
  ASSERT_TRUE(walk_chunk_btree(o.fd, o.size, o.dataset, shape, chunks, walked));
  ASSERT_EQ(walked.size(), chunks);
  for (std::size_t k = 0; k < chunks; ++k) {
    const hsize_t offset[3] = {k * chunk, 0, 0};
    unsigned mask = 99;
    haddr_t address = 0;
    hsize_t size = 0;
    ASSERT_GE(H5Dget_chunk_info_by_coord(o.dataset, offset, &mask, &address, &size), 0);
    EXPECT_EQ(walked[k].first_row, k * chunk) << "chunk " << k;
    EXPECT_EQ(walked[k].address, address) << "chunk " << k;
    EXPECT_EQ(walked[k].bytes, size) << "chunk " << k;
    EXPECT_EQ(walked[k].mask, mask) << "chunk " << k;
    if (masks_rewritten) {
      EXPECT_EQ(mask, k >= 1 && k <= 3 ? k : 0u) << "chunk " << k;
    }
  }
  // the rewritten chunks moved: the walk's order is the index's, not the file's
  if (masks_rewritten) {
    EXPECT_GT(walked[1].address, walked[chunks - 1].address);
  }
  // a bound below the count of records is refused, never overrun
  EXPECT_FALSE(walk_chunk_btree(o.fd, o.size, o.dataset, shape, chunks - 1, walked));

  const auto direct = DirectRotations::try_open(path, o.dataset, 1000, kJoints);
  ASSERT_NE(direct, nullptr);
  const std::vector<float> theirs = h5dread(o.dataset, 1000);
  std::vector<float> mine(theirs.size(), -1.0f);
  direct->read(0, 1000, mine.data());
  for (std::size_t f = 0; f < 1000; ++f)
    ASSERT_EQ(std::memcmp(&mine[f * kRow], &theirs[f * kRow], kRow * sizeof(float)), 0) << "frame " << f;
  for (std::int64_t begin = 0; begin < 1000; begin += 5) {
    std::vector<float> block(5 * kRow, -1.0f);
    direct->read(begin, 5, block.data());
    ASSERT_EQ(std::memcmp(block.data(), &theirs[static_cast<std::size_t>(begin) * kRow], block.size() * sizeof(float)), 0)
        << "frames from " << begin;
  }
}

TEST(ChunkBtree, WalkGivesLibhdf5sRecordForEveryChunkAndTheDirectReaderEveryFrame) {
  TempDir dir;
  // 143 chunks of 7: a tree of several nodes (libhdf5 keeps at most 64 chunks a leaf) and a partial
  // last chunk; one chunk of 1000 (a single leaf entry); unfiltered and shuffle + deflate
  for (const hsize_t chunk : {hsize_t{7}, hsize_t{1000}, hsize_t{16}}) {
    for (const int gzip : {-1, 6}) {
      SCOPED_TRACE("chunk " + std::to_string(chunk) + (gzip >= 0 ? ", shuffle + deflate" : ", unfiltered"));
      const std::string path = write_file(dir, "walk.h5", chunk, gzip);
      expect_walk_and_reads_match(path, chunk, false);
    }
  }
  for (const hsize_t chunk : {hsize_t{7}, hsize_t{16}}) {
    SCOPED_TRACE("chunk " + std::to_string(chunk) + ", chunks 1-3 rewritten with a filter skipped");
    const std::string path = write_file(dir, "masks.h5", chunk, 6);
    rewrite_with_masks(path, chunk);
    expect_walk_and_reads_match(path, chunk, true);
  }
}

TEST(ChunkBtree, OtherIndexFormatsAreLeftToLibhdf5) {
  // the newest file format indexes chunks with a fixed array, not a B-tree: the walk declines, and the
  // direct reader still opens (through libhdf5's lookups) and reads what H5Dread reads
  TempDir dir;
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
  const std::string path = write_file(dir, "latest.h5", 7, 6, fapl);
  H5Pclose(fapl);
  const Open o(path);
  std::vector<IndexedChunk> walked;
  EXPECT_FALSE(walk_chunk_btree(o.fd, o.size, o.dataset, {7, kJoints, 4}, 143, walked));
  const auto direct = DirectRotations::try_open(path, o.dataset, 1000, kJoints);
  ASSERT_NE(direct, nullptr);
  const std::vector<float> theirs = h5dread(o.dataset, 1000);
  std::vector<float> mine(theirs.size(), -1.0f);
  direct->read(0, 1000, mine.data());
  EXPECT_EQ(std::memcmp(mine.data(), theirs.data(), mine.size() * sizeof(float)), 0);
}

TEST(ChunkBtree, CorruptIndexNodesAreDeclinedNotFollowed) {
  // every chunk B-tree node's signature overwritten (the file's only chunked dataset is
  // /frames/local_rotation): the walk declines instead of reading them
  TempDir dir;
  const std::string path = write_file(dir, "corrupt.h5", 7, -1);
  int corrupted = 0;
  {
    const Open o(path);
    std::vector<char> bytes(o.size);
    ASSERT_EQ(::pread(o.fd, bytes.data(), bytes.size(), 0), static_cast<ssize_t>(bytes.size()));
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    for (std::size_t at = 0; at + 5 <= bytes.size(); ++at)
      if (std::memcmp(&bytes[at], "TREE", 4) == 0 && bytes[at + 4] == 1) {  // type 1: a chunk node
        ASSERT_EQ(::pwrite(fd, "XXXX", 4, static_cast<off_t>(at)), 4);
        ++corrupted;
      }
    ::close(fd);
  }
  EXPECT_GE(corrupted, 4);  // 143 chunks: at least three leaves and a root
  const Open o(path);
  ASSERT_GE(o.dataset, 0);
  std::vector<IndexedChunk> walked;
  EXPECT_FALSE(walk_chunk_btree(o.fd, o.size, o.dataset, {7, kJoints, 4}, 143, walked));
}

}  // namespace
}  // namespace declash::io
