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
