// The write stage's last check (engine/pipeline/written_frames.hpp): it refuses what a valid frame must
// never become, and extreme but valid poses run through the whole pipeline never become it.
#include "engine/pipeline/written_frames.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "tests/pipeline/pipeline_fixtures.hpp"

namespace declash::engine {
namespace {

constexpr int kJoints = 3;

// three identity frames of kJoints joints and their stats
struct Written {
  FrameBlock block;
  std::vector<FrameStats> stats = std::vector<FrameStats>(3);
  Written() {
    block.begin = 100;
    block.resize(3, kJoints);
    for (std::size_t i = 0; i < block.local_rotation.size(); ++i) block.local_rotation[i] = i % 4 == 0 ? 1.0f : 0.0f;
  }
  float* joint(int frame, int j) { return &block.local_rotation[static_cast<std::size_t>((frame * kJoints + j) * 4)]; }
};

std::string refusal(const Written& w, const Params& params) {
  try {
    check_written_frames(w.block, w.stats, params);
  } catch (const std::logic_error& e) {
    return e.what();
  }
  return "";
}

TEST(WrittenFrames, CheckRefusesNonFiniteOrNonUnitValuesInValidFrames) {
  const Params params;
  EXPECT_EQ(refusal(Written{}, params), "");
  {
    Written w;
    w.joint(1, 2)[3] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_NE(refusal(w, params).find("frame 101"), std::string::npos) << refusal(w, params);
    EXPECT_NE(refusal(w, params).find("joint 2"), std::string::npos);
    // an invalid frame is passed through as it came, NaN and all
    w.stats[1].status = FrameStatus::invalid;
    EXPECT_EQ(refusal(w, params), "");
  }
  {
    Written w;
    w.joint(2, 1)[0] = 1.0f + 2.0f * params.quat_norm_tolerance;  // outside the validity band
    EXPECT_NE(refusal(w, params).find("frame 102"), std::string::npos);
    w.joint(2, 1)[0] = 1.0f + 0.5f * params.quat_norm_tolerance;  // inside it, as the input validation accepts
    EXPECT_EQ(refusal(w, params), "");
  }
  {
    Written w;
    w.joint(0, 0)[0] = 0.0f;  // zero quaternion: refused even where renormalisation is allowed
    Params renormalize = params;
    renormalize.renormalize = true;
    EXPECT_NE(refusal(w, renormalize), "");
    w.joint(0, 0)[0] = 3.0f;  // far from unit, but what --renormalize accepts on input
    EXPECT_EQ(refusal(w, renormalize), "");
    EXPECT_NE(refusal(w, params), "");
  }
  {
    Written w;
    w.block.root_translation[4] = std::numeric_limits<float>::infinity();
    EXPECT_NE(refusal(w, params).find("root translation"), std::string::npos);
  }
}

// the check's branch-free pass against the plain rule of the header, value by value: random frames with
// special values (NaN, infinities, zeros, huge and tiny components, the band's edges) in either mode
bool plain_rule_accepts(const Written& w, int frame, const Params& params) {
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(w.block.root_translation[static_cast<std::size_t>(frame * 3 + c)])) return false;
  const float low = 1.0f - params.quat_norm_tolerance, high = 1.0f + params.quat_norm_tolerance;
  for (int j = 0; j < kJoints; ++j) {
    const float* q = &w.block.local_rotation[static_cast<std::size_t>((frame * kJoints + j) * 4)];
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(q[c])) return false;
    const float norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (params.renormalize ? !(norm > 0.0f && std::isfinite(norm)) : !(norm >= low && norm <= high)) return false;
  }
  return true;
}

TEST(WrittenFrames, CheckAcceptsExactlyWhatThePlainRuleAccepts) {
  const float tol = Params{}.quat_norm_tolerance;
  const float special[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity(), 0.0f, -0.0f, 1e-30f, 1e-20f, 3e19f, 2e38f,
                           std::numeric_limits<float>::denorm_min(), 1.0f - tol, 1.0f + tol,
                           std::nextafter(1.0f + tol, 2.0f), std::nextafter(1.0f - tol, 0.0f), 5.0f, -1.0f};
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(std::size(special)) - 1), coin(0, 7);
  int refused = 0, accepted = 0;
  for (int round = 0; round < 4000; ++round) {
    Written w;  // one frame of the three is disturbed: the other two stay identity
    const int frame = round % 3;
    for (int j = 0; j < kJoints; ++j)
      if (coin(rng) == 0) w.joint(frame, j)[coin(rng) % 4] = special[pick(rng)];
    if (coin(rng) == 0) w.block.root_translation[static_cast<std::size_t>(frame * 3 + coin(rng) % 3)] = special[pick(rng)];
    for (const bool renormalize : {false, true}) {
      Params params;
      params.renormalize = renormalize;
      const bool expected = plain_rule_accepts(w, frame, params);
      const std::string got = refusal(w, params);
      EXPECT_EQ(got.empty(), expected) << "round " << round << (renormalize ? " (renormalize): " : ": ") << got;
      if (!expected) {
        EXPECT_NE(got.find("frame " + std::to_string(100 + frame)), std::string::npos) << got;
      }
      (expected ? accepted : refused) += 1;
    }
  }
  EXPECT_GT(refused, 1000);  // both outcomes were exercised
  EXPECT_GT(accepted, 1000);
}

// valid poses at the edges of what the engine sees: q and -q, the band's edges, half turns, subnormal
// components, every joint folded at random (deep collisions), large root translations
MotionData extreme_poses(std::uint64_t seed, bool outside_band) {
  MotionData data = fixtures::generated(1536, 3, 0.5, datasets::SkeletonKind::smpl24, seed);
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<float> normal;
  const float tol = Params{}.quat_norm_tolerance;
  const std::size_t joints = static_cast<std::size_t>(data.header.num_joints());
  for (std::size_t f = 0; f < static_cast<std::size_t>(data.header.num_frames); ++f) {
    const int kind = static_cast<int>(f / 7 % 6);
    for (std::size_t j = 0; j < joints; ++j) {
      float* q = &data.frames.local_rotation[(f * joints + j) * 4];
      switch (kind) {
        case 0:  // the same rotation with the opposite sign
          for (int c = 0; c < 4; ++c) q[c] = -q[c];
          break;
        case 1: {  // norm at the validity band's edge (or beyond it, for --renormalize)
          const float scale = outside_band ? (j % 2 ? 7.0f : 0.01f) : (j % 2 ? 1.0f + 0.99f * tol : 1.0f - 0.99f * tol);
          for (int c = 0; c < 4; ++c) q[c] *= scale;
          break;
        }
        case 2:  // a half turn about a random axis
          q[0] = 0.0f;
          q[1] = normal(rng), q[2] = normal(rng), q[3] = normal(rng);
          break;
        case 3:  // identity with subnormal components
          q[0] = 1.0f;
          q[1] = 1e-40f, q[2] = -1e-41f, q[3] = std::numeric_limits<float>::denorm_min();
          break;
        case 4:  // a uniformly random rotation: deep, many-pair collisions
          for (int c = 0; c < 4; ++c) q[c] = normal(rng);
          break;
        default:  // the generated pose
          break;
      }
      if (kind == 2 || kind == 4) {
        const float n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int c = 0; c < 4; ++c) q[c] /= n;
      }
    }
    for (int c = 0; c < 3; ++c) data.frames.root_translation[f * 3 + static_cast<std::size_t>(c)] += 1e6f;
  }
  return data;
}

TEST(WrittenFrames, ExtremeValidPosesAreNeverWrittenNonFiniteOrNonUnit) {
  for (const Method method : {Method::seed, Method::separate}) {
    for (const bool renormalize : {false, true}) {
      const std::uint64_t seed = 31;
      SCOPED_TRACE(std::string(method_name(method)) + (renormalize ? " --renormalize" : "") + ", seed 31");
      Params params;
      params.method = method;
      params.renormalize = renormalize;
      const MotionData data = extreme_poses(seed, renormalize);
      fixtures::PipelineRun run;
      // the write stage's own check would throw (an internal error) on the first bad frame
      ASSERT_NO_THROW(run = fixtures::run_all(data, true, 2, 64, 512, 128, params));
      const std::size_t joints = static_cast<std::size_t>(data.header.num_joints());
      int invalid = 0, repaired = 0;
      for (std::size_t f = 0; f < run.sink.frame_stats.size(); ++f) {
        const FrameStats& s = run.sink.frame_stats[f];
        invalid += s.status == FrameStatus::invalid;
        repaired += s.status == FrameStatus::repaired;
        if (s.status == FrameStatus::invalid) continue;
        for (std::size_t j = 0; j < joints; ++j) {
          const float* q = &run.sink.rotations[(f * joints + j) * 4];
          double n2 = 0.0;
          for (int c = 0; c < 4; ++c) n2 += double(q[c]) * double(q[c]);
          const double n = std::sqrt(n2);
          ASSERT_TRUE(std::isfinite(n)) << "frame " << f << " joint " << j;
          if (!renormalize) {
            ASSERT_NEAR(n, 1.0, double(params.quat_norm_tolerance)) << "frame " << f << " joint " << j;
          } else {
            ASSERT_GT(n, 0.0) << "frame " << f << " joint " << j;
          }
        }
      }
      // every pose above is valid on input (renormalisable where outside the band)
      EXPECT_EQ(invalid, 0);
      EXPECT_GT(repaired, 300);
    }
  }
}

}  // namespace
}  // namespace declash::engine
