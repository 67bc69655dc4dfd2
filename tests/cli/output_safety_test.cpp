// No output flag destroys data: outputs checked against inputs and each other (through symlinks and hard
// links), existing outputs kept unless --force, symlinked outputs written through, `--json -`, stale
// temporaries of dead runs removed. The real binary on generated files.

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/process.hpp"

namespace declash {
namespace {

namespace fs = std::filesystem;
using test::file_checksum;
using test::files_starting_with;
using test::ProcessResult;
using test::read_bytes;
using test::run_declash;
using test::ScratchDir;
using test::write_bytes;

// a fixed provenance time stamp, for the runs whose bytes are compared
const test::ProcessOptions kFixedEpoch = test::with_env({"SOURCE_DATE_EPOCH=1700000000"});

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A small corpus, one clip exported as BVH, and a repair of the corpus made once for comparison.
class OutputSafety : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("safety");
    ASSERT_EQ(run_declash({"generate", "-o", file("in.h5"), "--frames", "600", "--clips", "2", "--seed", "3", "--colliding",
                       "0.3", "-q"}).exit_code, 0);
    ASSERT_EQ(run_declash({"repair", file("in.h5"), "-o", file("reference.h5"), "-q"}, kFixedEpoch).exit_code, 0);
    ASSERT_EQ(run_declash({"export", "bvh", file("in.h5"), "-o", file("clip.bvh"), "--clip", "synthetic_0000", "-q"})
                  .exit_code, 0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static std::string input() { return file("in.h5"); }

  // a scratch folder of the test's own for outputs
  ScratchDir out_{"safety-out"};
  std::string out(const std::string& name) const { return out_.file(name); }
  static ScratchDir* dir_;
};
ScratchDir* OutputSafety::dir_ = nullptr;

// The usage error names the output flag and path and the input it would have destroyed; nothing changes.
void expect_refused(const std::vector<std::string>& args, const std::string& message, const std::string& kept) {
  SCOPED_TRACE(args[0] + " ... " + message);
  const std::uint64_t before = file_checksum(kept);
  const ProcessResult r = run_declash(args);
  EXPECT_EQ(r.exit_code, 64) << r.describe();
  EXPECT_TRUE(contains(r.err, message)) << r.err;
  EXPECT_EQ(file_checksum(kept), before) << kept << " was changed";
}

TEST_F(OutputSafety, JsonOverTheInputIsRefusedForEveryCommandAndTheInputKept) {
  const std::string is_input = "--json " + input() + ": is the input file (the positional argument)";
  expect_refused({"repair", input(), "-o", out("r.h5"), "--json", input()}, is_input, input());
  expect_refused({"check", input(), "--json", input()}, is_input, input());
  expect_refused({"compare", input(), file("reference.h5"), "--json", input()},
                 "--json " + input() + ": is the original file (the first argument)", input());
  expect_refused({"compare", input(), file("reference.h5"), "--json", file("reference.h5")},
                 "is the repaired file (the second argument)", file("reference.h5"));
  // --force never allows it
  expect_refused({"repair", input(), "-o", out("r.h5"), "--json", input(), "--force"}, is_input, input());
  EXPECT_FALSE(fs::exists(out("r.h5")));
}

TEST_F(OutputSafety, TwoOutputsNamingOneFileAreRefused) {
  // the same file by two spellings, before either exists
  const ProcessResult r = run_declash({"repair", input(), "-o", out("r.h5"), "--json", out_.path().string() + "/./r.h5"});
  EXPECT_EQ(r.exit_code, 64) << r.describe();
  EXPECT_TRUE(contains(r.err, ": is the same file as -o " + out("r.h5"))) << r.err;
  EXPECT_TRUE(files_starting_with(out_.path(), "r.h5").empty());
  const ProcessResult c = run_declash({"check", input(), "--frames-out", out("s.h5"), "--json", out("s.h5")});
  EXPECT_EQ(c.exit_code, 64) << c.describe();
  EXPECT_TRUE(contains(c.err, "--json " + out("s.h5") + ": is the same file as --frames-out")) << c.err;
}

TEST_F(OutputSafety, FramesOutOrOutputOverTheInputIsRefused) {
  expect_refused({"check", input(), "--frames-out", input()}, "--frames-out " + input() + ": is the input file", input());
  expect_refused({"repair", input(), "-o", input(), "--force"}, "-o " + input() + ": is the input file", input());
  expect_refused({"import", "bvh", file("clip.bvh"), "-o", file("clip.bvh"), "--force"},
                 "-o " + file("clip.bvh") + ": is an input", file("clip.bvh"));
}

TEST_F(OutputSafety, AnOutputThatIsASymlinkOrHardLinkToTheInputIsRefused) {
  fs::create_symlink(input(), out("soft.h5"));
  fs::create_hard_link(input(), out("hard.h5"));
  // a relative chain of two links
  fs::create_symlink("soft.h5", out("soft2.h5"));
  for (const std::string link : {"soft.h5", "hard.h5", "soft2.h5"}) {
    expect_refused({"repair", input(), "-o", out(link), "--force"}, "-o " + out(link) + ": is the input file", input());
    expect_refused({"check", input(), "--json", out(link), "--force"}, "--json " + out(link) + ": is the input file",
                   input());
    expect_refused({"repair", input(), "-o", out("r.h5"), "--json", out(link), "--force"}, ": is the input file",
                   input());
  }
  EXPECT_TRUE(fs::is_symlink(out("soft.h5")));
}

TEST_F(OutputSafety, ExportIntoAFolderWhoseClipFileLinksToTheInputIsRefused) {
  fs::create_directory(out("bvh"));
  fs::create_symlink(input(), out("bvh/synthetic_0001.bvh"));
  expect_refused({"export", "bvh", input(), "-o", out("bvh"), "--force"},
                 "-o " + out("bvh/synthetic_0001.bvh") + ": is the input file", input());
  // refused before the first clip was written
  EXPECT_FALSE(fs::exists(out("bvh/synthetic_0000.bvh")));
}

// Every command that writes refuses an existing output (exit 73, naming --force) and keeps it;
// with --force it replaces it.
TEST_F(OutputSafety, ExistingOutputsAreKeptUnlessForced) {
  struct Case {
    std::vector<std::string> args;
    std::string output;
    std::string flag;
  };
  const std::vector<Case> cases = {
      {{"repair", input(), "-o", out("x.h5"), "-q"}, out("x.h5"), "-o"},
      {{"repair", input(), "-o", out("y.h5"), "--json", out("x.json"), "-q"}, out("x.json"), "--json"},
      {{"check", input(), "--json", out("x.json"), "-q"}, out("x.json"), "--json"},
      {{"check", input(), "--frames-out", out("x.h5"), "-q"}, out("x.h5"), "--frames-out"},
      {{"compare", input(), file("reference.h5"), "--json", out("x.json"), "-q"}, out("x.json"), "--json"},
      {{"generate", "-o", out("x.h5"), "--frames", "100", "--clips", "1", "-q"}, out("x.h5"), "-o"},
      {{"import", "bvh", file("clip.bvh"), "-o", out("x.h5"), "-q"}, out("x.h5"), "-o"},
      {{"export", "bvh", input(), "-o", out("x.bvh"), "--clip", "synthetic_0001", "-q"}, out("x.bvh"), "-o"},
      {{"export", "bvh", input(), "-o", out_.path().string(), "-q"}, out("synthetic_0000.bvh"), "-o"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args[0] + " " + c.flag + " " + c.output);
    write_bytes(c.output, "keep me");
    const ProcessResult r = run_declash(c.args);
    EXPECT_EQ(r.exit_code, 73) << r.describe();
    EXPECT_TRUE(contains(r.err, c.flag + " " + c.output + ": the file exists; give --force to replace it")) << r.err;
    EXPECT_EQ(read_bytes(c.output), "keep me");
    std::vector<std::string> forced = c.args;
    forced.emplace_back("--force");
    const ProcessResult f = run_declash(forced);
    EXPECT_EQ(f.exit_code, 0) << f.describe();
    EXPECT_NE(read_bytes(c.output), "keep me");
    EXPECT_TRUE(files_starting_with(out_.path(), fs::path(c.output).filename().string() + ".tmp-").empty());
    fs::remove(c.output);
  }
}

// The link stays a link; its target (in another folder) gets the new content, atomically beside it.
TEST_F(OutputSafety, SymlinkedOutputsAreWrittenThroughAndTheLinkStays) {
  ScratchDir targets("safety-targets");
  write_bytes(targets / "existing.h5", "old");
  fs::create_symlink(targets / "existing.h5", out("existing_link.h5"));
  fs::create_symlink(targets / "new.json", out("dangling_link.json"));  // a target that does not exist yet
  const ProcessResult r = run_declash({"repair", input(), "-o", out("existing_link.h5"), "--json",
                                   out("dangling_link.json"), "--force", "-q"},
                                         kFixedEpoch);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(fs::is_symlink(out("existing_link.h5")));
  EXPECT_TRUE(fs::is_symlink(out("dangling_link.json")));
  EXPECT_EQ(read_bytes(targets / "existing.h5"), read_bytes(file("reference.h5")));
  EXPECT_TRUE(contains(read_bytes(targets / "new.json"), "\"colliding_frames_before\""));
  EXPECT_EQ(files_starting_with(targets.path(), "").size(), 2u) << "no temporary left beside the targets";
  EXPECT_EQ(files_starting_with(out_.path(), "").size(), 2u) << "nothing but the two links beside them";

  // without --force an existing target is kept, whichever name reaches it
  const ProcessResult kept = run_declash({"repair", input(), "-o", out("existing_link.h5"), "-q"});
  EXPECT_EQ(kept.exit_code, 73) << kept.describe();
}

TEST_F(OutputSafety, JsonDashWritesTheSummaryToStandardOutputAlone) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"check", input(), "--json", "-"},
        std::vector<std::string>{"repair", input(), "-o", out("r.h5"), "--json", "-"},
        std::vector<std::string>{"compare", input(), file("reference.h5"), "--json", "-"}}) {
    SCOPED_TRACE(args[0]);
    const ProcessResult r = run_declash(args);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    // standard output is one JSON object, ready for a pipe; the table went to stderr
    ASSERT_FALSE(r.out.empty());
    EXPECT_EQ(r.out.front(), '{') << r.out;
    EXPECT_EQ(r.out.substr(r.out.size() - 2), "}\n") << r.out;
    EXPECT_TRUE(contains(r.out, "\"colliding_frames_before\"")) << r.out;
    EXPECT_TRUE(contains(r.err, "colliding before")) << r.err;
    EXPECT_FALSE(fs::exists("-"));
  }
}

// A pid that belonged to a process that has exited and been reaped.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return pid;
}

TEST_F(OutputSafety, StaleTemporariesOfDeadRunsAreRemovedAndSaidSo) {
  const pid_t dead = dead_pid();
  ASSERT_EQ(::kill(dead, 0), -1);
  const std::string stale = out("r.h5.tmp-" + std::to_string(dead));
  const std::string live = out("r.h5.tmp-" + std::to_string(::getpid()));  // this test is alive: kept
  const std::string other = out("other.h5.tmp-" + std::to_string(dead));   // not this run's output: kept
  for (const std::string& f : {stale, live, other}) write_bytes(f, "half-written");
  const ProcessResult r = run_declash({"repair", input(), "-o", out("r.h5")}, kFixedEpoch);
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  EXPECT_TRUE(contains(r.err, "removed 1 stale temporary of " + out("r.h5") + " left by runs that no longer exist: " +
                                  stale))
      << r.err;
  EXPECT_EQ(read_bytes(out("r.h5")), read_bytes(file("reference.h5")));
}

}  // namespace
}  // namespace declash
