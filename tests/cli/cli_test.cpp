// End-to-end tests of the declash command: the real binary on generated files.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "engine/frame_stats.hpp"
#include "io/hdf5_reader.hpp"
#include "tests/reliability/hdf5_edit.hpp"
#include "tests/support/process.hpp"

namespace declash {
namespace {

using test::ProcessResult;
using test::read_bytes;
using test::run_declash;
using test::ScratchDir;
using test::with_env;

const std::string kEpoch = "SOURCE_DATE_EPOCH=1700000000";

ProcessResult declash(const std::vector<std::string>& args, const std::vector<std::string>& env = {kEpoch}) {
  return run_declash(args, with_env(env));
}

// A small corpus shared by the tests of this file: 3000 frames, a third colliding, 7 clips.
class Cli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("cli");
    const ProcessResult r = declash({"generate", "-o", input(), "--frames", "3000", "--clips", "7", "--seed", "5",
                                     "--colliding", "0.33", "--chunk-frames", "256", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string input() { return dir_->file("in.h5"); }
  static std::string path(const std::string& name) { return dir_->file(name); }
  static ScratchDir* dir_;
};
ScratchDir* Cli::dir_ = nullptr;

TEST_F(Cli, GenerateIsDeterministic) {
  ASSERT_EQ(declash({"generate", "-o", path("again.h5"), "--frames", "3000", "--clips", "7", "--seed", "5",
                     "--colliding", "0.33", "--chunk-frames", "256", "-q"}).exit_code, 0);
  EXPECT_EQ(read_bytes(input()), read_bytes(path("again.h5")));
}

TEST_F(Cli, OutputIdenticalAcrossThreadsAndBatchSizes) {
  std::string reference;
  for (const char* threads : {"1", "2", "7"}) {
    for (const char* batch : {"1", "64", "1000"}) {
      for (const char* shard : {"256", "2048"}) {
        SCOPED_TRACE(std::string("threads ") + threads + " batch " + batch + " shard " + shard);
        const std::string out = path(std::string("rep_") + threads + "_" + batch + "_" + shard + ".h5");
        const ProcessResult r = declash({"repair", input(), "-o", out, "--threads", threads, "--batch-frames", batch,
                                         "--shard-frames", shard, "-q"},
                                        // 7 threads on a 2-core machine: the cap would make it 2
                                        {kEpoch, "DECLASH_ALLOW_OVERSUBSCRIPTION=1"});
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const std::string bytes = read_bytes(out);
        ASSERT_FALSE(bytes.empty());
        if (reference.empty()) reference = bytes;
        EXPECT_TRUE(bytes == reference) << "output differs from threads 1, batch 1, shard 256";
        std::filesystem::remove(out);
      }
    }
  }
}

TEST_F(Cli, RerunGivesSameBytesAndSourceDateEpochIsHonoured) {
  ASSERT_EQ(declash({"repair", input(), "-o", path("r1.h5"), "-q"}).exit_code, 0);
  ASSERT_EQ(declash({"repair", input(), "-o", path("r2.h5"), "-q"}).exit_code, 0);
  EXPECT_EQ(read_bytes(path("r1.h5")), read_bytes(path("r2.h5")));
  ASSERT_EQ(declash({"repair", input(), "-o", path("r3.h5"), "-q"}, {"SOURCE_DATE_EPOCH=1800000000"}).exit_code, 0);
  const std::string other = read_bytes(path("r3.h5"));
  EXPECT_NE(read_bytes(path("r1.h5")), other) << "the provenance time stamp should follow SOURCE_DATE_EPOCH";
  EXPECT_NE(other.find("2027-01-15"), std::string::npos) << "1800000000 is 2027-01-15T08:00:00Z";
}

// The frames each method promises to leave alone, chosen by the status the repair wrote
// (/stats/frames/status), not re-derived: clean and invalid frames are bit-identical under both methods;
// seed moves no clean frame (it has no falloff), separate marks the clean frames it moves `smoothed`.
TEST_F(Cli, FramesWithStatusCleanOrInvalidAreBitIdenticalAndRootsNeverChange) {
  for (const std::string method : {"seed", "separate"}) {
    SCOPED_TRACE(method);
    const std::string out = path("clean_" + method + ".h5");
    ASSERT_EQ(declash({"repair", input(), "-o", out, "--method", method, "-q"}).exit_code, 0);
    io::Hdf5Reader before(input()), after(out);
    ASSERT_EQ(before.header().num_frames, after.header().num_frames);
    const std::int64_t n = before.header().num_frames;
    const std::vector<double> status = reliability::H5Edit(out, false).read_doubles("/stats/frames/status");
    ASSERT_EQ(status.size(), static_cast<std::size_t>(n));
    engine::FrameBlock a, b;
    before.read(0, n, a);
    after.read(0, n, b);
    const std::size_t per_frame = static_cast<std::size_t>(before.header().num_joints()) * 4;
    std::int64_t untouched = 0, repaired = 0, smoothed = 0;
    for (std::int64_t f = 0; f < n; ++f) {
      const float* qa = a.local_rotation.data() + f * per_frame;
      const float* qb = b.local_rotation.data() + f * per_frame;
      const auto s = static_cast<engine::FrameStatus>(static_cast<int>(status[static_cast<std::size_t>(f)]));
      // the root rotation and translation never change
      EXPECT_EQ(std::memcmp(qa, qb, 4 * sizeof(float)), 0) << "frame " << f;
      EXPECT_EQ(std::memcmp(a.root_translation.data() + 3 * f, b.root_translation.data() + 3 * f, 3 * sizeof(float)), 0);
      const bool same = std::memcmp(qa, qb, per_frame * sizeof(float)) == 0;
      if (s == engine::FrameStatus::clean || s == engine::FrameStatus::invalid) {
        EXPECT_TRUE(same) << "frame " << f << " has status " << engine::status_name(s) << " but was changed";
        ++untouched;
      }
      if (s == engine::FrameStatus::repaired) {
        EXPECT_FALSE(same) << "frame " << f << " is repaired but bit-identical to its input";
        ++repaired;
      }
      smoothed += s == engine::FrameStatus::smoothed;
    }
    // the generator made about a third of the frames collide: both kinds must be present
    EXPECT_GT(untouched, n / 2);
    EXPECT_GT(repaired, n / 5);
    if (method == "seed") {
      EXPECT_EQ(smoothed, 0) << "seed has no temporal falloff";
    }
  }
}

TEST_F(Cli, EveryClipNameAndSkeletonReachesTheOutput) {
  const std::string out = path("names.h5");
  ASSERT_EQ(declash({"repair", input(), "-o", out, "-q"}).exit_code, 0);
  io::Hdf5Reader before(input()), after(out);
  ASSERT_EQ(before.header().clips.size(), after.header().clips.size());
  for (std::size_t k = 0; k < before.header().clips.size(); ++k) {
    EXPECT_EQ(before.header().clips[k].name, after.header().clips[k].name);
    EXPECT_EQ(before.header().clips[k].start, after.header().clips[k].start);
    EXPECT_EQ(before.header().clips[k].length, after.header().clips[k].length);
  }
  EXPECT_EQ(before.header().skeleton.joint_name, after.header().skeleton.joint_name);
  EXPECT_EQ(before.header().skeleton.joint_offset, after.header().skeleton.joint_offset);
  EXPECT_EQ(before.quat_order(), after.quat_order());
  EXPECT_EQ(before.layout().chunk_frames, after.layout().chunk_frames);
}

TEST_F(Cli, JsonSummaryHasTheHeadlineNumbers) {
  ASSERT_EQ(declash({"repair", input(), "-o", path("j.h5"), "--json", path("j.json"), "-q"}).exit_code, 0);
  const std::string json = read_bytes(path("j.json"));
  for (const char* key : {"\"frames\": 3000", "\"clips\": 7", "\"colliding_frames_before\"", "\"colliding_frames_after\"",
                          "\"repaired_frames\"", "\"energy_before\"", "\"energy_after\"", "\"seconds\"",
                          "\"frames_per_second\"", "\"threads\"", "\"method\": \"separate\"", "\"rho\": 0.04",
                          "\"steps\": 120", "\"step_size\""})
    EXPECT_NE(json.find(key), std::string::npos) << key << " missing in\n" << json;
}

TEST_F(Cli, CheckFramesOutWritesStatisticsOnly) {
  const ProcessResult r = declash({"check", input(), "--frames-out", path("stats.h5"), "--json", path("c.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("colliding before"), std::string::npos) << r.out;
  const std::string json = read_bytes(path("c.json"));
  EXPECT_NE(json.find("\"colliding_frames_before\""), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(path("stats.h5")));
}

TEST_F(Cli, OutputEqualToInputIsRefused) {
  const std::string before = read_bytes(input());
  const ProcessResult r = declash({"repair", input(), "-o", input()});
  EXPECT_EQ(r.exit_code, 64) << r.err;
  EXPECT_NE(r.err.find("-o " + input() + ": is the input file"), std::string::npos) << r.err;
  EXPECT_EQ(read_bytes(input()), before);
}

TEST_F(Cli, MissingInputExits66NamingTheFile) {
  const ProcessResult r = declash({"check", path("nowhere.h5")});
  EXPECT_EQ(r.exit_code, 66) << r.err;
  EXPECT_NE(r.err.find("nowhere.h5"), std::string::npos) << r.err;
}

TEST_F(Cli, UsageErrorsExit64) {
  EXPECT_EQ(declash({"repair", input()}).exit_code, 64);  // no -o
  EXPECT_EQ(declash({"frobnicate"}).exit_code, 64);
  EXPECT_EQ(declash({"check", input(), "--rho", "-1"}).exit_code, 64);
  const ProcessResult help = declash({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("Exit codes"), std::string::npos);
}

TEST_F(Cli, QuietPrintsNothing) {
  const ProcessResult r = declash({"repair", input(), "-o", path("q.h5"), "--quiet"});
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
}

TEST_F(Cli, NotATerminalGetsPlainProgressLines) {
  const ProcessResult r = declash({"repair", input(), "-o", path("p.h5")});
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.err.find("repair: 100%"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << "no bar redraws when stderr is a file";
  EXPECT_NE(r.out.find("worst pairs"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace declash
