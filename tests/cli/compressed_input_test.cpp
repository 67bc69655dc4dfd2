// End-to-end: a gzip (shuffle + deflate) file is inflated on the pipeline's workers (io/deflate_chunks)
// and checks exactly as the same motion stored uncompressed, on any thread count; a corrupt chunk stops
// check and repair with exit 65 naming the dataset and the chunk, and repair leaves no output.

#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>

#include "tests/support/declash_run.hpp"

namespace declash {
namespace {

using test::json_field;
using test::ProcessResult;
using test::ScratchDir;

ProcessResult declash(std::vector<std::string> args) { return test::run_declash_binary(std::move(args)); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// the text of a JSON field's value, up to the end of its line
std::string json_text(const std::string& text, const std::string& key) {
  const std::size_t at = text.find("\"" + key + "\":");
  EXPECT_NE(at, std::string::npos) << key;
  if (at == std::string::npos) return "";
  return text.substr(at, text.find('\n', at) - at);
}

class CompressedInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("cli-gzip");
    for (const char* compression : {"gzip", "none"}) {
      const ProcessResult r = declash({"generate", "-o", file(std::string(compression) + ".h5"), "--frames", "3000",
                                       "--chunk-frames", "256", "--seed", "4", "--colliding", "0.2", "--compression",
                                       compression, "-q"});
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static ScratchDir* dir_;
};
ScratchDir* CompressedInput::dir_ = nullptr;

TEST_F(CompressedInput, GzipChecksAsTheSameMotionUncompressedOnAnyThreadCount) {
  const ProcessResult plain = declash({"check", file("none.h5"), "--json", file("none.json"), "-q", "--threads", "1"});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const std::string want = read_text(file("none.json"));
  ASSERT_GT(json_field(want, "colliding_frames_before"), 0);
  for (const char* threads : {"1", "2", "3"}) {
    SCOPED_TRACE(std::string("threads ") + threads);
    const ProcessResult r = declash({"check", file("gzip.h5"), "--json", file("gzip.json"), "-q", "--threads", threads,
                                     "--force"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const std::string got = read_text(file("gzip.json"));
    for (const char* key : {"input_checksum", "colliding_frames_before", "energy_before", "max_penetration_before",
                            "broadphase_tested_pair_frames", "worst_pairs"})
      EXPECT_EQ(json_text(got, key), json_text(want, key));
  }
}

TEST_F(CompressedInput, CorruptChunkExits65NamingTheDatasetAndTheChunk) {
  const std::string path = file("corrupt.h5");
  std::filesystem::copy_file(file("gzip.h5"), path, std::filesystem::copy_options::overwrite_existing);
  // flip 8 bytes in the middle of chunk 5 (frames [1280, 1536)) of /frames/local_rotation
  haddr_t address = 0;
  hsize_t size = 0;
  {
    const hid_t h5 = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t dataset = H5Dopen2(h5, "/frames/local_rotation", H5P_DEFAULT);
    const hsize_t offset[3] = {1280, 0, 0};
    unsigned mask = 1;
    ASSERT_GE(H5Dget_chunk_info_by_coord(dataset, offset, &mask, &address, &size), 0);
    ASSERT_EQ(mask, 0u);
    H5Dclose(dataset);
    H5Fclose(h5);
  }
  {
    std::fstream out(path, std::ios::in | std::ios::out | std::ios::binary);
    char bytes[8];
    out.seekg(static_cast<std::streamoff>(address + size / 2));
    out.read(bytes, sizeof bytes);
    for (char& b : bytes) b = static_cast<char>(~b);
    out.seekp(static_cast<std::streamoff>(address + size / 2));
    out.write(bytes, sizeof bytes);
    ASSERT_TRUE(out.good());
  }
  for (const char* threads : {"1", "2"}) {
    const ProcessResult check = declash({"check", path, "-q", "--threads", threads});
    EXPECT_EQ(check.exit_code, 65) << check.err;
    EXPECT_NE(check.err.find("corrupt.h5:/frames/local_rotation: chunk 5 (frames [1280, 1536)"), std::string::npos)
        << check.err;
  }
  const ProcessResult repair = declash({"repair", path, "-o", file("corrupt_repaired.h5"), "-q"});
  EXPECT_EQ(repair.exit_code, 65) << repair.err;
  EXPECT_NE(repair.err.find("/frames/local_rotation: chunk 5"), std::string::npos) << repair.err;
  EXPECT_FALSE(std::filesystem::exists(file("corrupt_repaired.h5")));
}

}  // namespace
}  // namespace declash
