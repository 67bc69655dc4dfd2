// declash compare: the real binary on a generated file repaired with both methods.
#include <gtest/gtest.h>

#include <string>

#include "tests/support/declash_run.hpp"

namespace declash {
namespace {

using test::json_field;
using test::ProcessResult;
using test::read_bytes;
using test::ScratchDir;

ProcessResult run(std::vector<std::string> args) { return test::run_declash_binary(std::move(args)); }

class Compare : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("cli");
    ASSERT_EQ(run({"generate", "-o", file("in.h5"), "--frames", "1500", "--clips", "3", "--seed", "9", "--colliding",
                   "0.3", "-q"}).exit_code, 0);
    for (const char* method : {"seed", "separate"})
      ASSERT_EQ(run({"repair", file("in.h5"), "-o", file(std::string(method) + ".h5"), "--method", method, "--json",
                     file(std::string(method) + ".json"), "-q"}).exit_code, 0);
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static ScratchDir* dir_;
};
ScratchDir* Compare::dir_ = nullptr;

TEST_F(Compare, AgreesWithTheRepairStatistics) {
  // compare recomputes the energies of both files on its own: its counts must match what repair reported
  for (const std::string method : {"seed", "separate"}) {
    SCOPED_TRACE(method);
    const ProcessResult r = run({"compare", file("in.h5"), file(method + ".h5"), "--json", file(method + ".cmp.json")});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("within 0.1 mm"), std::string::npos);
    const std::string cmp = read_bytes(file(method + ".cmp.json"));
    const std::string rep = read_bytes(file(method + ".json"));
    for (const char* key : {"colliding_frames_before", "colliding_frames_after", "colliding_within_0p1mm",
                            "colliding_within_1mm", "colliding_at_zero_energy"})
      EXPECT_EQ(json_field(cmp, key), json_field(rep, key)) << key;
    EXPECT_GT(json_field(cmp, "colliding_frames_before"), 0.0);
    EXPECT_GT(json_field(cmp, "median_rotation_change"), 0.0);
  }
}

TEST_F(Compare, JudgesWithThePairsTheRepairTested) {
  // excluded pairs are in no model /provenance records: compare takes the repair's /stats/pairs, so the
  // knee-ankle collisions the repair was told to leave do not count as left over
  ASSERT_EQ(run({"repair", file("in.h5"), "-o", file("x.h5"), "--exclude-pair", "*Knee* *Ankle*", "--json", file("x.json"),
                 "-q"}).exit_code, 0);
  const ProcessResult r = run({"compare", file("in.h5"), file("x.h5"), "--json", file("x.cmp.json"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string cmp = read_bytes(file("x.cmp.json")), rep = read_bytes(file("x.json"));
  for (const char* key : {"colliding_frames_before", "colliding_frames_after", "colliding_within_0p1mm"})
    EXPECT_EQ(json_field(cmp, key), json_field(rep, key)) << key;
  // a flag that changes the model judges with the pairs the flags give, all of them
  const ProcessResult all = run({"compare", file("in.h5"), file("x.h5"), "--rho", "0.041", "--json", file("x.rho.json"), "-q"});
  ASSERT_EQ(all.exit_code, 0) << all.err;
  EXPECT_GT(json_field(read_bytes(file("x.rho.json")), "colliding_frames_after"), json_field(rep, "colliding_frames_after"));
}

TEST_F(Compare, FileAgainstItselfChangesNothing) {
  const ProcessResult r = run({"compare", file("in.h5"), file("in.h5"), "--json", file("self.json"), "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string j = read_bytes(file("self.json"));
  EXPECT_EQ(json_field(j, "frames_changed"), 0.0);
  EXPECT_EQ(json_field(j, "median_rotation_change"), 0.0);
  EXPECT_EQ(json_field(j, "jitter_added"), 0.0);
  EXPECT_EQ(json_field(j, "colliding_at_zero_energy"), 0.0);
}

TEST_F(Compare, RejectsFilesOfDifferentSizes) {
  ASSERT_EQ(run({"generate", "-o", file("other.h5"), "--frames", "700", "--clips", "2", "-q"}).exit_code, 0);
  const ProcessResult r = run({"compare", file("in.h5"), file("other.h5")});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("other.h5"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace declash
