// Every command speaks the same flags: --quiet and --log-level everywhere, and every --help ends with
// the exit codes. The real binary.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/support/process.hpp"

namespace declash {
namespace {

using test::ProcessResult;
using test::run_declash;
using test::ScratchDir;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// Each command once, in an order where every input exists when it is needed.
std::vector<std::vector<std::string>> every_command(const ScratchDir& dir) {
  const std::string in = dir.file("in.h5");
  return {
      {"generate", "-o", in, "--frames", "300", "--clips", "2", "--colliding", "0.3"},
      {"export", "bvh", in, "-o", dir.file("clip.bvh"), "--clip", "synthetic_0000"},
      {"import", "bvh", dir.file("clip.bvh"), "-o", dir.file("imported.h5")},
      {"info", in},
      {"check", in},
      {"repair", in, "-o", dir.file("repaired.h5")},
      {"compare", in, dir.file("repaired.h5")},
  };
}

TEST(CommonFlags, EveryCommandAcceptsQuietAndPrintsNoLogLine) {
  ScratchDir dir("flags-quiet");
  for (std::vector<std::string> args : every_command(dir)) {
    SCOPED_TRACE(args[0]);
    args.emplace_back("--quiet");
    const ProcessResult r = run_declash(args);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_EQ(r.err, "");
    if (args[0] != "info") {
      EXPECT_EQ(r.out, "") << "only info's listing (its output) survives --quiet";
    }
  }
}

TEST(CommonFlags, EveryCommandAcceptsLogLevelAndHonoursIt) {
  ScratchDir dir("flags-level");
  for (std::vector<std::string> args : every_command(dir)) {
    SCOPED_TRACE(args[0]);
    args.insert(args.end(), {"--log-level", "warn"});
    const ProcessResult r = run_declash(args);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_FALSE(contains(r.err, ": info: ")) << "info lines are below warn: " << r.err;
  }
  // and a level that shows them, on a command that has something to say
  const ProcessResult info = run_declash({"repair", dir.file("in.h5"), "-o", dir.file("again.h5"), "--log-level", "info"});
  EXPECT_TRUE(contains(info.err, "declash: info: repair ")) << info.err;
}

TEST(CommonFlags, EveryHelpEndsWithTheExitCodes) {
  const std::vector<std::vector<std::string>> helps = {{},          {"generate"}, {"import"}, {"import", "bvh"},
                                                       {"export"},  {"export", "bvh"}, {"info"}, {"check"},
                                                       {"repair"},  {"compare"}};
  for (std::vector<std::string> args : helps) {
    args.emplace_back("--help");
    SCOPED_TRACE(args.size() > 1 ? args[0] + " " + args[args.size() - 2] : "declash");
    const ProcessResult r = run_declash(args);
    EXPECT_EQ(r.exit_code, 0) << r.describe();
    for (const char* code : {"Exit codes: 0 success, 64 usage error", "73 output cannot be created",
                             "130 / 143 / 129 interrupted"})
      EXPECT_TRUE(contains(r.out, code)) << code << " missing in\n" << r.out;
  }
}

}  // namespace
}  // namespace declash
