// Every abnormal end of a run, through the real binary (cli/crash_guard.hpp, io/hdf5_preflight.hpp):
// a fatal signal in declash's own code is exit 70 "internal error" naming the shard being computed;
// one while libhdf5 parses the input, or anything that goes wrong in the preflight child (a crash, a
// hang, a memory blow-up), is exit 65 naming the file; never a core dump (134, 139), always exactly one
// line on stderr, and never an output file or a temporary left behind. The faults are injected with
// DECLASH_FAULT_INJECT (cli/fault_injection.hpp); a real hostile file (heap corruption inside libhdf5)
// runs through every command that reads HDF5.

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/reliability/declash_process.hpp"

namespace declash::reliability {
namespace {

constexpr int kExitDataError = 65;
constexpr int kExitSoftware = 70;

// under the sanitizers the preflight sets no address-space limit, and ASan's allocator replaces glibc's
// (whose abort on the corrupted heap the hostile-file test expects)
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

class CrashGuard : public ::testing::Test {
 protected:
  // 6000 frames in chunks of 256: shards of 1024 frames are [0, 1024), [1024, 2048), ...
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("crash-guard");
    input_ = (dir_->path() / "input.h5").string();
    const ProcessResult r = run_declash({"generate", "-o", input_, "--frames", "6000", "--clips", "4", "--seed", "5",
                                         "--colliding", "0.3", "--chunk-frames", "256", "-q"});
    ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  }
  static void TearDownTestSuite() { delete dir_; }

  static inline ScratchDir* dir_ = nullptr;
  static inline std::string input_;
};

std::vector<std::string> repair_args(const std::string& input, const std::string& output) {
  return {"repair", input, "-o", output, "-q", "--threads", "2", "--shard-frames", "1024"};
}

std::size_t lines_in(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')); }

// what every guarded end shares: the code, one line, nothing left in the output folder
void expect_guarded_end(const ProcessResult& r, int code, const fs::path& out_dir) {
  EXPECT_TRUE(exited_with(r, {code})) << r.describe();
  // (sanitizer builds pass a failed preflight child's own report through, before the one line)
  if (!kSanitized) {
    EXPECT_EQ(lines_in(r.err), 1u) << r.err;
  }
  EXPECT_TRUE(files_starting_with(out_dir, "out.h5").empty()) << "output or temporary left behind";
}

struct SignalCase {
  const char* fault;
  const char* name;
};
const SignalCase kSignals[] = {{"segv", "SIGSEGV"}, {"bus", "SIGBUS"}, {"fpe", "SIGFPE"}, {"ill", "SIGILL"},
                               {"abort", "SIGABRT"}};

TEST_F(CrashGuard, FatalSignalInShardIsInternalErrorNamingTheShard) {
  for (const SignalCase& c : kSignals) {
    SCOPED_TRACE(c.fault);
    const ScratchDir out_dir("shard");
    // frame 3000 lies in the shard [2048, 3072)
    const ProcessResult r = run_declash(repair_args(input_, (out_dir / "out.h5").string()),
                                        with_env({std::string("DECLASH_FAULT_INJECT=") + c.fault + "-in-shard:3000"}));
    expect_guarded_end(r, kExitSoftware, out_dir.path());
    EXPECT_NE(r.err.find("internal error"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.name), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("frames [2048, 3072)"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("unfinished output was removed"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("corrupt"), std::string::npos) << "a bug in declash blamed on the input: " << r.err;
  }
}

TEST_F(CrashGuard, CheckCrashInShardIsInternalErrorNotCorruptInput) {
  const ScratchDir out_dir("check");
  const ProcessResult r = run_declash({"check", input_, "-q", "--threads", "2", "--shard-frames", "1024"},
                                      with_env({"DECLASH_FAULT_INJECT=segv-in-shard:0"}));
  expect_guarded_end(r, kExitSoftware, out_dir.path());
  EXPECT_NE(r.err.find("internal error: SIGSEGV while computing the shard of frames [0, 1024)"), std::string::npos)
      << r.err;
}

// the writer's copy of the input (the second parsing span of a repair, with the temporary created)
// and the first shard's read (the third): both are libhdf5 parsing the input, so a corrupt file
TEST_F(CrashGuard, FatalSignalWhileLibhdf5ParsesTheInputIsCorruptInput) {
  for (const char* fault : {"abort-in-hdf5:2", "segv-in-hdf5:3", "bus-in-hdf5:1"}) {
    SCOPED_TRACE(fault);
    const ScratchDir out_dir("parse");
    const ProcessResult r = run_declash(repair_args(input_, (out_dir / "out.h5").string()),
                                        with_env({std::string("DECLASH_FAULT_INJECT=") + fault}));
    expect_guarded_end(r, kExitDataError, out_dir.path());
    EXPECT_NE(r.err.find(input_ + ": corrupt: the HDF5 library failed while reading it"), std::string::npos) << r.err;
  }
}

TEST_F(CrashGuard, CrashInPreflightChildIsCorruptInputWithNothingWritten) {
  for (const SignalCase& c : kSignals) {
    SCOPED_TRACE(c.fault);
    const ScratchDir out_dir("preflight");
    const ProcessResult r = run_declash(repair_args(input_, (out_dir / "out.h5").string()),
                                        with_env({std::string("DECLASH_FAULT_INJECT=") + c.fault + "-in-preflight"}));
    expect_guarded_end(r, kExitDataError, out_dir.path());
    EXPECT_NE(r.err.find(input_ + ": corrupt: the HDF5 library failed while reading it (killed by " + c.name),
              std::string::npos)
        << r.err;
  }
}

TEST_F(CrashGuard, HangInPreflightChildIsRefusedAtTheDeadline) {
  const ScratchDir out_dir("hang");
  const ProcessResult r = run_declash({"check", input_, "-q"},
                                      [] {
                                        ProcessOptions o = with_env({"DECLASH_FAULT_INJECT=hang-in-preflight"});
                                        o.timeout_seconds = 60;
                                        return o;
                                      }());
  expect_guarded_end(r, kExitDataError, out_dir.path());
  // the 5 s of the native deadline (Hdf5PreflightLimits tests the number), times any deadline scale
  EXPECT_NE(r.err.find(input_ + ": corrupt: the HDF5 library failed while reading it (no answer after "),
            std::string::npos)
      << r.err;
}

TEST_F(CrashGuard, MemoryBlowUpInPreflightChildIsCorruptInput) {
  if (kSanitized) GTEST_SKIP() << "the preflight sets no address-space limit under the sanitizers";
  const ScratchDir out_dir("oom");
  const ProcessResult r = run_declash(repair_args(input_, (out_dir / "out.h5").string()),
                                      with_env({"DECLASH_FAULT_INJECT=oom-in-preflight"}));
  expect_guarded_end(r, kExitDataError, out_dir.path());
  EXPECT_NE(r.err.find(input_ + ": corrupt: the HDF5 library failed while reading it (it needed more than"),
            std::string::npos)
      << r.err;
}

// A hostile file from a fork-mode campaign: libhdf5 1.10.8 overflows a heap buffer in H5HG_read on a
// corrupt global heap and glibc aborts later, in H5Fclose after the reader refused the file (exit 134
// before the preflight). Every command that reads HDF5 must refuse it with 65 and write nothing.
void expect_every_command_refuses(const fs::path& file) {
  const std::string input = file.string();
  const ScratchDir out_dir("hostile");
  const std::string out = (out_dir / "out.h5").string();
  const std::vector<std::vector<std::string>> commands = {
      {"check", input, "-q"},
      {"check", input, "-q", "--frames-out", out},
      {"repair", input, "-o", out, "-q"},
      {"info", input},
      {"export", "bvh", input, "-o", (out_dir / "out.h5-bvh").string()},
      {"compare", input, input},
  };
  for (const std::vector<std::string>& args : commands) {
    SCOPED_TRACE(input + ": " + args[0] + " " + args[1]);
    const ProcessResult r = run_declash(args);
    expect_guarded_end(r, kExitDataError, out_dir.path());
    const std::string expected =
        kSanitized ? input + ":" : input + ": corrupt: the HDF5 library failed while reading it (killed by SIGABRT";
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
  }
}

// the copy kept with the fuzz regressions
TEST(CrashGuardHostileFile, HeapCorruptionInLibhdf5IsCorruptInputForEveryCommand) {
  const fs::path file = fs::path(DECLASH_SOURCE_DIR) / "tests/fuzz/regressions/hdf5/heap-corruption-abort.h5";
  ASSERT_TRUE(fs::exists(file)) << file;
  expect_every_command_refuses(file);
}

// the file as found, where the shared datasets are present
TEST(CrashGuardHostileFile, SharedHeapCorruptionFileIsCorruptInputForEveryCommand) {
  const fs::path file = fs::path(DECLASH_SHARED_DATA) / ".." / "fuzzed" / "heap-corruption-abort.h5";
  if (!fs::exists(file)) GTEST_SKIP() << file << " is absent (the shared datasets folder is not on this machine)";
  expect_every_command_refuses(file);
}

// The preflight's deadline grows with the file (5 s + 1 s per 32 MiB), so a valid file with many clips
// is never refused as a hang (perf/RESULTS.md times 100,000 clips with 10 M frames).
TEST(CrashGuardLargeFile, ValidFileWith100000ClipsOpensAndChecks) {
  const ScratchDir dir("many-clips");
  const std::string input = (dir / "clips.h5").string();
  ProcessResult r = run_declash({"generate", "-o", input, "--frames", "300000", "--clips", "100000", "-q"});
  ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  r = run_declash({"check", input, "-q", "--json", (dir / "summary.json").string()});
  ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  EXPECT_NE(read_bytes(dir / "summary.json").find("300000"), std::string::npos);
}

}  // namespace
}  // namespace declash::reliability
