// A rig built here with the helper and facial bones of game and DCC rigs (forearm twist bones, a jaw with
// teeth and tongue, eyes and eyelids, upper teeth) on the generated 24-joint motion: the jaw opens and closes, the
// twist bones roll, the eyes look about under their lids, and everything rigid to the head stays rigid. With the defaults
// (rest-overlap, degenerate and rigid rules) no frame is flagged whose only contacts are between pairs
// those rules exclude, such frames exist (the test is not vacuous), and every frame the 24-joint corpus
// flags is still flagged: the helpers hide no collision of the body.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "datasets/generator.hpp"
#include "tests/pipeline/rig_model.hpp"

namespace declash::engine {
namespace {

struct Helper {
  const char* name;
  const char* parent;
  float x, y, z;  // rest offset in the parent's frame, meters
};

// offsets in the SMPL-like skeleton's frames (y up, z forward); the twist bones sit halfway down the forearm
const Helper kHelpers[] = {
    {"L_ForeArmTwist", "L_Elbow", 0, 0, 0},  // offset set from the wrist below
    {"R_ForeArmTwist", "R_Elbow", 0, 0, 0},
    {"Jaw", "Head", 0.0f, -0.03f, 0.05f},
    {"Teeth_Lower", "Jaw", 0.0f, -0.01f, 0.035f},
    {"Tongue", "Jaw", 0.0f, 0.0f, 0.025f},
    {"Teeth_Upper", "Head", 0.0f, -0.025f, 0.085f},
    {"L_Eye", "Head", 0.03f, 0.04f, 0.08f},
    {"R_Eye", "Head", -0.03f, 0.04f, 0.08f},
    {"L_Brow", "Head", 0.03f, 0.06f, 0.08f},
    {"R_Brow", "Head", -0.03f, 0.06f, 0.08f},
    // under the brow, against the eye (not its sibling): overlapping in every frame, rigidly
    {"L_EyeLid", "L_Brow", 0.0f, -0.015f, 0.002f},
    {"R_EyeLid", "R_Brow", 0.0f, -0.015f, 0.002f},
};

int index_of(const SkeletonSpec& s, const std::string& name) {
  for (std::size_t j = 0; j < s.joint_name.size(); ++j)
    if (s.joint_name[j] == name) return static_cast<int>(j);
  return -1;
}

MotionData generated(std::int64_t frames) {
  datasets::GeneratorOptions o;
  o.frames = frames;
  o.clips = 3;
  o.seed = 17;
  o.colliding_fraction = 0.3;
  datasets::GeneratedSource source(o);
  MotionData data;
  data.header = source.header();
  source.read(0, frames, data.frames);
  return data;
}

// the 24-joint motion with the helpers appended (parents come before children), animated
MotionData with_helpers(const MotionData& body) {
  MotionData rig = body;
  SkeletonSpec& s = rig.header.skeleton;
  const std::size_t j0 = s.joint_name.size();
  for (const Helper& h : kHelpers) {
    const int parent = index_of(s, h.parent);
    s.joint_name.emplace_back(h.name);
    s.joint_parent.push_back(parent);
    Eigen::Vector3f offset(h.x, h.y, h.z);
    if (std::string(h.name).find("Twist") != std::string::npos) {
      const int wrist = index_of(s, std::string(h.name).substr(0, 2) + "Wrist");
      offset = 0.5f * Eigen::Vector3f(s.joint_offset[3 * wrist], s.joint_offset[3 * wrist + 1], s.joint_offset[3 * wrist + 2]);
    }
    for (int c = 0; c < 3; ++c) s.joint_offset.push_back(offset[c]);
  }
  if (!s.joint_radius.empty()) s.joint_radius.resize(s.joint_name.size(), 0.0f);
  if (!s.bone_radius.empty()) s.bone_radius.resize(s.joint_name.size(), 0.0f);
  const std::size_t joints = s.joint_name.size(), old = j0;
  const auto frames = static_cast<std::size_t>(rig.header.num_frames);
  std::vector<float> rotation(frames * joints * 4);
  for (std::size_t f = 0; f < frames; ++f) {
    std::copy_n(body.frames.local_rotation.begin() + static_cast<std::ptrdiff_t>(f * old * 4), old * 4,
                rotation.begin() + static_cast<std::ptrdiff_t>(f * joints * 4));
    const double t = static_cast<double>(f);
    for (std::size_t k = 0; k < std::size(kHelpers); ++k) {
      const std::string name = kHelpers[k].name;
      Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
      if (name == "Jaw") q = Eigen::AngleAxisd(0.15 + 0.15 * std::sin(t / 9.0), Eigen::Vector3d::UnitX());
      if (name.find("Twist") != std::string::npos) {
        const int wrist = index_of(s, name.substr(0, 2) + "Wrist");
        const Eigen::Vector3d axis = Eigen::Vector3d(s.joint_offset[3 * wrist], s.joint_offset[3 * wrist + 1],
                                                     s.joint_offset[3 * wrist + 2]).normalized();
        q = Eigen::AngleAxisd(0.6 * std::sin(t / 13.0), axis);
      }
      if (name.find("Eye") != std::string::npos)
        q = Eigen::AngleAxisd(0.3 * std::sin(t / 7.0), Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(0.2 * std::cos(t / 11.0), Eigen::Vector3d::UnitX());
      float* out = &rotation[(f * joints + j0 + k) * 4];
      out[0] = static_cast<float>(q.w());
      out[1] = static_cast<float>(q.x());
      out[2] = static_cast<float>(q.y());
      out[3] = static_cast<float>(q.z());
    }
  }
  rig.frames.resize(rig.header.num_frames, static_cast<int>(joints));
  rig.frames.begin = 0;
  rig.frames.local_rotation = std::move(rotation);
  rig.frames.root_translation = body.frames.root_translation;
  return rig;
}

TEST(HelperBones, DefaultsFlagNoFrameWhoseOnlyContactsAreHelperOrFacialPairs) {
  const MotionData body = generated(3000);
  const MotionData rig = with_helpers(body);
  for (ShapeSource source : {ShapeSource::seed, ShapeSource::body}) {
    SCOPED_TRACE(shape_source_name(source));
    const std::int64_t only_excluded = frames_touching_only_excluded_pairs(rig, source);
    std::printf("[ helper bones ] %s: %lld sampled frames touch only excluded pairs\n", shape_source_name(source),
                static_cast<long long>(only_excluded));
    // the eyelids touch the eyes in every frame (with seed radii too); body radii also put the face bones
    // inside the head's shapes, which body shapes leave out as helpers
    EXPECT_GT(only_excluded, 100);
    // the body's collisions are all still found
    const std::vector<FrameStats> before = run(body, default_model(body, source), false);
    const std::vector<FrameStats> after = run(rig, default_model(rig, source), false);
    ASSERT_EQ(before.size(), after.size());
    std::int64_t flagged = 0;
    for (std::size_t f = 0; f < before.size(); ++f)
      if (before[f].before.total > 0.0f) {
        ++flagged;
        EXPECT_GT(after[f].before.total, 0.0f) << "frame " << f << " collides without the helpers, not with them";
      }
    EXPECT_GT(flagged, 300);
  }
}

}  // namespace
}  // namespace declash::engine
