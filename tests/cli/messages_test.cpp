// End-to-end tests of what the declash command tells its user (issue 20): unknown commands, flag
// checks, check for pipelines, compare's pairing and model, exports, info, plurals and numbers.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "tests/support/declash_run.hpp"

namespace declash {
namespace {

using test::json_field;
using test::ProcessResult;
using test::read_bytes;
using test::ScratchDir;

ProcessResult declash(std::vector<std::string> args) { return test::run_declash_binary(std::move(args)); }

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// 600 frames in 3 clips, a third colliding, and its repair
class Messages : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("cli");
    ASSERT_EQ(declash({"generate", "-o", file("in.h5"), "--frames", "600", "--clips", "3", "--seed", "3", "--colliding",
                       "0.33", "--chunk-frames", "64", "-q"}).exit_code, 0);
    const ProcessResult r = declash({"repair", file("in.h5"), "-o", file("rep.h5"), "--rho", "0.06", "--json",
                                     file("rep.json"), "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static ScratchDir* dir_;
};
ScratchDir* Messages::dir_ = nullptr;

TEST_F(Messages, UnknownCommandNamesTheWordAndSuggestsTheNearest) {
  const ProcessResult r = declash({"chek", file("in.h5")});
  EXPECT_EQ(r.exit_code, 64);
  EXPECT_NE(r.err.find("unknown command 'chek'; did you mean 'check'?"), std::string::npos) << r.err;
  const ProcessResult sub = declash({"import", "bhv", "x.bvh", "-o", file("x.h5")});
  EXPECT_EQ(sub.exit_code, 64);
  EXPECT_NE(sub.err.find("unknown command 'import bhv'; did you mean 'import bvh'?"), std::string::npos) << sub.err;
  const ProcessResult far = declash({"frobnicate"});
  EXPECT_EQ(far.exit_code, 64);
  EXPECT_NE(far.err.find("unknown command 'frobnicate'; the commands are: generate"), std::string::npos) << far.err;
}

TEST_F(Messages, RangeErrorsNameTheFlagTheBoundAndTheValue) {
  const std::regex long_number("[0-9]{20}");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  for (const Case& c : std::vector<Case>{
           {{"check", file("in.h5"), "--rho", "0"}, "--rho must be > 0 (got 0)"},
           {{"check", file("in.h5"), "--lambda", "-1"}, "--lambda must be >= 0 (got -1)"},
           {{"check", file("in.h5"), "--threads", "-2"}, "--threads must be >= 0 (got -2)"},
           {{"repair", file("in.h5"), "-o", file("x.h5"), "--steps", "-1"}, "--steps must be between 0 and 1000000 (got -1)"},
           {{"compare", file("in.h5"), file("rep.h5"), "--rho", "0"}, "--rho must be > 0 (got 0)"},
           {{"generate", "-o", file("g.h5"), "--frames", "0"}, "--frames must be >= 1 (got 0)"},
           {{"generate", "-o", file("g.h5"), "--depth", "2cm:1cm"}, "MIN <= MAX <= 0.06 m (got 2cm:1cm)"},
           {{"generate", "-o", file("g.h5"), "--depth", "0.1mm"}, "--depth must be MIN:MAX in meters (or with mm / cm)"},
           {{"generate", "-o", file("g.h5"), "--depth", "1mm:x"}, "--depth must be MIN:MAX in meters (or with mm / cm)"},
           {{"repair", file("in.h5"), "-o", file("r.h5"), "--relax-steps", "61"}, "--relax-steps must be between 0 and 60 (got 61)"},
       }) {
    SCOPED_TRACE(c.message);
    const ProcessResult r = declash(c.args);
    EXPECT_EQ(r.exit_code, 64);
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(std::regex_search(r.err, long_number)) << r.err;
  }
}

TEST_F(Messages, FlagsThatDoNothingAreRefusedSayingWhy) {
  for (const char* flag :
       {"--steps", "--step-size", "--margin", "--prior-weight", "--falloff-frames", "--relax-steps", "--tolerance"}) {
    SCOPED_TRACE(flag);
    const ProcessResult r = declash({"check", file("in.h5"), flag, "3"});
    EXPECT_EQ(r.exit_code, 64);
    EXPECT_NE(r.err.find(std::string(flag) + " does nothing for check"), std::string::npos) << r.err;
  }
  const ProcessResult seed = declash({"repair", file("in.h5"), "-o", file("seed.h5"), "--method", "seed", "--margin", "0.01"});
  EXPECT_EQ(seed.exit_code, 64);
  EXPECT_NE(seed.err.find("--margin is a parameter of method separate; it does nothing with --method seed"),
            std::string::npos)
      << seed.err;
  const ProcessResult relax =
      declash({"repair", file("in.h5"), "-o", file("seed.h5"), "--method", "seed", "--relax-steps", "3"});
  EXPECT_EQ(relax.exit_code, 64);
  EXPECT_NE(relax.err.find("--relax-steps is a parameter of method separate"), std::string::npos) << relax.err;
  EXPECT_FALSE(std::filesystem::exists(file("seed.h5")));
  EXPECT_EQ(declash({"repair", file("in.h5"), "-o", file("sep.h5"), "--margin", "0.01", "-q"}).exit_code, 0);
}

TEST_F(Messages, ThreadsAboveTheCoresAreCappedWithOneWarningAndReported) {
  const ProcessResult all = declash({"check", file("in.h5"), "--threads", "0", "--json", file("t0.json")});
  ASSERT_EQ(all.exit_code, 0) << all.err;
  const double cores = json_field(read_bytes(file("t0.json")), "threads");
  ASSERT_GE(cores, 1.0);
  const ProcessResult many = declash({"check", file("in.h5"), "--threads", "999", "--json", file("t999.json")});
  ASSERT_EQ(many.exit_code, 0) << many.err;
  EXPECT_EQ(count_of(many.err, "--threads 999 is more than the"), 1u) << many.err;
  EXPECT_EQ(many.err.find("TBB"), std::string::npos) << many.err;
  EXPECT_EQ(json_field(read_bytes(file("t999.json")), "threads"), cores);
  const std::string threads_row = std::to_string(static_cast<int>(cores)) + (cores == 1 ? " thread" : " threads");
  EXPECT_NE(many.out.find(threads_row), std::string::npos) << many.out;
  EXPECT_NE(declash({"check", "--help"}).out.find("0 (the default) uses all cores"), std::string::npos);
}

TEST_F(Messages, CheckExitCodeIsOneWhenAnyFrameCollides) {
  const ProcessResult colliding = declash({"check", file("in.h5"), "--exit-code", "-q"});
  EXPECT_EQ(colliding.exit_code, 1) << colliding.err;
  EXPECT_EQ(colliding.err, "");
  EXPECT_EQ(declash({"check", file("in.h5"), "-q"}).exit_code, 0) << "without --exit-code a check succeeds";
  EXPECT_EQ(declash({"check", file("absent.h5"), "--exit-code", "-q"}).exit_code, 66) << "errors keep their codes";
  ASSERT_EQ(declash({"generate", "-o", file("clean.h5"), "--frames", "64", "--clips", "1", "--colliding", "0", "-q"}).exit_code, 0);
  const ProcessResult clean = declash({"check", file("clean.h5"), "--exit-code", "--json", file("clean.json"), "-q"});
  EXPECT_EQ(clean.exit_code, json_field(read_bytes(file("clean.json")), "colliding_frames_before") > 0 ? 1 : 0);
}

TEST_F(Messages, CheckJsonCarriesOnlyWhatACheckComputes) {
  ASSERT_EQ(declash({"check", file("in.h5"), "--json", file("check.json"), "-q"}).exit_code, 0);
  const std::string json = read_bytes(file("check.json"));
  for (const char* absent : {"colliding_frames_after", "\"method\"", "repaired_frames",
                             "energy_after", "step_size", "margin", "frames_after"})
    EXPECT_EQ(json.find(absent), std::string::npos) << absent << " in\n" << json;
  for (const char* present : {"\"colliding_frames_before\"", "\"rho\": 0.04,", "\"threads\"", "\"input_checksum\""})
    EXPECT_NE(json.find(present), std::string::npos) << present << " missing in\n" << json;
}

TEST_F(Messages, JsonParametersAreTheShortestDecimalThatReadsBack) {
  const std::string json = read_bytes(file("rep.json"));
  for (const char* text : {"\"rho\": 0.06,", "\"tolerance\": 0.0001,", "\"step_size\": 0.05,", "\"margin\": 0.001,"})
    EXPECT_NE(json.find(text), std::string::npos) << text << " missing in\n" << json;
  EXPECT_EQ(json.find("0.0399999"), std::string::npos);
  EXPECT_EQ(json.find("0.0599999"), std::string::npos);
}

TEST_F(Messages, OneClipIsSingular) {
  ASSERT_EQ(declash({"generate", "-o", file("one.h5"), "--frames", "100", "--clips", "1", "-q"}).exit_code, 0);
  const ProcessResult check = declash({"check", file("one.h5")});
  ASSERT_EQ(check.exit_code, 0) << check.err;
  EXPECT_NE(check.out.find("100 in 1 clip\n"), std::string::npos) << check.out;
  const ProcessResult info = declash({"info", file("one.h5")});
  EXPECT_NE(info.out.find("100 in 1 clip\n"), std::string::npos) << info.out;
  EXPECT_EQ(info.out.find("1 clips"), std::string::npos) << info.out;
}

TEST_F(Messages, PairCollidingInEveryFrameIsNamedWithItsLikelyCauseAndFlag) {
  // a sphere radius of 0.3 m per meter of bone makes neighbouring joints overlap in every pose. The
  // rest-overlap rule is on by default since issue 13, so the seed's rule is asked for explicitly
  const ProcessResult r =
      declash({"check", file("in.h5"), "--rho", "0.3", "--keep-rest-overlaps", "--json", file("fat.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("in (nearly) every frame checked"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("overlaps in the rest pose"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--exclude-rest-overlaps"), std::string::npos) << r.out;
  const std::string json = read_bytes(file("fat.json"));
  EXPECT_EQ(json.find("\"always_colliding_pairs\": []"), std::string::npos) << json;
  // at the default radius no pair collides in 95 % of the frames of this corpus
  const ProcessResult normal = declash({"check", file("in.h5")});
  EXPECT_EQ(normal.out.find("every frame checked"), std::string::npos) << normal.out;
}

TEST_F(Messages, CompareJudgesARepairWithTheModelItRecorded) {
  const ProcessResult r = declash({"compare", file("in.h5"), file("rep.h5"), "--json", file("cmp.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string cmp = read_bytes(file("cmp.json"));
  const std::string rep = read_bytes(file("rep.json"));
  EXPECT_NE(cmp.find("\"rho\": 0.06,"), std::string::npos) << cmp;
  EXPECT_NE(r.out.find("collision model: rho 0.06"), std::string::npos) << r.out;
  for (const char* key : {"colliding_frames_before", "colliding_frames_after", "colliding_within_0p1mm"})
    EXPECT_EQ(json_field(cmp, key), json_field(rep, key)) << key;
  // a flag given overrides the recorded model, with a warning
  const ProcessResult other = declash({"compare", file("in.h5"), file("rep.h5"), "--rho", "0.04"});
  ASSERT_EQ(other.exit_code, 0) << other.err;
  EXPECT_NE(other.err.find("--rho 0.04 overrides the rho 0.06"), std::string::npos) << other.err;
}

TEST_F(Messages, CompareRefusesFilesThatAreNotOriginalAndRepairOfEachOther) {
  ASSERT_EQ(declash({"generate", "-o", file("other.h5"), "--frames", "600", "--clips", "3", "--seed", "4", "--colliding",
                     "0.33", "--chunk-frames", "64", "-q"}).exit_code, 0);
  const ProcessResult r = declash({"compare", file("other.h5"), file("rep.h5")});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("not original and repair of one another"), std::string::npos) << r.err;
}

TEST_F(Messages, CompareInSwappedOrderWarnsAndComparesTheRightWayRound) {
  const ProcessResult r = declash({"compare", file("rep.h5"), file("in.h5"), "--json", file("swapped.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("swapped order"), std::string::npos) << r.err;
  const std::string swapped = read_bytes(file("swapped.json"));
  const std::string rep = read_bytes(file("rep.json"));
  EXPECT_EQ(json_field(swapped, "colliding_frames_before"), json_field(rep, "colliding_frames_before"));
  EXPECT_EQ(json_field(swapped, "colliding_frames_after"), json_field(rep, "colliding_frames_after"));
}

TEST_F(Messages, ExportOfManyClipsToOneBvhFileIsRefused) {
  const ProcessResult r = declash({"export", "bvh", file("in.h5"), "-o", file("x.bvh")});
  EXPECT_EQ(r.exit_code, 64);
  EXPECT_NE(r.err.find("--clip"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("folder"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(file("x.bvh")));
}

TEST_F(Messages, UnknownClipListsTheClipNames) {
  const ProcessResult r = declash({"export", "bvh", file("in.h5"), "-o", file("y.bvh"), "--clip", "nope"});
  EXPECT_EQ(r.exit_code, 64);
  EXPECT_NE(r.err.find("no clip named 'nope'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("3 clips: synthetic_0000, synthetic_0001, synthetic_0002"), std::string::npos) << r.err;
}

TEST_F(Messages, EveryCommandTreatsAMissingParentFolderTheSame) {
  const std::string missing = file("nowhere/deeper");
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"repair", file("in.h5"), "-o", missing + "/r.h5"},
           {"check", file("in.h5"), "--json", missing + "/c.json"},
           {"generate", "-o", missing + "/g.h5", "--frames", "10", "--clips", "1"},
           {"export", "bvh", file("in.h5"), "-o", missing + "/bvh/"},
           {"export", "bvh", file("in.h5"), "-o", missing + "/one.bvh", "--clip", "synthetic_0000"},
       }) {
    SCOPED_TRACE(args[0]);
    const ProcessResult r = declash(args);
    EXPECT_EQ(r.exit_code, 73) << r.err;
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(file("nowhere")));
}

TEST_F(Messages, InfoOnARepairedFileShowsProvenanceAndStatistics) {
  const ProcessResult r = declash({"info", file("rep.h5")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* text : {"provenance  repair", "method", "separate", "rho", "0.06", "input_checksum", "statistics",
                           "colliding before", "repaired"})
    EXPECT_NE(r.out.find(text), std::string::npos) << text << " missing in\n" << r.out;
  const std::string json = read_bytes(file("rep.json"));
  const std::string before = std::to_string(static_cast<long long>(json_field(json, "colliding_frames_before")));
  EXPECT_NE(r.out.find("colliding before " + before + " ("), std::string::npos) << r.out;
}

TEST_F(Messages, InfoListsEveryClipWithAll) {
  ASSERT_EQ(declash({"generate", "-o", file("many.h5"), "--frames", "250", "--clips", "25", "-q"}).exit_code, 0);
  const ProcessResult some = declash({"info", file("many.h5")});
  EXPECT_NE(some.out.find("first 20 of 25"), std::string::npos) << some.out;
  EXPECT_EQ(some.out.find("synthetic_0024"), std::string::npos);
  const ProcessResult all = declash({"info", file("many.h5"), "--all"});
  EXPECT_NE(all.out.find("synthetic_0024"), std::string::npos) << all.out;
}

TEST_F(Messages, NoRawHdf5ErrorStackReachesTheTerminal) {
  { std::ofstream(file("text.h5")) << "not an HDF5 file\n"; }
  const std::string whole = read_bytes(file("in.h5"));
  { std::ofstream(file("truncated.h5"), std::ios::binary) << whole.substr(0, whole.size() / 2); }
  std::filesystem::create_directories(file("folder.h5"));
  for (const char* name : {"text.h5", "truncated.h5", "folder.h5"}) {
    for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
             {"info", file(name)}, {"check", file(name)}, {"compare", file("in.h5"), file(name)},
             {"export", "bvh", file(name), "-o", file("out_bvh")}, {"repair", file(name), "-o", file("r.h5")}}) {
      SCOPED_TRACE(args[0] + " " + name);
      const ProcessResult r = declash(args);
      EXPECT_NE(r.exit_code, 0);
      EXPECT_EQ(r.err.find("HDF5-DIAG"), std::string::npos) << r.err;
      EXPECT_EQ(count_of(r.err, "\n"), 1u) << "one line of error:\n" << r.err;
      EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    }
  }
}

TEST_F(Messages, NonTerminalProgressLogsEveryTenPercent) {
  // 600 frames in shards of 64: ten shards, so each 10 % is crossed once; a line per decile, no more
  const ProcessResult r = declash({"repair", file("in.h5"), "-o", file("prog.h5"), "--shard-frames", "64"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t lines = count_of(r.err, "declash: info: repair: ");
  EXPECT_GE(lines, 10u) << r.err;
  EXPECT_LE(lines, 11u) << r.err;
  EXPECT_NE(r.err.find("repair: 100% (600 of 600 frames"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("elapsed"), std::string::npos) << r.err;
}

// A BVH corpus made by exporting generated files, two topologies in one folder: corpus/robot (first
// in path order) and corpus/smpl24 (24-joint SMPL-like), two clips, 60 frames in all
class Import : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("cli");
    std::filesystem::create_directories(file("corpus"));  // an output's parent folder must exist
    for (const char* skeleton : {"smpl24", "robot"}) {
      const std::string h5 = file(std::string(skeleton) + ".h5");
      ASSERT_EQ(declash({"generate", "-o", h5, "--skeleton", skeleton, "--frames", "60", "--clips", "2", "-q"}).exit_code, 0);
      const ProcessResult r = declash({"export", "bvh", h5, "-o", file("corpus/" + std::string(skeleton))});
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string file(const std::string& name) { return dir_->file(name); }
  static ScratchDir* dir_;
};
ScratchDir* Import::dir_ = nullptr;

TEST_F(Import, ClearlyWrongUnitIsRefusedUnlessForced) {
  // the files are in centimetres: read as metres, the body is about 100 times too tall
  const ProcessResult r = declash({"import", "bvh", file("corpus/smpl24"), "-o", file("huge.h5"), "--unit", "m"});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("--unit m looks wrong"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(file("huge.h5")));
  const ProcessResult tiny = declash({"import", "bvh", file("corpus/smpl24"), "-o", file("tiny.h5"), "--unit", "mm"});
  EXPECT_EQ(tiny.exit_code, 65);
  EXPECT_NE(tiny.err.find("less than 0.30 m"), std::string::npos) << tiny.err;
  const ProcessResult forced = declash({"import", "bvh", file("corpus/smpl24"), "-o", file("huge.h5"), "--unit", "m", "--force"});
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_NE(forced.err.find("importing anyway (--force)"), std::string::npos) << forced.err;
  EXPECT_EQ(declash({"import", "bvh", file("corpus/smpl24"), "-o", file("right.h5")}).exit_code, 0);
}

TEST_F(Import, MixedTopologiesStopWithAMessageNamingBothWays) {
  const ProcessResult r = declash({"import", "bvh", file("corpus"), "-o", file("mixed.h5")});
  EXPECT_EQ(r.exit_code, 65);
  EXPECT_NE(r.err.find("--skip-mismatched"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("-o FOLDER/"), std::string::npos) << r.err;
}

TEST_F(Import, SkipMismatchedListsWhatItLeftOut) {
  const ProcessResult r =
      declash({"import", "bvh", file("corpus"), "-o", file("first.h5"), "--skip-mismatched"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("skipped 2 files"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("smpl24/synthetic_0000.bvh"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("smpl24/synthetic_0001.bvh"), std::string::npos) << r.err;
  const ProcessResult info = declash({"info", file("first.h5")});
  EXPECT_NE(info.out.find("60 in 2 clips"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("robot_synthetic_0000"), std::string::npos) << info.out;
  EXPECT_EQ(info.out.find("smpl24_synthetic"), std::string::npos) << info.out;
}

TEST_F(Import, FolderOutputWritesOneDatasetPerTopology) {
  const ProcessResult r = declash({"import", "bvh", file("corpus"), "-o", file("by_topology/")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 datasets in"), std::string::npos) << r.out;
  std::vector<std::string> written;
  for (const auto& entry : std::filesystem::directory_iterator(file("by_topology"))) written.push_back(entry.path().string());
  ASSERT_EQ(written.size(), 2u);
  for (const std::string& path : written) {
    SCOPED_TRACE(path);
    EXPECT_NE(r.out.find(path), std::string::npos) << r.out;
    const ProcessResult info = declash({"info", path});
    ASSERT_EQ(info.exit_code, 0) << info.err;
    EXPECT_NE(info.out.find("60 in 2 clips"), std::string::npos) << info.out;
  }
  // the same topology gets the same name: a second import writes the same file names
  const ProcessResult again = declash({"import", "bvh", file("corpus/robot"), "-o", file("robot_only/")});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const std::string robot_name = std::filesystem::directory_iterator(file("robot_only"))->path().filename().string();
  EXPECT_TRUE(std::filesystem::exists(file("by_topology/" + robot_name))) << robot_name;
}

TEST_F(Messages, ProgressMovesInsideOneLongShard) {
  // one shard holds all 600 frames, so the writer reports once; a slow seed repair in batches of 16
  // reports the frames it computed every 64 frames, and the log still passes every 10 %
  const ProcessResult r = declash({"repair", file("in.h5"), "-o", file("slow.h5"), "--method", "seed", "--steps", "3000",
                                   "--batch-frames", "16", "--shard-frames", "100000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t lines = count_of(r.err, "declash: info: repair: ");
  EXPECT_GE(lines, 9u) << r.err;
  EXPECT_LE(lines, 10u) << r.err;
  EXPECT_NE(r.err.find("repair: 100% (600 of 600 frames"), std::string::npos) << r.err;
}

TEST_F(Messages, SeparateRepairProgressMovesInsideOneLongShard) {
  // method separate repairs a shard's clip segment in one call (its temporal falloff needs the
  // neighbours): the batches it scans report their share of the shard's frames, so the log passes
  // every 10 % although the writer reports once
  const ProcessResult r = declash({"repair", file("in.h5"), "-o", file("slow_separate.h5"), "--batch-frames", "16",
                                   "--shard-frames", "100000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t lines = count_of(r.err, "declash: info: repair: ");
  EXPECT_GE(lines, 9u) << r.err;
  EXPECT_LE(lines, 11u) << r.err;
  EXPECT_NE(r.err.find("repair: 100% (600 of 600 frames"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace declash
