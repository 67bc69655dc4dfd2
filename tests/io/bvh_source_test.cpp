// The source layout of imported BVH files (io/bvh_source.hpp): an unchanged clip comes back as its own
// text byte for byte, and a changed one keeps the hierarchy and the untouched frames' lines while the
// changed joints' new values, in their own channels and rotation order, reproduce the changed motion
// (checked against the tests' independent BVH evaluator). Also the general Euler decomposition.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "io/bvh_import.hpp"
#include "io/bvh_reader.hpp"
#include "io/bvh_source.hpp"
#include "io/euler.hpp"
#include "tests/io/bvh_layout_rigs.hpp"
#include "tests/io/bvh_test_support.hpp"
#include "tests/support/temp_path.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;
using namespace bvh_test;

struct Imported {
  engine::MotionData data;
  BvhSourceSet layout;
};

Imported import_text(const std::string& text, const std::string& name) {
  const fs::path file = test_support::unique_temp_path("declash_bvh_source_" + name, ".bvh");
  std::ofstream(file, std::ios::binary) << text;
  Imported out;
  out.data = import_bvh({{file, name}}, centimeters(), nullptr, nullptr, &out.layout);
  fs::remove(file);
  return out;
}

std::string exported(const Imported& in) {
  std::ostringstream out;
  write_bvh_source_layout(out, in.layout, in.data.header, 0, in.data.frames);
  return out.str();
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// the clip of a one-clip dataset as a BvhClip, for clip_positions
BvhClip as_clip(const engine::MotionData& data) {
  BvhClip clip;
  clip.skeleton = data.header.skeleton;
  clip.num_frames = data.header.num_frames;
  clip.local_rotation = data.frames.local_rotation;
  clip.root_translation = data.frames.root_translation;
  return clip;
}

double angle_between(const float* a, const Eigen::Quaterniond& b) {
  const Eigen::Quaterniond qa(a[0], a[1], a[2], a[3]);
  return qa.normalized().angularDistance(b.normalized());
}

TEST(BvhSourceEuler, EverySixOrdersDecomposesToTheAnglesNearestTheHint) {
  const Axis orders[6][3] = {{Axis::x, Axis::y, Axis::z}, {Axis::x, Axis::z, Axis::y}, {Axis::y, Axis::x, Axis::z},
                             {Axis::y, Axis::z, Axis::x}, {Axis::z, Axis::x, Axis::y}, {Axis::z, Axis::y, Axis::x}};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> any(-179.0, 179.0), middle(-89.0, 89.0), turn(-1.0, 1.0);
  for (const auto& axes : orders) {
    for (int trial = 0; trial < 200; ++trial) {
      const double a[3] = {any(rng), middle(rng), any(rng)};
      const Eigen::Quaterniond q = compose_euler_degrees(axes, a, 3);
      // a hint a few degrees off and a whole turn away: the same angles a turn away come back
      const Eigen::Vector3d hint(a[0] + 360.0 + 3 * turn(rng), a[1] + 2 * turn(rng), a[2] - 360.0 + 3 * turn(rng));
      const Eigen::Vector3d got = decompose_euler_degrees(q, axes, hint);
      EXPECT_NEAR(got[0], a[0] + 360.0, 1e-7);
      EXPECT_NEAR(got[1], a[1], 1e-7);
      EXPECT_NEAR(got[2], a[2] - 360.0, 1e-7);
      // the other solution when the hint is near it: (a + 180, 180 - b, c + 180), the same rotation
      const Eigen::Vector3d other(a[0] + 180.0, 180.0 - a[1], a[2] + 180.0);
      const Eigen::Vector3d got2 = decompose_euler_degrees(q, axes, other);
      EXPECT_LT((got2 - other).norm(), 1e-6);
    }
    // gimbal lock: the middle angle at +-90; any answer must be the same rotation
    for (const double middle_angle : {90.0, -90.0}) {
      const double a[3] = {30.0, middle_angle, -50.0};
      const Eigen::Quaterniond q = compose_euler_degrees(axes, a, 3);
      const Eigen::Vector3d got = decompose_euler_degrees(q, axes, Eigen::Vector3d(0, 0, 0));
      const double back[3] = {got[0], got[1], got[2]};
      EXPECT_LT(q.angularDistance(compose_euler_degrees(axes, back, 3)), 1e-7);
    }
  }
}

TEST(BvhSource, UnchangedClipsOfEveryLayoutComeBackByteForByte) {
  for (const bvh_layouts::Rig& rig : bvh_layouts::layout_rigs()) {
    SCOPED_TRACE(rig.name);
    const Imported in = import_text(rig.text, rig.name);
    EXPECT_EQ(exported(in), rig.text);
  }
}

TEST(BvhSource, ChangedJointsAreWrittenInTheirOwnChannelsAndTheRestAsWritten) {
  std::mt19937 rng(11);
  std::normal_distribution<double> small(0.0, 0.3);
  for (const bvh_layouts::Rig& rig : bvh_layouts::layout_rigs()) {
    SCOPED_TRACE(rig.name);
    Imported in = import_text(rig.text, rig.name);
    const int joints = in.data.header.num_joints();
    const std::vector<int> changed_frames = {1, 4, 5};
    // turn every joint of those frames a little (the root included, which a repair never does, so the
    // promoted root's unfolding is tested too), and move the root
    for (const int f : changed_frames) {
      for (int j = 0; j < joints; ++j) {
        // an End Site's rotation moves nothing and has no channels to write it in
        const std::string& name = in.data.header.skeleton.joint_name[static_cast<std::size_t>(j)];
        if (name.size() > 4 && name.compare(name.size() - 4, 4, "_end") == 0) continue;
        float* q = &in.data.frames.local_rotation[(static_cast<std::size_t>(f) * joints + j) * 4];
        const Eigen::Quaterniond turn(Eigen::AngleAxisd(small(rng), Eigen::Vector3d(small(rng), 1.0, small(rng)).normalized()));
        const Eigen::Quaterniond moved = (Eigen::Quaterniond(q[0], q[1], q[2], q[3]) * turn).normalized();
        q[0] = static_cast<float>(moved.w());
        q[1] = static_cast<float>(moved.x());
        q[2] = static_cast<float>(moved.y());
        q[3] = static_cast<float>(moved.z());
      }
      // (the rig whose root has no position channels keeps its root where its OFFSET puts it)
      if (rig.name != "root_not_hip_zyx") in.data.frames.root_translation[static_cast<std::size_t>(f) * 3 + 1] += 0.05f;
    }
    const std::string text = exported(in);
    // the hierarchy and MOTION header as written; the lines of untouched frames as written
    ASSERT_EQ(text.substr(0, in.layout.hierarchy[0].size()), in.layout.hierarchy[0]);
    const std::vector<std::string> source = lines_of(rig.text), got = lines_of(text);
    ASSERT_EQ(got.size(), source.size());
    const std::size_t first_frame = source.size() - in.data.header.num_frames;
    for (std::size_t l = 0; l < source.size(); ++l) {
      const bool changed = l >= first_frame && std::find(changed_frames.begin(), changed_frames.end(),
                                                         static_cast<int>(l - first_frame)) != changed_frames.end();
      if (changed) EXPECT_NE(got[l], source[l]) << "line " << l;
      else EXPECT_EQ(got[l], source[l]) << "line " << l;
    }
    // read back: the rotations are the changed ones (to the 4+ decimals written), and so are the positions
    // an independent evaluation of the written text gives
    const BvhClip back = convert_bvh(parse_bvh(text, rig.name), centimeters());
    ASSERT_EQ(back.skeleton.joint_name, in.data.header.skeleton.joint_name);
    for (std::size_t i = 0; i < back.local_rotation.size(); i += 4) {
      const float* want = &in.data.frames.local_rotation[i];
      const Eigen::Quaterniond got_q(back.local_rotation[i], back.local_rotation[i + 1], back.local_rotation[i + 2],
                                     back.local_rotation[i + 3]);
      ASSERT_LT(angle_between(want, got_q), 1e-5) << "quaternion " << i / 4;
    }
    for (std::size_t i = 0; i < back.root_translation.size(); ++i)
      ASSERT_NEAR(back.root_translation[i], in.data.frames.root_translation[i], 1e-5) << i;
    EXPECT_LT(max_position_error(direct_positions(text, 0.01), clip_positions(as_clip(in.data))), 1e-5);
  }
}

TEST(BvhSource, HierarchiesAreSharedAndFramesFollowTheirClips) {
  BvhSourceSet set;
  for (int k = 0; k < 3; ++k) {
    BvhSourceText text;
    text.hierarchy = k == 2 ? "other" : "same";
    text.motion_header = "M" + std::to_string(k);
    text.frame_text = std::to_string(k) + "a\n" + std::to_string(k) + "b\n";
    set.add(std::move(text), "f" + std::to_string(k));
  }
  EXPECT_EQ(set.hierarchy, (std::vector<std::string>{"same", "other"}));
  EXPECT_EQ(set.clip_hierarchy, (std::vector<std::int32_t>{0, 0, 1}));
  EXPECT_EQ(set.frame_text, "0a\n0b\n1a\n1b\n2a\n2b\n");
  ASSERT_EQ(set.frames(), 6u);
  EXPECT_EQ(set.frame_line(0), "0a");
  EXPECT_EQ(set.frame_line(3), "1b");
  EXPECT_EQ(set.frame_line(5), "2b");
  EXPECT_EQ(set.file, (std::vector<std::string>{"f0", "f1", "f2"}));
}

TEST(BvhSource, SourceTextSkipsBlankLinesAndKeepsCarriageReturns) {
  const std::string text = "HIERARCHY\r\nROOT a\r\n{\r\n OFFSET 0 0 0\r\n CHANNELS 1 Xrotation\r\n}\r\nMOTION\r\n"
                           "Frames: 2\r\nFrame Time: 0.1\r\n\r\n1.5\r\n  \r\n2.5";
  const BvhDocument doc = parse_bvh(text, "t");
  const BvhSourceText cut = source_text(text, doc);
  EXPECT_EQ(cut.hierarchy, "HIERARCHY\r\nROOT a\r\n{\r\n OFFSET 0 0 0\r\n CHANNELS 1 Xrotation\r\n}\r\n");
  EXPECT_EQ(cut.motion_header, "MOTION\r\nFrames: 2\r\nFrame Time: 0.1\r\n");
  EXPECT_EQ(cut.frame_text, "1.5\r\n2.5\n");
}

}  // namespace
}  // namespace declash::io
