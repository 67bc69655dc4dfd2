// The same bytes on every machine: a generated corpus and its `repair --method seed` hash to digests
// committed here, on x86-64 (either kernel variant) and on aarch64 (tools/aarch64_check.sh runs this
// suite under qemu-aarch64). A digest covers the values a run computes: the frames and every numeric
// /stats dataset, never provenance (commit, time stamp, file names) or the masks' name strings.
//
// Regenerating a digest: only when a change of results is intended (a new generator or method). Run
//   ctest --test-dir build/release -R Portability --output-on-failure
// paste the value the failure prints as "actual" into kCorpusDigest / kSeedRepairDigest below, and run
// `bash tools/aarch64_check.sh`, which must pass with the new value on aarch64 too.

#include <hdf5.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/reliability/hdf5_edit.hpp"
#include "tests/support/process.hpp"

namespace declash {
namespace {

using test::ProcessResult;
using test::run_process;
using reliability::H5Id;
using test::ScratchDir;

// FNV-1a, 64 bits (a fixed, platform-independent byte hash; no security needed)
class Fnv1a {
 public:
  void add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) state_ = (state_ ^ bytes[i]) * 0x100000001b3ull;
  }
  std::string hex() const {
    char text[17];
    std::snprintf(text, sizeof text, "%016" PRIx64, state_);
    return text;
  }

 private:
  std::uint64_t state_ = 0xcbf29ce484222325ull;
};

// the names of the integer and float datasets under `group`, sorted (string datasets are names, not results)
std::vector<std::string> numeric_datasets(hid_t file, const std::string& group) {
  struct Found {
    hid_t file;
    std::string prefix;
    std::vector<std::string> names;
  } found{file, group, {}};
  const auto visit = [](hid_t, const char* name, const H5O_info_t* info, void* data) -> herr_t {
    auto& f = *static_cast<Found*>(data);
    if (info->type != H5O_TYPE_DATASET) return 0;
    const std::string path = f.prefix + "/" + name;
    const H5Id dataset(H5Dopen2(f.file, path.c_str(), H5P_DEFAULT), H5Dclose, "open " + path);
    const H5Id type(H5Dget_type(dataset.get()), H5Tclose, "type " + path);
    const H5T_class_t kind = H5Tget_class(type.get());
    if (kind == H5T_INTEGER || kind == H5T_FLOAT) f.names.push_back(path);
    return 0;
  };
  const H5Id root(H5Gopen2(file, group.c_str(), H5P_DEFAULT), H5Gclose, "open " + group);
  if (H5Ovisit(root.get(), H5_INDEX_NAME, H5_ITER_INC, visit, &found) < 0)
    throw std::runtime_error("HDF5 call failed: visit " + group);
  std::sort(found.names.begin(), found.names.end());
  return found.names;
}

// digest of the named datasets of a file: for each, its name, then its elements' bytes in native
// (little-endian on both x86-64 and aarch64) order
std::string digest_of(const std::string& file_path, const std::vector<std::string>& datasets) {
  const H5Id file(H5Fopen(file_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "open " + file_path);
  Fnv1a hash;
  for (const std::string& name : datasets) {
    const H5Id dataset(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), H5Dclose, "open " + name);
    const H5Id file_type(H5Dget_type(dataset.get()), H5Tclose, "type " + name);
    const H5Id memory_type(H5Tget_native_type(file_type.get(), H5T_DIR_ASCEND), H5Tclose, "native type " + name);
    const H5Id space(H5Dget_space(dataset.get()), H5Sclose, "space " + name);
    const auto elements = static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get()));
    std::vector<unsigned char> bytes(elements * H5Tget_size(memory_type.get()));
    if (H5Dread(dataset.get(), memory_type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) < 0)
      throw std::runtime_error("HDF5 call failed: read " + name);
    hash.add(name.data(), name.size() + 1);
    hash.add(bytes.data(), bytes.size());
  }
  return hash.hex();
}

std::string frames_and_stats_digest(const std::string& file_path) {
  const H5Id file(H5Fopen(file_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "open " + file_path);
  std::vector<std::string> datasets = {"/frames/local_rotation", "/frames/root_translation"};
  const std::vector<std::string> stats = numeric_datasets(file.get(), "/stats");
  if (std::find(stats.begin(), stats.end(), "/stats/frames/status") == stats.end())
    throw std::runtime_error(file_path + ": no /stats/frames/status among the hashed datasets");
  datasets.insert(datasets.end(), stats.begin(), stats.end());
  return digest_of(file_path, datasets);
}

// The committed digests (see the top of this file to regenerate them).
constexpr const char* kCorpusDigest = "1421426b4e8b2d2f";
constexpr const char* kSeedRepairDigest = "c5efbe08bdf06eb9";

// A corpus small enough for qemu-user: 3000 smpl24 frames in 6 clips, a third pushed into collision.
class Portability : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("portability");
    const ProcessResult r = declash({"generate", "-o", input(), "--frames", "3000", "--clips", "6", "--seed", "23",
                                     "--colliding", "0.33", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static ProcessResult declash(std::vector<std::string> args) {
    args.insert(args.begin(), DECLASH_EXE);
    return run_process(args, test::with_env({"SOURCE_DATE_EPOCH=1700000000"}));
  }
  static std::string input() { return dir_->file("corpus.h5"); }
  static std::string path(const std::string& name) { return dir_->file(name); }
  static ScratchDir* dir_;
};
ScratchDir* Portability::dir_ = nullptr;

TEST_F(Portability, GeneratedCorpusHasTheCommittedDigest) {
  const std::string actual = digest_of(input(), {"/frames/local_rotation", "/frames/root_translation"});
  EXPECT_EQ(actual, kCorpusDigest) << "actual " << actual << ": the generator gives other frames on this machine";
}

TEST_F(Portability, SeedRepairHasTheCommittedDigest) {
  const ProcessResult r = declash({"repair", input(), "-o", path("seed.h5"), "--method", "seed", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string actual = frames_and_stats_digest(path("seed.h5"));
  EXPECT_EQ(actual, kSeedRepairDigest) << "actual " << actual
                                       << ": the seed repair gives other frames or statistics on this machine";
}

// the digest sees the repair's results: one step fewer changes it (so an equal digest means equal results)
TEST_F(Portability, SeedRepairDigestChangesWithTheSteps) {
  ASSERT_EQ(declash({"repair", input(), "-o", path("a.h5"), "--method", "seed", "-q"}).exit_code, 0);
  ASSERT_EQ(declash({"repair", input(), "-o", path("b.h5"), "--method", "seed", "--steps", "119", "-q"}).exit_code, 0);
  EXPECT_NE(frames_and_stats_digest(path("a.h5")), frames_and_stats_digest(path("b.h5")));
}

// and both kernel variants give it (x86-64 with AVX2; elsewhere DECLASH_ISA=avx2 falls back to baseline)
TEST_F(Portability, SeedRepairDigestIsTheSameForEveryIsa) {
  for (const char* isa : {"baseline", "avx2"}) {
    SCOPED_TRACE(isa);
    std::vector<std::string> args = {DECLASH_EXE, "repair", input(), "-o", path(std::string("isa_") + isa + ".h5"),
                                     "--method", "seed", "-q"};
    const ProcessResult r = run_process(args, test::with_env({"SOURCE_DATE_EPOCH=1700000000", std::string("DECLASH_ISA=") + isa}));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(frames_and_stats_digest(path(std::string("isa_") + isa + ".h5")), kSeedRepairDigest);
  }
}

}  // namespace
}  // namespace declash
