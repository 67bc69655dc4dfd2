// Chunks deflated on the workers (io/precompressed_chunks.hpp): a repair whose writer deflates ahead
// writes the same file, byte for byte, as one that leaves every chunk to libhdf5's filter, and libhdf5
// really took the workers' results; the shuffle the workers apply is libhdf5's own.
#include "io/precompressed_chunks.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <stdlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

#include "engine/pipeline/run_pipeline.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"
#include "tests/io/hdf5_test_files.hpp"

namespace declash::io {
namespace {

using testing::RawFile;
using testing::TempDir;

// quaternions rounded to 1/256, so that deflate shrinks every chunk (none is stored without it)
std::string write_input(const TempDir& dir, const std::string& name, hsize_t chunk, bool shuffle) {
  engine::MotionData data = testing::random_motion(31, {300, 200, 141});
  for (float& q : data.frames.local_rotation) q = std::round(q * 256.0f) / 256.0f;
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  for (const char* dataset : {"/frames/local_rotation", "/frames/root_translation"}) {
    raw.dataset(dataset).chunk = chunk;
    raw.dataset(dataset).gzip = 4;
    raw.dataset(dataset).shuffle = shuffle;
  }
  const std::string path = dir.file(name);
  testing::write_raw(path, raw);
  return path;
}

// the writer with prepare() switched off: every chunk is left to libhdf5's deflate filter
class WithoutPrepare final : public engine::FrameSink {
 public:
  explicit WithoutPrepare(Hdf5Writer& writer) : writer_(writer) {}
  void write(const engine::FrameBlock& block, std::span<const engine::FrameStats> stats) override { writer_.write(block, stats); }
  void finish(const engine::RunSummary& summary) override { writer_.finish(summary); }

 private:
  Hdf5Writer& writer_;
};

void repair(const std::string& input, const std::string& output, int threads, bool prepare) {
  Hdf5Reader reader(input);
  WriteOptions options;
  options.mode = WriteMode::repaired;
  options.command = "repair";
  Hdf5Writer writer(output, reader, options);
  WithoutPrepare plain(writer);
  engine::PipelineOptions pipeline;
  pipeline.repair = true;
  pipeline.threads = threads;
  pipeline.shard_frames = 100;  // several shards, rounded up to whole input chunks
  engine::Params params;
  engine::run_pipeline(reader, prepare ? static_cast<engine::FrameSink&>(writer) : plain, params, pipeline);
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(PrecompressedChunks, ReachLibhdf5InThisExecutable) {
  // else the test below would compare two files libhdf5 deflated alone
  EXPECT_TRUE(precompression_reaches_libhdf5());
}

TEST(PrecompressedChunks, RepairedFileIsTheSameWhetherWorkersDeflatedOrNot) {
  ::setenv("SOURCE_DATE_EPOCH", "1700000000", 1);  // /provenance's time stamp, the same in both files
  TempDir dir;
  for (const bool shuffle : {true, false}) {
    for (const hsize_t chunk : {hsize_t{16}, hsize_t{7}}) {
      const std::string input = write_input(dir, "in.h5", chunk, shuffle);
      for (const int threads : {1, 3}) {
        SCOPED_TRACE(std::string(shuffle ? "shuffle + deflate" : "deflate") + ", chunks of " + std::to_string(chunk) +
                     ", " + std::to_string(threads) + " threads");
        const PrecompressionCounts before = precompression_counts();
        repair(input, dir.file("workers.h5"), threads, true);
        const PrecompressionCounts after = precompression_counts();
        repair(input, dir.file("libhdf5.h5"), threads, false);
        const PrecompressionCounts alone = precompression_counts();
        const std::string workers = bytes_of(dir.file("workers.h5")), libhdf5 = bytes_of(dir.file("libhdf5.h5"));
        ASSERT_GT(workers.size(), 10000u);
        EXPECT_TRUE(workers == libhdf5) << "the files differ";
        // 641 frames in shards of whole chunks: every whole chunk of local_rotation and root_translation
        // was found (40 of 16 frames, 91 of 7, each); the short last ones were deflated by zlib when
        // libhdf5 asked
        EXPECT_EQ(after.found - before.found, 2 * (chunk == 16 ? 40 : 91));
        EXPECT_EQ(alone.found, after.found);  // without prepare(), libhdf5 compressed everything itself
        EXPECT_GT(alone.compressed, after.compressed);
      }
    }
  }
  ::unsetenv("SOURCE_DATE_EPOCH");
}

TEST(PrecompressedChunks, ShuffleIsLibhdf5s) {
  // a shuffle-only dataset's raw chunks (H5Dread_chunk) against hdf5_shuffled of its rows, whole chunks
  // and the short last one
  TempDir dir;
  engine::MotionData data = testing::random_motion(5, {45});
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/frames/local_rotation").chunk = 16;
  raw.dataset("/frames/local_rotation").shuffle = true;
  const std::string path = dir.file("shuffled.h5");
  testing::write_raw(path, raw);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t dataset = H5Dopen2(file, "/frames/local_rotation", H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  std::vector<float> rows(45 * 24 * 4);
  ASSERT_GE(H5Dread(dataset, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows.data()), 0);
  const std::size_t chunk_bytes = 16 * 24 * 4 * sizeof(float);
  for (hsize_t k = 0; k < 3; ++k) {
    const hsize_t offset[3] = {16 * k, 0, 0};
    std::vector<unsigned char> stored(chunk_bytes);
    std::uint32_t mask = 0;
    ASSERT_GE(H5Dread_chunk(dataset, H5P_DEFAULT, offset, &mask, stored.data()), 0);
    // the chunk as libhdf5 holds it before the filters: its rows, the short last one padded with zeros
    std::vector<unsigned char> plain(chunk_bytes, 0);
    const std::size_t rows_here = std::min<std::size_t>(16, 45 - 16 * k) * 24 * 4 * sizeof(float);
    std::memcpy(plain.data(), reinterpret_cast<const unsigned char*>(rows.data()) + k * chunk_bytes, rows_here);
    EXPECT_EQ(hdf5_shuffled(plain.data(), plain.size(), sizeof(float)), stored) << "chunk " << k;
  }
  H5Dclose(dataset);
  H5Fclose(file);
}

}  // namespace
}  // namespace declash::io
