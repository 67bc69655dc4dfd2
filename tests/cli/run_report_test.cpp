// check / repair --report: the page a run makes of itself is byte for byte the page `declash report`
// makes of its output afterwards (with --original INPUT), for any thread count; and the flag's refusals.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/declash_run.hpp"

namespace declash {
namespace {

using test::ProcessResult;
using test::read_bytes;
using test::ScratchDir;

ProcessResult run(std::vector<std::string> args) { return test::run_declash_binary(std::move(args)); }

class RunReport : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("run-report");
    // small chunks and odd clips, so that the run's blocks and the report command's reads fall differently
    ASSERT_EQ(run({"generate", "-o", file("in.h5"), "--frames", "6000", "--clips", "7", "--seed", "4", "--colliding",
                   "0.3", "--chunk-frames", "128", "--compression", "gzip", "-q"}).exit_code, 0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static ScratchDir* dir_;
};
ScratchDir* RunReport::dir_ = nullptr;

TEST_F(RunReport, RepairsPageIsTheReportCommandsPage) {
  for (const char* threads : {"1", "2"}) {
    SCOPED_TRACE(threads);
    const std::string out = file(std::string("r") + threads + ".h5"), page = file(std::string("r") + threads + ".html");
    const ProcessResult r = run({"repair", file("in.h5"), "-o", out, "--report", page, "--threads", threads, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    const ProcessResult later = run({"report", out, "--original", file("in.h5"), "-o", page + ".later.html", "-q"});
    ASSERT_EQ(later.exit_code, 0) << later.describe();
    const std::string html = read_bytes(page);
    EXPECT_EQ(html, read_bytes(page + ".later.html"));
    EXPECT_NE(html.find("Deepest frames"), std::string::npos);
    EXPECT_NE(html.find("repaired"), std::string::npos);
  }
}

TEST_F(RunReport, ChecksPageIsTheReportCommandsPage) {
  const ProcessResult r = run({"check", file("in.h5"), "--frames-out", file("c.h5"), "--report", file("c.html"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  ASSERT_EQ(run({"report", file("c.h5"), "--original", file("in.h5"), "-o", file("c.later.html"), "-q"}).exit_code, 0);
  EXPECT_EQ(read_bytes(file("c.html")), read_bytes(file("c.later.html")));
}

TEST_F(RunReport, TakesThePairsTheRunTested) {
  // an excluded pair is in no collision model /provenance records: the page uses /stats/pairs' own list
  const ProcessResult r = run({"repair", file("in.h5"), "-o", file("x.h5"), "--exclude-pair", "L_Wrist R_Wrist",
                               "--exclude-pair", "*Knee* *Ankle*", "--report", file("x.html"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  ASSERT_EQ(run({"report", file("x.h5"), "--original", file("in.h5"), "-o", file("x.later.html"), "-q"}).exit_code, 0);
  const std::string html = read_bytes(file("x.html"));
  EXPECT_EQ(html, read_bytes(file("x.later.html")));
  EXPECT_EQ(html.find("L_Wrist ~ R_Wrist"), std::string::npos);
  EXPECT_NE(html.find("Deepest frames"), std::string::npos);
}

TEST_F(RunReport, RefusesBeforeComputingAnything) {
  // a check without --frames-out has no tables to read back
  ProcessResult r = run({"check", file("in.h5"), "--report", file("none.html")});
  EXPECT_EQ(r.exit_code, 64) << r.describe();
  EXPECT_NE(r.err.find("--frames-out"), std::string::npos) << r.err;
  // a part has no whole-corpus page
  r = run({"repair", file("in.h5"), "-o", file("part.h5"), "--part", "1/2", "--report", file("none.html")});
  EXPECT_EQ(r.exit_code, 64) << r.describe();
  // the page may not be the output itself, and an existing page is kept without --force
  r = run({"repair", file("in.h5"), "-o", file("same.h5"), "--report", file("same.h5")});
  EXPECT_NE(r.exit_code, 0) << r.describe();
  {
    std::ofstream keep(file("kept.html"));
    keep << "mine";
  }
  r = run({"repair", file("in.h5"), "-o", file("k.h5"), "--report", file("kept.html")});
  EXPECT_EQ(r.exit_code, 73) << r.describe();
  EXPECT_EQ(read_bytes(file("kept.html")), "mine");
  EXPECT_FALSE(std::filesystem::exists(file("k.h5")));
  EXPECT_FALSE(std::filesystem::exists(file("none.html")));
  EXPECT_FALSE(std::filesystem::exists(file("part.h5")));
}

}  // namespace
}  // namespace declash
