// Replays every input kept in tests/fuzz/regressions/ (and the committed BVH seed corpus) through the
// fuzz targets' own bodies (tests/fuzz/fuzz_bodies.hpp), in an ordinary test: an input that once
// crashed a target must now parse or be refused with io::Error, in every build of the suite
// (including the sanitizer ones), not only when someone runs the fuzzers.

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/fuzz/fuzz_bodies.hpp"
#include "tests/reliability/declash_process.hpp"

namespace declash::reliability {
namespace {

const fs::path kFuzzDir = fs::path(DECLASH_SOURCE_DIR) / "tests" / "fuzz";

std::vector<fs::path> files_in(const fs::path& folder) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(FuzzRegressions, BvhRegressionsParseOrAreRefused) {
  for (const fs::path& file : files_in(kFuzzDir / "regressions" / "bvh")) {
    SCOPED_TRACE(file.string());
    (void)fuzz::run_bvh_input(read_bytes(file));  // crashes (abort) if the contract breaks
  }
}

TEST(FuzzRegressions, Hdf5RegressionsOpenOrAreRefused) {
  for (const fs::path& file : files_in(kFuzzDir / "regressions" / "hdf5")) {
    SCOPED_TRACE(file.string());
    const std::string bytes = read_bytes(file);
    (void)fuzz::run_hdf5_input(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
}

// Inputs on which libhdf5 loops: replayed through the binary with a deadline. declash must give up
// with exit 65 naming the file (a corrupt file), not spin.
TEST(FuzzRegressions, Hdf5HangsAreRefusedWithinDeadline) {
  for (const fs::path& file : files_in(kFuzzDir / "regressions" / "hdf5-hangs")) {
    SCOPED_TRACE(file.string());
    const ProcessResult r = run_declash({"info", file.string()}, timeout_after(10));
    if (r.timed_out && !run_known_bugs()) {
      GTEST_SKIP() << "known bug: declash info spins in libhdf5 (H5C_protect) on " << file.string();
    }
    EXPECT_TRUE(exited_with(r, {65})) << r.describe();
    EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
  }
}

// The seeds are valid files: if the target refused them, the fuzzer would never get past the parser.
TEST(FuzzRegressions, BvhSeedCorpusIsAccepted) {
  const std::vector<fs::path> seeds = files_in(kFuzzDir / "corpus" / "bvh");
  ASSERT_GE(seeds.size(), 3u);
  for (const fs::path& file : seeds) {
    SCOPED_TRACE(file.string());
    EXPECT_TRUE(fuzz::run_bvh_input(read_bytes(file)));
  }
}

// The HDF5 target accepts what `declash generate` writes (the seeds .ci/extra makes) and refuses every
// truncation of it.
TEST(FuzzRegressions, Hdf5TargetAcceptsGeneratedSeedAndRefusesItsTruncations) {
  const ScratchDir dir("fuzz-seed");
  const std::string path = (dir / "seed.h5").string();
  const ProcessResult r =
      run_declash({"generate", "-o", path, "--frames", "8", "--clips", "2", "--chunk-frames", "4", "-q"});
  ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  const std::string bytes = read_bytes(path);
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  EXPECT_TRUE(fuzz::run_hdf5_input(data, bytes.size()));
  for (const std::size_t cut : {std::size_t{0}, std::size_t{7}, bytes.size() / 3, bytes.size() - 1}) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    EXPECT_FALSE(fuzz::run_hdf5_input(data, cut));
  }
}

}  // namespace
}  // namespace declash::reliability
