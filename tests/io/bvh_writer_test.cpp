// Tests of io/bvh_writer (and the ZYX decomposition of io/euler it relies on): what is written reads
// back to the same global joint positions, End Sites, units, per-clip offsets, and clear errors.

#include "io/bvh_writer.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <random>
#include <sstream>

#include "engine/scalar_reference.hpp"
#include "io/bvh_reader.hpp"
#include "io/error.hpp"
#include "io/euler.hpp"
#include "tests/support/temp_path.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;

// a random dataset: random tree (parents first, depth-first order as BVH writes it), random unit
// quaternions, a "<parent>_end" leaf with identity rotation under every other leaf
engine::MotionData random_data(std::uint32_t seed, int joints, int frames, int clips = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_real_distribution<float> offset(-0.3f, 0.3f);
  engine::MotionData d;
  auto& s = d.header.skeleton;
  // a chain of chains keeps the depth-first order equal to the index order
  for (int j = 0; j < joints; ++j) {
    const bool leaf_end = j > 0 && j % 5 == 4;
    s.joint_parent.push_back(j == 0 ? -1 : (j % 5 == 0 ? 0 : j - 1));
    s.joint_name.push_back(leaf_end ? s.joint_name[j - 1] + "_end" : "J" + std::to_string(j));
    for (int k = 0; k < 3; ++k) s.joint_offset.push_back(offset(rng));
  }
  for (int c = 0; c < clips; ++c) {
    d.header.clips.push_back({"clip" + std::to_string(c), d.header.num_frames, frames, 30.0f + float(c)});
    d.header.num_frames += frames;
  }
  d.frames.resize(d.header.num_frames, joints);
  for (std::int64_t f = 0; f < d.header.num_frames; ++f) {
    for (int j = 0; j < joints; ++j) {
      Eigen::Quaternionf q(normal(rng), normal(rng), normal(rng), normal(rng));
      if (s.joint_name[j].ends_with("_end")) q = Eigen::Quaternionf::Identity();
      q.normalize();
      float* out = &d.frames.local_rotation[(static_cast<std::size_t>(f) * joints + j) * 4];
      out[0] = q.w(), out[1] = q.x(), out[2] = q.y(), out[3] = q.z();
    }
    for (int k = 0; k < 3; ++k) d.frames.root_translation[static_cast<std::size_t>(f) * 3 + k] = 3.0f * normal(rng);
  }
  return d;
}

// global positions [frame][joint] of clip k through the engine's scalar FK, in double
std::vector<std::vector<Eigen::Vector3d>> positions(const engine::MotionHeader& h, const engine::FrameBlock& frames,
                                                    std::size_t k) {
  engine::Skeleton skel;
  skel.num_joints = h.num_joints();
  skel.joint_parent = h.skeleton.joint_parent;
  skel.joint_offset = h.skeleton.joint_offset;
  const std::size_t n = static_cast<std::size_t>(skel.num_joints);
  if (!h.clip_joint_offset.empty())
    skel.joint_offset.assign(h.clip_joint_offset.begin() + static_cast<std::ptrdiff_t>(k * n * 3),
                             h.clip_joint_offset.begin() + static_cast<std::ptrdiff_t>((k + 1) * n * 3));
  std::vector<std::vector<Eigen::Vector3d>> out;
  std::vector<engine::scalar::Quat<double>> q(n), wq(n);
  std::vector<engine::scalar::Vec3<double>> x(n);
  for (std::int64_t f = h.clips[k].start; f < h.clips[k].start + h.clips[k].length; ++f) {
    const std::size_t row = static_cast<std::size_t>(f - frames.begin);
    for (std::size_t j = 0; j < n; ++j) {
      const float* v = &frames.local_rotation[(row * n + j) * 4];
      q[j] = engine::scalar::Quat<double>(v[0], v[1], v[2], v[3]);
    }
    const float* t = &frames.root_translation[row * 3];
    engine::scalar::forward_kinematics<double>(skel, q.data(), {t[0], t[1], t[2]}, x.data(), wq.data());
    out.emplace_back(x.begin(), x.end());
  }
  return out;
}

double max_error(const std::vector<std::vector<Eigen::Vector3d>>& a, const std::vector<std::vector<Eigen::Vector3d>>& b) {
  if (a.size() != b.size()) return 1e30;
  double worst = 0.0;
  for (std::size_t f = 0; f < a.size(); ++f)
    for (std::size_t j = 0; j < a[f].size(); ++j) worst = std::max(worst, (a[f][j] - b[f][j]).norm());
  return worst;
}

std::string bvh_of(const engine::MotionData& d, std::size_t clip, const LengthUnit& unit = centimeters()) {
  std::ostringstream out;
  write_bvh(out, d.header, clip, d.frames, unit);
  return out.str();
}

// the text back as a one-clip dataset
engine::MotionData reread(const std::string& text, const LengthUnit& unit = centimeters()) {
  const BvhClip c = convert_bvh(parse_bvh(text, "written.bvh"), unit);
  engine::MotionData d;
  d.header.skeleton = c.skeleton;
  d.header.clips.push_back({"clip", 0, c.num_frames, c.fps});
  d.header.num_frames = c.num_frames;
  d.frames.count = c.num_frames;
  d.frames.local_rotation = c.local_rotation;
  d.frames.root_translation = c.root_translation;
  return d;
}

TEST(Euler, ZyxDecompositionRecomposesToTheSameRotation) {
  std::mt19937 rng(11);
  SCOPED_TRACE("seed 11");
  std::normal_distribution<double> normal;
  std::vector<Eigen::Quaterniond> cases;
  for (int k = 0; k < 500; ++k) cases.push_back(Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized());
  // gimbal lock (y = +-90 degrees) and the identity
  const Axis zyx[3] = {Axis::z, Axis::y, Axis::x};
  for (double y : {90.0, -90.0, 89.9999, 0.0})
    for (double zx : {-170.0, 0.0, 35.0}) {
      const double angles[3] = {zx, y, 40.0 - zx};
      cases.push_back(compose_euler_degrees(zyx, angles, 3));
    }
  for (const Eigen::Quaterniond& q : cases) {
    const Eigen::Vector3d a = decompose_zyx_degrees(q);
    const double angles[3] = {a[0], a[1], a[2]};
    const Eigen::Quaterniond back = compose_euler_degrees(zyx, angles, 3);
    EXPECT_NEAR(std::abs(back.dot(q)), 1.0, 1e-12);  // q and -q are the same rotation
    EXPECT_LE(std::abs(a[1]), 90.0);
  }
}

TEST(BvhWriter, MotionDataToBvhAndBackKeepsGlobalPositions) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const engine::MotionData d = random_data(seed, 17, 20);
    const std::string text = bvh_of(d, 0);
    const engine::MotionData back = reread(text);
    EXPECT_EQ(back.header.skeleton.joint_name, d.header.skeleton.joint_name);
    EXPECT_EQ(back.header.skeleton.joint_parent, d.header.skeleton.joint_parent);
    EXPECT_EQ(back.header.clips[0].fps, 30.0f);
    EXPECT_LT(max_error(positions(d.header, d.frames, 0), positions(back.header, back.frames, 0)), 1e-5);
    // a second trip changes nothing that matters either
    const engine::MotionData again = reread(bvh_of(back, 0));
    EXPECT_LT(max_error(positions(d.header, d.frames, 0), positions(again.header, again.frames, 0)), 1e-5);
  }
}

TEST(BvhWriter, WritesTheFixedChannelLayoutAndEndSites) {
  engine::MotionData d = random_data(3, 10, 2);
  // J4_end... is J3_end under J3: identity leaf, an End Site; J9 (a leaf "J8_end") gets a rotation
  d.frames.local_rotation[(1 * 10 + 9) * 4 + 1] = 0.5f;
  const std::string text = bvh_of(d, 0);
  EXPECT_NE(text.find("CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"), std::string::npos);
  EXPECT_NE(text.find("JOINT J1\n\t{\n\t\tOFFSET"), std::string::npos) << text;
  EXPECT_NE(text.find("CHANNELS 3 Zrotation Yrotation Xrotation\n"), std::string::npos);
  EXPECT_NE(text.find("End Site"), std::string::npos);
  EXPECT_EQ(text.find("JOINT J3_end"), std::string::npos);
  EXPECT_NE(text.find("JOINT J8_end"), std::string::npos);  // not identity: kept as a joint with channels
  EXPECT_NE(text.find("Frame Time: 0.0333333333\n"), std::string::npos);
}

TEST(BvhWriter, WritesLengthsInTheRequestedUnit) {
  const engine::MotionData d = random_data(4, 6, 3);
  for (const char* name : {"cm", "m", "mm", "in", "0.056"}) {
    SCOPED_TRACE(name);
    const LengthUnit unit = *parse_length_unit(name);
    const BvhDocument doc = parse_bvh(bvh_of(d, 0, unit), "written.bvh");
    // J1's OFFSET in file units, and the first frame's root position
    EXPECT_NEAR(doc.joints[1].offset[0], static_cast<double>(d.header.skeleton.joint_offset[3]) / unit.meters_per_unit,
                1e-6 / unit.meters_per_unit);
    EXPECT_NEAR(doc.values[0], static_cast<double>(d.frames.root_translation[0]) / unit.meters_per_unit, 1e-6 / unit.meters_per_unit);
    const engine::MotionData back = reread(bvh_of(d, 0, unit), unit);
    EXPECT_LT(max_error(positions(d.header, d.frames, 0), positions(back.header, back.frames, 0)), 1e-5);
  }
}

TEST(BvhWriter, UsesPerClipOffsetsAndEachClipsFrames) {
  engine::MotionData d = random_data(5, 8, 4, 3);
  const std::size_t per_clip = 8 * 3;
  for (std::size_t c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < per_clip; ++k)
      d.header.clip_joint_offset.push_back(d.header.skeleton.joint_offset[k] * (1.0f + 0.25f * float(c)));
  for (std::size_t c = 0; c < 3; ++c) {
    SCOPED_TRACE("clip " + std::to_string(c));
    const engine::MotionData back = reread(bvh_of(d, c));
    EXPECT_EQ(back.header.clips[0].fps, 30.0f + float(c));
    EXPECT_LT(max_error(positions(d.header, d.frames, c), positions(back.header, back.frames, 0)), 1e-5);
  }
}

TEST(BvhWriter, WritesSkeletonsThousandsOfJointsDeep) {
  engine::MotionData d = random_data(6, 1, 1);
  constexpr int kDepth = 20000;
  for (int j = 1; j < kDepth; ++j) {
    d.header.skeleton.joint_parent.push_back(j - 1);
    d.header.skeleton.joint_name.push_back("J" + std::to_string(j));
    for (float v : {0.0f, 0.01f, 0.0f}) d.header.skeleton.joint_offset.push_back(v);
  }
  d.frames.local_rotation.assign(kDepth * 4, 0.0f);
  for (int j = 0; j < kDepth; ++j) d.frames.local_rotation[4 * j] = 1.0f;
  const engine::MotionData back = reread(bvh_of(d, 0));
  EXPECT_EQ(back.header.skeleton.joint_parent, d.header.skeleton.joint_parent);
}

TEST(BvhWriter, RejectsWhatCannotBeWritten) {
  const engine::MotionData good = random_data(7, 6, 3, 2);
  auto expect_error = [](const engine::MotionData& d, std::size_t clip, const std::string& expect) {
    try {
      bvh_of(d, clip);
      ADD_FAILURE() << "expected io::Error for " << expect;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_data);
      EXPECT_NE(std::string(e.what()).find(expect), std::string::npos) << e.what();
    }
  };
  expect_error(good, 2, "clip 2 out of range");
  engine::MotionData d = good;
  d.frames.count = 4;
  expect_error(d, 1, "clip 'clip1' spans frames [3, 6) but the frames given hold [0, 4)");
  d = good;
  d.frames.local_rotation[(4 * 6 + 2) * 4] = std::numeric_limits<float>::quiet_NaN();
  expect_error(d, 1, "frame 1 joint 2 (J2): quaternion is zero or not finite");
  d = good;
  d.header.clips[0].fps = 0.0f;
  expect_error(d, 0, "fps");
  d = good;
  d.header.skeleton.joint_parent[3] = 5;
  expect_error(d, 0, "invalid skeleton");
}

TEST(BvhWriter, WritesEveryClipToItsOwnFile) {
  const engine::MotionData d = random_data(8, 7, 5, 3);
  const fs::path folder = test_support::unique_temp_path("declash_bvh_writer_test");
  fs::remove_all(folder);
  const std::vector<fs::path> files = write_bvh_clips(folder, d);
  ASSERT_EQ(files.size(), 3u);
  for (std::size_t c = 0; c < 3; ++c) {
    SCOPED_TRACE(files[c].string());
    EXPECT_EQ(files[c].filename(), "clip" + std::to_string(c) + ".bvh");
    const engine::MotionData back = reread(read_text_file(files[c]));
    EXPECT_LT(max_error(positions(d.header, d.frames, c), positions(back.header, back.frames, 0)), 1e-5);
  }
  EXPECT_FALSE(fs::exists(files[0].string() + ".tmp"));
  fs::remove_all(folder);
}

}  // namespace
}  // namespace declash::io
