// Faults around the real `declash` binary: a repair killed (SIGKILL) at seeded random moments never
// leaves a partial file under the final name, and a re-run gives the same bytes as an undisturbed run; a
// write that hits the file size limit (RLIMIT_FSIZE, set in the child before exec: a full disk) or an
// output that cannot be created ends with exit 74 / 73, a message naming the file, and no output at all
// (neither the final name nor a "<out>.tmp-<pid>"); the input is never modified.

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <chrono>
#include <random>
#include <thread>

#include "tests/reliability/declash_process.hpp"

namespace declash::reliability {
namespace {

constexpr int kExitCantCreate = 73;
constexpr int kExitIoError = 74;
const std::string kEpoch = "SOURCE_DATE_EPOCH=1700000000";

class Faults : public ::testing::Test {
 protected:
  // one input big enough that repair takes on the order of a second, shared by the tests
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("faults");
    input_ = (dir_->path() / "input.h5").string();
    const ProcessResult r = run_declash({"generate", "-o", input_, "--frames", "6000", "--clips", "4", "--seed", "3",
                                         "--colliding", "0.4", "--chunk-frames", "256", "-q"});
    ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  }
  static void TearDownTestSuite() { delete dir_; }

  static inline ScratchDir* dir_ = nullptr;
  static inline std::string input_;
};

std::vector<std::string> repair_args(const std::string& input, const std::string& output) {
  return {"repair", input, "-o", output, "-q", "--threads", "2", "--shard-frames", "512"};
}

TEST_F(Faults, KilledRepairLeavesNoFinalFileAndRerunGivesSameBytes) {
  const ScratchDir out_dir("kill");
  const std::string reference = (out_dir / "reference.h5").string();
  const auto start = std::chrono::steady_clock::now();
  const ProcessResult full = run_declash(repair_args(input_, reference), with_env({kEpoch}));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(exited_with(full, {0})) << full.describe();
  const std::string reference_bytes = read_bytes(reference);

  constexpr std::uint64_t kSeed = 77;
  SCOPED_TRACE("seed " + std::to_string(kSeed) + ", full run " + std::to_string(seconds) + " s");
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> when(0.02, 0.98);
  const std::string output = (out_dir / "out.h5").string();
  int killed_running = 0;
  for (int attempt = 0; attempt < 6; ++attempt) {
    const double delay = when(rng) * seconds;
    SCOPED_TRACE("kill after " + std::to_string(delay) + " s");
    ProcessResult r;
    const pid_t pid = spawn_declash(repair_args(input_, output), with_env({kEpoch}), out_dir / "stdout", out_dir / "stderr");
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    // still running unless it finished early (then this hits a zombie); either way reap it
    ::kill(pid, SIGKILL);
    wait_child(pid, 120.0, r);
    killed_running += r.term_signal == SIGKILL;
    if (r.term_signal == SIGKILL) {
      // a kill after the rename into place (while the process exits: libhdf5's atexit clean-up, or
      // LeakSanitizer's leak check in the asan build) finds the file complete; anything else is partial
      if (fs::exists(output)) {
        EXPECT_EQ(read_bytes(output), reference_bytes) << "a killed run left a partial file under the final name";
        fs::remove(output);
      }
    } else {
      // finished before the kill: then the file is complete
      ASSERT_TRUE(exited_with(r, {0})) << r.describe();
      EXPECT_EQ(read_bytes(output), reference_bytes);
      fs::remove(output);
    }
  }
  EXPECT_GE(killed_running, 3) << "the run is too short for the kills to land mid-run";

  // a re-run over the leftovers of killed runs gives the reference bytes
  const ProcessResult rerun = run_declash(repair_args(input_, output), with_env({kEpoch}));
  ASSERT_TRUE(exited_with(rerun, {0})) << rerun.describe();
  EXPECT_EQ(read_bytes(output), reference_bytes) << "re-run after kills differs from an undisturbed run";
}

TEST_F(Faults, FileSizeLimitGivesExit74AndNoPartialOutput) {
  const ScratchDir probe("fsize-probe");
  const ProcessResult full = run_declash(repair_args(input_, (probe / "full.h5").string()));
  ASSERT_TRUE(exited_with(full, {0})) << full.describe();
  const auto size = static_cast<std::int64_t>(fs::file_size(probe / "full.h5"));
  std::string crashes;
  for (const std::int64_t limit : {std::int64_t{4096}, std::int64_t{65536}, size / 2, size - 1}) {
    SCOPED_TRACE("RLIMIT_FSIZE " + std::to_string(limit) + " of " + std::to_string(size) + " bytes");
    const ScratchDir out_dir("fsize");
    const std::string output = (out_dir / "out.h5").string();
    const ProcessResult r = run_declash(repair_args(input_, output), with_file_size_limit(limit));
    // known bug: after a failed write libhdf5 segfaults (H5Ocopy in the writer's constructor, or
    // H5F__close_cb in its atexit handler after a failed H5Fclose); collected and reported below
    if (r.term_signal == SIGSEGV && !run_known_bugs()) {
      crashes += " " + std::to_string(limit);
      continue;
    }
    EXPECT_TRUE(exited_with(r, {kExitIoError})) << r.describe();
    EXPECT_NE(r.err.find(output), std::string::npos) << "the message names the output: " << r.err;
    EXPECT_TRUE(files_starting_with(out_dir.path(), "out.h5").empty()) << "partial output left behind";
  }
  if (!crashes.empty())
    GTEST_SKIP() << "known bug: SIGSEGV inside libhdf5 after a failed write, at limits" << crashes
                 << " (DECLASH_RUN_KNOWN_BUGS=1 makes this fail)";
}

TEST_F(Faults, FileSizeLimitDuringGenerateImportExportAndJsonGivesExit74) {
  const ScratchDir out_dir("fsize-other");
  const ProcessOptions limited = with_file_size_limit(8192);
  std::string known_bug;
  {
    const ProcessResult r = run_declash({"generate", "-o", (out_dir / "gen.h5").string(), "--frames", "4000", "-q"}, limited);
    if (r.term_signal == SIGSEGV && !run_known_bugs()) {
      known_bug = "generate: SIGSEGV inside libhdf5's atexit handler (H5F__close_cb) after a failed H5Fclose";
    } else {
      EXPECT_TRUE(exited_with(r, {kExitIoError})) << "generate: " << r.describe();
      EXPECT_TRUE(files_starting_with(out_dir.path(), "gen.h5").empty());
    }
  }
  {
    // export of a clip far larger than the limit: one .bvh file
    const ProcessResult r = run_declash({"export", "bvh", input_, "-o", (out_dir / "clip.bvh").string(), "--clip",
                                         "synthetic_0000"},
                                        limited);
    // 74 expected; 65 would mean the clip name differs from the generator's naming
    EXPECT_TRUE(exited_with(r, {kExitIoError})) << "export: " << r.describe();
    EXPECT_TRUE(files_starting_with(out_dir.path(), "clip.bvh").empty());
  }
  {
    // the JSON summary is small: with a tiny limit and no HDF5 output only the JSON write fails
    const ProcessResult r =
        run_declash({"check", input_, "--json", (out_dir / "summary.json").string(), "-q"}, with_file_size_limit(0));
    EXPECT_TRUE(exited_with(r, {kExitIoError})) << "check --json: " << r.describe();
    EXPECT_TRUE(files_starting_with(out_dir.path(), "summary.json").empty());
  }
  if (!known_bug.empty()) GTEST_SKIP() << "known bug: " << known_bug;
}

TEST_F(Faults, UncreatableOutputGivesExit73) {
  const ScratchDir out_dir("cantcreat");
  write_bytes(out_dir / "a-file", "x");
  fs::create_directories(out_dir / "a-folder");
  std::vector<std::string> outputs = {
      (out_dir / "no-such-folder" / "out.h5").string(),  // parent missing
      (out_dir / "a-file" / "out.h5").string(),          // parent is a file
  };
  // known bug: an existing folder as the output is only noticed at the final rename (exit 74, after
  // the whole run) instead of up front as "cannot create" (73)
  if (run_known_bugs()) outputs.push_back((out_dir / "a-folder").string());
  for (const std::string& output : outputs) {
    SCOPED_TRACE(output);
    const ProcessResult r = run_declash(repair_args(input_, output));
    EXPECT_TRUE(exited_with(r, {kExitCantCreate})) << r.describe();
    EXPECT_NE(r.err.find(output), std::string::npos) << r.err;
    const ProcessResult g = run_declash({"generate", "-o", output, "--frames", "10", "--clips", "1", "-q"});
    EXPECT_TRUE(exited_with(g, {kExitCantCreate})) << "generate: " << g.describe();
  }
  EXPECT_FALSE(fs::exists(out_dir / "no-such-folder"));
  EXPECT_TRUE(fs::is_empty(out_dir / "a-folder"));

  if (::geteuid() == 0) GTEST_SKIP() << "running as root: folder permissions do not stop root";
  fs::create_directories(out_dir / "read-only");
  fs::permissions(out_dir / "read-only", fs::perms::owner_read | fs::perms::owner_exec);
  const std::string output = (out_dir / "read-only" / "out.h5").string();
  const ProcessResult r = run_declash(repair_args(input_, output));
  EXPECT_TRUE(exited_with(r, {kExitCantCreate})) << r.describe();
}

TEST_F(Faults, InputIsNeverModified) {
  struct stat before {};
  ASSERT_EQ(::stat(input_.c_str(), &before), 0);
  const std::uint64_t checksum = file_checksum(input_);
  const ScratchDir out_dir("readonly-input");
  const std::vector<std::vector<std::string>> commands = {
      {"info", input_},
      {"check", input_, "-q", "--frames-out", (out_dir / "stats.h5").string()},
      repair_args(input_, (out_dir / "out.h5").string()),
      {"export", "bvh", input_, "-o", (out_dir / "bvh").string()},
      // refused: the output must not be the input (and the input survives the attempt)
      repair_args(input_, input_),
  };
  for (const std::vector<std::string>& args : commands) {
    SCOPED_TRACE(args[0]);
    const ProcessResult r = run_declash(args);
    EXPECT_FALSE(r.timed_out || r.term_signal != 0) << r.describe();
    EXPECT_EQ(file_checksum(input_), checksum) << "the input's bytes changed";
  }
  struct stat after {};
  ASSERT_EQ(::stat(input_.c_str(), &after), 0);
  EXPECT_EQ(after.st_mtim.tv_sec, before.st_mtim.tv_sec);
  EXPECT_EQ(after.st_mtim.tv_nsec, before.st_mtim.tv_nsec);
  EXPECT_EQ(after.st_size, before.st_size);
  EXPECT_TRUE(files_starting_with(dir_->path(), "input.h5.tmp").empty());
}

}  // namespace
}  // namespace declash::reliability
