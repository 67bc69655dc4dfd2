// Replays every input kept in tests/fuzz/regressions/ (and the committed BVH seed corpus), in an
// ordinary test, in every build of the suite (the sanitizer ones too), not only when someone fuzzes:
//   - BVH inputs through the fuzz target's own body (tests/fuzz/fuzz_bodies.hpp): they must parse or
//     be refused with io::Error;
//   - HDF5 inputs (hdf5/ and hdf5-hangs/, on which libhdf5 1.10.8 itself crashes, aborts or spins)
//     through the real binary, as tools/fuzz.sh replays a campaign's findings: `declash check` and
//     `declash repair` must exit 65 (or 0 for a valid file) within a deadline, with nothing written on
//     65; and in this process through the preflight (io/hdf5_preflight.hpp), as a library embedding
//     declash calls it: a hostile file throws io::Error and this test process lives on.

#include <gtest/gtest.h>

#include <algorithm>

#include "io/error.hpp"
#include "io/hdf5_preflight.hpp"
#include "tests/fuzz/fuzz_bodies.hpp"
#include "tests/reliability/declash_process.hpp"

namespace declash::reliability {
namespace {

const fs::path kFuzzDir = fs::path(DECLASH_SOURCE_DIR) / "tests" / "fuzz";

std::vector<fs::path> files_in(const fs::path& folder) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.is_regular_file() && entry.path().extension() != ".md") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<fs::path> hdf5_regressions() {
  std::vector<fs::path> files = files_in(kFuzzDir / "regressions" / "hdf5");
  const std::vector<fs::path> hangs = files_in(kFuzzDir / "regressions" / "hdf5-hangs");
  files.insert(files.end(), hangs.begin(), hangs.end());
  return files;
}

// a hang costs the preflight's deadline (5 s for these small files); the rest is margin for loaded
// machines and sanitizer builds
constexpr double kReplayDeadlineSeconds = 60;

TEST(FuzzRegressions, BvhRegressionsParseOrAreRefused) {
  for (const fs::path& file : files_in(kFuzzDir / "regressions" / "bvh")) {
    SCOPED_TRACE(file.string());
    (void)fuzz::run_bvh_input(read_bytes(file));  // crashes (abort) if the contract breaks
  }
}

TEST(FuzzRegressions, Hdf5RegressionsAreKept) {
  // the two hang inputs and the heap corruption at least; an empty folder would pass everything below
  EXPECT_GE(hdf5_regressions().size(), 3u);
}

TEST(FuzzRegressions, CheckRefusesEveryHdf5RegressionWith65WithinDeadline) {
  for (const fs::path& file : hdf5_regressions()) {
    SCOPED_TRACE(file.string());
    const ProcessResult r = run_declash({"check", file.string(), "-q"}, timeout_after(kReplayDeadlineSeconds));
    EXPECT_TRUE(exited_with(r, {0, 65})) << r.describe();
    if (r.exit_code == 65) {
      EXPECT_NE(r.err.find(file.string()), std::string::npos) << r.err;
    }
  }
}

TEST(FuzzRegressions, RepairRefusesEveryHdf5RegressionWith65AndWritesNothing) {
  for (const fs::path& file : hdf5_regressions()) {
    SCOPED_TRACE(file.string());
    const ScratchDir out_dir("fuzz-repair");
    const ProcessResult r = run_declash({"repair", file.string(), "-o", (out_dir / "out.h5").string(), "-q"},
                                        timeout_after(kReplayDeadlineSeconds));
    EXPECT_TRUE(exited_with(r, {0, 65})) << r.describe();
    if (r.exit_code == 65) {
      EXPECT_TRUE(files_starting_with(out_dir.path(), "out.h5").empty());
    }
  }
}

// The embedding contract: the preflight in this process turns each hostile file into io::Error, and
// what it lets through is safe to open here (the fuzz target's body then opens and reads it).
TEST(FuzzRegressions, PreflightInThisProcessRaisesForEveryHdf5Regression) {
  for (const fs::path& file : hdf5_regressions()) {
    SCOPED_TRACE(file.string());
    io::PreflightLimits limits;
    limits.deadline_seconds = 3;  // the hang inputs: keep the suite quick
    try {
      io::preflight_hdf5_input(file.string(), io::PreflightScope::reader_and_copies, limits);
    } catch (const io::Error& e) {
      EXPECT_EQ(e.kind(), io::ErrorKind::bad_data);
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
      continue;
    }
    const std::string bytes = read_bytes(file);
    (void)fuzz::run_hdf5_input(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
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

// The HDF5 target accepts what `declash generate` writes (the seeds tools/fuzz.sh makes) and refuses
// every truncation of it.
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
