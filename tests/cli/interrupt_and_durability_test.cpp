// A run stopped by a real signal leaves nothing behind and says so; a finished run commits each output
// durably (temporary fsynced, renamed, folder fsynced, as seen by strace). The real binary throughout.

#include <gtest/gtest.h>

#include <cstdlib>

#include <csignal>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/process.hpp"

namespace declash {
namespace {

namespace fs = std::filesystem;
using test::files_starting_with;
using test::ProcessOptions;
using test::ProcessResult;
using test::read_bytes;
using test::run_declash;
using test::run_process;
using test::ScratchDir;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

struct Interruption {
  int signal;
  const char* name;
};

// A seed repair with many steps on a corpus half of whose frames collide runs for a long time on one
// thread; the test signals it once its progress log shows 10 % done (mid-run, the temporary well under
// way) and checks that the run ended at once, cleanly.
TEST(Interrupt, ARealSignalMidRepairRemovesTheTemporaryAndExits128PlusTheSignal) {
  ScratchDir dir("interrupt");
  const std::string input = dir.file("in.h5");
  ASSERT_EQ(run_declash({"generate", "-o", input, "--frames", "40000", "--clips", "8", "--seed", "2", "--colliding",
                         "0.5", "-q"}).exit_code, 0);
  for (const Interruption& sent : {Interruption{SIGINT, "SIGINT"}, Interruption{SIGTERM, "SIGTERM"},
                                   Interruption{SIGHUP, "SIGHUP"}}) {
    SCOPED_TRACE(sent.name);
    const std::string output = dir.file("out.h5");
    // fresh log names per run: the last run's lines must not be mistaken for this one's progress
    const fs::path out_log = dir / (std::string("stdout.") + sent.name), err_log = dir / (std::string("stderr.") + sent.name);
    const ProcessOptions options = test::timeout_after(600.0);
    const pid_t pid = test::spawn_declash({"repair", input, "-o", output, "--json", dir.file("out.json"), "--method",
                                           "seed", "--steps", "3000", "--threads", "1", "--shard-frames", "1024"},
                                          options, out_log, err_log);
    // wait for the progress line at 10 % (or for the child to end, which fails the test below)
    bool mid_run = false;
    for (int i = 0; i < 60000 && !mid_run; ++i) {
      if (::waitpid(pid, nullptr, WNOHANG) != 0) break;
      mid_run = contains(read_bytes(err_log), " 10% (");
      if (!mid_run) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ASSERT_TRUE(mid_run) << read_bytes(err_log);
    ASSERT_FALSE(files_starting_with(dir.path(), "out.h5.tmp-").empty())
        << "the temporary exists mid-run; stderr:\n" << read_bytes(err_log);
    ASSERT_EQ(::kill(pid, sent.signal), 0);
    ProcessResult r;
    test::wait_child(pid, 60.0, r);
    r.err = read_bytes(err_log);
    EXPECT_EQ(r.term_signal, 0) << "the handler exits; the signal does not kill the process";
    EXPECT_EQ(r.exit_code, 128 + sent.signal) << r.describe();
    EXPECT_TRUE(contains(r.err, std::string("declash: interrupted by ") + sent.name + ": nothing was written\n")) << r.err;
    EXPECT_FALSE(contains(r.err, "100%")) << "the signal came mid-run";
    EXPECT_TRUE(files_starting_with(dir.path(), "out.").empty()) << "no output, no JSON, no *.tmp-* file";
  }
}

// strace (Debian: strace) shows the system calls in order; -y prints the path behind each descriptor.
bool strace_works() { return run_process({"/usr/bin/strace", "-o", "/dev/null", "/bin/true"}).exit_code == 0; }

// index of the first line at or after `from` containing every part, or npos
std::size_t find_line(const std::vector<std::string>& lines, std::size_t from, const std::vector<std::string>& parts) {
  for (std::size_t i = from; i < lines.size(); ++i) {
    bool all = true;
    for (const std::string& p : parts) all = all && contains(lines[i], p);
    if (all) return i;
  }
  return std::string::npos;
}

// For each output: fsync of its temporary, then the rename onto the final name, then fsync of the folder.
// The JSON goes through a symlink into another folder: its temporary, rename and folder fsync are there.
TEST(DurableOutput, EachOutputIsFsyncedRenamedAndItsFolderFsynced) {
  if (!strace_works()) GTEST_SKIP() << "strace is not installed or cannot trace here (Debian: strace)";
  ScratchDir dir("durable"), elsewhere("durable-target");
  const std::string input = dir.file("in.h5");
  ASSERT_EQ(run_declash({"generate", "-o", input, "--frames", "500", "--clips", "2", "-q"}).exit_code, 0);
  fs::create_symlink(elsewhere / "summary.json", dir / "summary.json");
  const std::string trace = dir.file("trace.txt");
  // LeakSanitizer cannot run under ptrace: in a sanitizer build the traced child runs without it
  const char* asan = std::getenv("ASAN_OPTIONS");
  const std::string no_leak_check = "ASAN_OPTIONS=" + std::string(asan != nullptr ? std::string(asan) + ":" : "") + "detect_leaks=0";
  const ProcessResult r =
      run_process({"/usr/bin/strace", "-f", "-y", "-qq", "-e", "trace=fsync,fdatasync,rename,renameat,renameat2", "-o",
                   trace, DECLASH_EXE, "repair", input, "-o", dir.file("out.h5"), "--json", dir.file("summary.json"), "-q"},
                  test::with_env({no_leak_check}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  std::vector<std::string> lines;
  std::istringstream text(read_bytes(trace));
  for (std::string line; std::getline(text, line);) lines.push_back(line);

  const std::string folder = fs::canonical(dir.path()).string();
  const std::string other = fs::canonical(elsewhere.path()).string();
  for (const auto& [target, where] : {std::pair{dir.file("out.h5"), folder},
                                      std::pair{(elsewhere / "summary.json").string(), other}}) {
    SCOPED_TRACE(target);
    const std::string name = fs::path(target).filename().string();
    const std::size_t synced = find_line(lines, 0, {"fsync(", "<" + where + "/" + name + ".tmp-"});
    ASSERT_NE(synced, std::string::npos) << read_bytes(trace);
    const std::size_t renamed = find_line(lines, synced, {"rename", name + ".tmp-", "\"" + target + "\""});
    ASSERT_NE(renamed, std::string::npos) << read_bytes(trace);
    const std::size_t folder_synced = find_line(lines, renamed, {"fsync(", "<" + where + ">"});
    EXPECT_NE(folder_synced, std::string::npos) << read_bytes(trace);
  }
  EXPECT_TRUE(fs::is_symlink(dir / "summary.json"));
  EXPECT_TRUE(contains(read_bytes(elsewhere / "summary.json"), "\"frames\": 500"));
}

}  // namespace
}  // namespace declash
