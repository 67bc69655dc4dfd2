// Frames whose quaternions are NaN, infinite, zero, denormal or far from unit, written into a valid
// generated file, then `declash repair` and `declash check` through the real binary. The engine marks
// such a frame `invalid` and passes it through untouched (DESIGN §3): its status is invalid, its bytes
// are unchanged, and nothing non-finite reaches any other frame or any statistic. The independent
// reference for the other frames is the repair of the same file without the bad frames: the seed method
// treats frames independently, so every other frame must come out bit-identical to it.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "tests/reliability/declash_process.hpp"
#include "tests/reliability/hdf5_edit.hpp"

namespace declash::reliability {
namespace {

constexpr int kInvalid = 4;  // engine::FrameStatus::invalid, as stored in /stats/frames/status
constexpr int kClean = 0;

const char* const kFrameStats[] = {"energy_before",  "energy_after",  "sphere_before",     "capsule_before",
                                   "sphere_after",   "capsule_after", "penetration_before", "penetration_after",
                                   "steps",          "status"};

bool same_bits(const float* a, const float* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(float)) == 0; }

struct BadFrame {
  int frame;
  int joint;
  const char* what;
  float q[4];  // as stored in the file (xyzw)
};

class InvalidFrames : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = (dir_ / "base.h5").string();
    const ProcessResult r = run_declash({"generate", "-o", base_, "--frames", "128", "--clips", "2", "--seed", "11",
                                         "--colliding", "0.5", "--chunk-frames", "16", "-q"});
    ASSERT_TRUE(exited_with(r, {0})) << r.describe();
    base_out_ = (dir_ / "base-out.h5").string();
    const ProcessResult b = run_declash({"repair", base_, "-o", base_out_, "--method", "seed", "-q"});
    ASSERT_TRUE(exited_with(b, {0})) << b.describe();
  }

  ScratchDir dir_{"invalid"};
  std::string base_;
  std::string base_out_;
};

// the bad frames: half of them colliding in the original (so repair would have changed them)
std::vector<BadFrame> choose_bad_frames(const std::vector<double>& base_status, int joints) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const float tiny = 1e-40f;  // denormal
  const BadFrame kinds[] = {
      {0, 3, "NaN component", {0.1f, nan, 0.2f, 0.9f}},
      {0, 7, "all zero", {0.0f, 0.0f, 0.0f, 0.0f}},
      {0, 2, "norm 1.5", {0.0f, 0.0f, 0.0f, 1.5f}},
      {0, 0, "root norm 0.5", {0.0f, 0.0f, 0.0f, 0.5f}},
      {0, 9, "infinite", {inf, 0.0f, 0.0f, 1.0f}},
      {0, 5, "norm 1.01", {0.0f, 0.0f, 0.0f, 1.01f}},
      {0, 12, "denormal", {tiny, tiny, tiny, tiny}},
      {0, joints - 1, "all NaN", {nan, nan, nan, nan}},
  };
  std::vector<int> colliding, clean;
  for (std::size_t f = 0; f < base_status.size(); ++f)
    (static_cast<int>(base_status[f]) == kClean ? clean : colliding).push_back(static_cast<int>(f));
  std::vector<BadFrame> bad;
  for (std::size_t k = 0; k < std::size(kinds); ++k) {
    BadFrame b = kinds[k];
    const std::vector<int>& pool = k % 2 == 0 ? colliding : clean;
    b.frame = pool[(k * 7) % pool.size()];
    bad.push_back(b);
  }
  return bad;
}

TEST_F(InvalidFrames, BadQuaternionsAreMarkedInvalidAndPassedThroughWithoutSpreading) {
  const H5Edit base_out(base_out_, false);
  const std::vector<double> base_status = base_out.read_doubles("/stats/frames/status");
  const int joints = static_cast<int>(base_out.dims("/frames/local_rotation")[1]);
  const std::vector<BadFrame> bad = choose_bad_frames(base_status, joints);
  // representative: the original has colliding and clean frames among the chosen ones
  int colliding = 0;
  for (const BadFrame& b : bad) colliding += static_cast<int>(base_status[static_cast<std::size_t>(b.frame)]) != kClean;
  ASSERT_GE(colliding, 3);
  ASSERT_LE(colliding, 5);

  const std::string input = (dir_ / "bad.h5").string();
  write_bytes(input, read_bytes(base_));
  std::vector<float> input_rotation;
  {
    H5Edit f(input);
    input_rotation = f.read_floats("/frames/local_rotation");
    for (const BadFrame& b : bad)
      std::memcpy(&input_rotation[(static_cast<std::size_t>(b.frame) * joints + b.joint) * 4], b.q, sizeof b.q);
    f.write_floats("/frames/local_rotation", input_rotation);
  }

  const std::string output = (dir_ / "bad-out.h5").string();
  const std::string json = (dir_ / "bad-out.json").string();
  const ProcessResult r = run_declash({"repair", input, "-o", output, "--json", json, "--method", "seed", "-q"});
  ASSERT_TRUE(exited_with(r, {0})) << r.describe();

  const H5Edit out(output, false);
  const std::vector<float> out_rotation = out.read_floats("/frames/local_rotation");
  const std::vector<float> ref_rotation = base_out.read_floats("/frames/local_rotation");
  const std::vector<double> status = out.read_doubles("/stats/frames/status");
  const std::size_t frame_values = static_cast<std::size_t>(joints) * 4;
  std::vector<bool> is_bad(status.size(), false);
  for (const BadFrame& b : bad) {
    SCOPED_TRACE(std::string(b.what) + " in frame " + std::to_string(b.frame));
    const std::size_t f = static_cast<std::size_t>(b.frame);
    is_bad[f] = true;
    EXPECT_EQ(static_cast<int>(status[f]), kInvalid);
    EXPECT_TRUE(same_bits(&out_rotation[f * frame_values], &input_rotation[f * frame_values], frame_values))
        << "an invalid frame's bytes changed";
  }
  // every other frame is exactly what the repair of the original gives, with the same statistics
  for (std::size_t f = 0; f < status.size(); ++f) {
    if (is_bad[f]) continue;
    ASSERT_TRUE(same_bits(&out_rotation[f * frame_values], &ref_rotation[f * frame_values], frame_values))
        << "frame " << f << " differs from the reference repair";
  }
  for (const char* name : kFrameStats) {
    SCOPED_TRACE(name);
    const std::vector<double> column = out.read_doubles(std::string("/stats/frames/") + name);
    const std::vector<double> reference = base_out.read_doubles(std::string("/stats/frames/") + name);
    for (std::size_t f = 0; f < column.size(); ++f) {
      ASSERT_TRUE(std::isfinite(column[f])) << "frame " << f;
      if (!is_bad[f]) {
        ASSERT_EQ(column[f], reference[f]) << "frame " << f;
      }
    }
  }
  for (const char* name : {"/stats/clips/energy_before", "/stats/clips/energy_after",
                           "/stats/clips/max_penetration_before", "/stats/clips/max_penetration_after"}) {
    SCOPED_TRACE(name);
    for (const double v : out.read_doubles(name)) EXPECT_TRUE(std::isfinite(v));
  }
  const std::string summary = read_bytes(json);
  EXPECT_EQ(summary.find("nan"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("inf"), std::string::npos) << summary;
}

// check reports the same statuses and writes nothing but statistics
TEST_F(InvalidFrames, CheckMarksTheSameFramesInvalid) {
  const std::string input = (dir_ / "bad.h5").string();
  write_bytes(input, read_bytes(base_));
  const int frames[] = {3, 40, 41, 127};
  {
    H5Edit f(input);
    std::vector<float> rotation = f.read_floats("/frames/local_rotation");
    const std::size_t joints = f.dims("/frames/local_rotation")[1];
    for (const int frame : frames) rotation[static_cast<std::size_t>(frame) * joints * 4 + 6] = std::nanf("");
    f.write_floats("/frames/local_rotation", rotation);
  }
  const std::string stats = (dir_ / "check.h5").string();
  const ProcessResult r = run_declash({"check", input, "--frames-out", stats, "-q"});
  ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  const H5Edit out(stats, false);
  const std::vector<double> status = out.read_doubles("/stats/frames/status");
  const std::vector<double> energy = out.read_doubles("/stats/frames/energy_before");
  int invalid = 0;
  for (std::size_t f = 0; f < status.size(); ++f) {
    invalid += static_cast<int>(status[f]) == kInvalid;
    EXPECT_TRUE(std::isfinite(energy[f])) << "frame " << f;
  }
  EXPECT_EQ(invalid, 4);
  for (const int frame : frames) EXPECT_EQ(static_cast<int>(status[static_cast<std::size_t>(frame)]), kInvalid);
}

// A file of nothing but invalid frames: every frame invalid, statistics finite, exit 0.
TEST_F(InvalidFrames, AllFramesInvalidStillGivesFiniteStatistics) {
  const std::string input = (dir_ / "all-nan.h5").string();
  write_bytes(input, read_bytes(base_));
  {
    H5Edit f(input);
    std::vector<float> rotation = f.read_floats("/frames/local_rotation");
    std::fill(rotation.begin(), rotation.end(), std::numeric_limits<float>::quiet_NaN());
    f.write_floats("/frames/local_rotation", rotation);
  }
  const std::string output = (dir_ / "all-nan-out.h5").string();
  const ProcessResult r = run_declash({"repair", input, "-o", output, "-q"});
  ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  const H5Edit out(output, false);
  for (const double s : out.read_doubles("/stats/frames/status")) EXPECT_EQ(static_cast<int>(s), kInvalid);
  for (const char* name : {"/stats/clips/energy_before", "/stats/clips/energy_after",
                           "/stats/clips/max_penetration_before", "/stats/clips/max_penetration_after"})
    for (const double v : out.read_doubles(name)) EXPECT_TRUE(std::isfinite(v)) << name;
}

}  // namespace
}  // namespace declash::reliability
