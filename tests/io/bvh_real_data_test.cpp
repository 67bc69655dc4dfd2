// Tests on the real public BVH files under DECLASH_SHARED_DATA (bandai/, cmu/, pymo/, xia/; see their
// SOURCES.md): every file imports, its FK equals a direct evaluation of the file's text, and it
// survives BVH -> MotionData -> BVH -> MotionData. Skipped, with the reason, where the folder is absent.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>

#include "engine/scalar_reference.hpp"
#include "io/bvh_import.hpp"
#include "io/bvh_reader.hpp"
#include "io/bvh_writer.hpp"
#include "io/error.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;

// direct evaluator: global 4x4 transforms of every joint and End Site straight from the text,
// with rotations as matrix products in the listed channel order; no code shared with the reader
using Positions = std::map<std::string, std::vector<Eigen::Vector3d>>;  // name -> [frame], meters

Eigen::Matrix3d axis_matrix(char axis, double degrees) {
  const double a = degrees * 3.14159265358979323846 / 180.0, c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  if (axis == 'X') m << 1, 0, 0, 0, c, -s, 0, s, c;
  else if (axis == 'Y') m << c, 0, s, 0, 1, 0, -s, 0, c;
  else m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}

Positions direct_positions(const std::string& text, double meters_per_unit) {
  struct Node { std::string name; int parent; Eigen::Vector3d offset; std::vector<std::string> channels; };
  std::istringstream in(text);
  std::vector<Node> nodes;
  std::vector<int> open;
  std::string tok;
  while (in >> tok && tok != "MOTION") {
    if (tok == "ROOT" || tok == "JOINT") {
      Node n{"", open.empty() ? -1 : open.back(), Eigen::Vector3d::Zero(), {}};
      in >> n.name;
      nodes.push_back(n);
    } else if (tok == "End") {
      in >> tok;  // Site
      nodes.push_back(Node{nodes[open.back()].name + "_end", open.back(), Eigen::Vector3d::Zero(), {}});
    } else if (tok == "{") {
      open.push_back(static_cast<int>(nodes.size()) - 1);
    } else if (tok == "}") {
      open.pop_back();
    } else if (tok == "OFFSET") {
      in >> nodes[open.back()].offset[0] >> nodes[open.back()].offset[1] >> nodes[open.back()].offset[2];
    } else if (tok == "CHANNELS") {
      int n = 0;
      in >> n;
      for (int k = 0; k < n; ++k) {
        in >> tok;
        nodes[open.back()].channels.push_back(tok);
      }
    }
  }
  int frames = 0;
  in >> tok >> frames >> tok >> tok >> tok;  // Frames: N Frame Time: t
  Positions out;
  for (int f = 0; f < frames; ++f) {
    std::vector<Eigen::Matrix4d> world(nodes.size());
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      Eigen::Vector3d t = nodes[j].offset;
      bool has_position = false;
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (const std::string& c : nodes[j].channels) {
        double v = 0.0;
        in >> v;
        if (c.substr(1) == "position") {
          has_position = true;
          p[c[0] - 'X'] = v;
        } else {
          r = r * axis_matrix(c[0], v);
        }
      }
      if (has_position) t = p;
      Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
      local.topLeftCorner<3, 3>() = r;
      local.topRightCorner<3, 1>() = t;
      world[j] = nodes[j].parent < 0 ? local : Eigen::Matrix4d(world[nodes[j].parent] * local);
      out[nodes[j].name].push_back(world[j].topRightCorner<3, 1>() * meters_per_unit);
    }
  }
  return out;
}

// global positions of a converted clip through the engine's scalar FK
Positions clip_positions(const BvhClip& clip) {
  engine::Skeleton skel;
  skel.num_joints = static_cast<int>(clip.skeleton.joint_parent.size());
  skel.joint_parent = clip.skeleton.joint_parent;
  skel.joint_offset = clip.skeleton.joint_offset;
  const std::size_t n = static_cast<std::size_t>(skel.num_joints);
  Positions out;
  std::vector<engine::scalar::Quat<double>> q(n), world_q(n);
  std::vector<engine::scalar::Vec3<double>> x(n);
  for (std::int64_t f = 0; f < clip.num_frames; ++f) {
    for (std::size_t j = 0; j < n; ++j) {
      const float* v = &clip.local_rotation[(static_cast<std::size_t>(f) * n + j) * 4];
      q[j] = engine::scalar::Quat<double>(v[0], v[1], v[2], v[3]);
    }
    const float* t = &clip.root_translation[static_cast<std::size_t>(f) * 3];
    engine::scalar::forward_kinematics<double>(skel, q.data(), {t[0], t[1], t[2]}, x.data(), world_q.data());
    for (std::size_t j = 0; j < n; ++j) out[clip.skeleton.joint_name[j]].push_back(x[j]);
  }
  return out;
}

// largest distance between the same joint in the same frame; every clip joint must be in the reference
double max_position_error(const Positions& reference, const Positions& got) {
  double worst = 0.0;
  for (const auto& [name, frames] : got) {
    const auto it = reference.find(name);
    if (it == reference.end() || it->second.size() != frames.size()) return 1e30;
    for (std::size_t f = 0; f < frames.size(); ++f) worst = std::max(worst, (frames[f] - it->second[f]).norm());
  }
  return worst;
}

// the clip of one imported dataset, as a BvhClip for clip_positions
BvhClip clip_of(const engine::MotionData& data, std::size_t k) {
  BvhClip clip;
  const engine::ClipInfo& info = data.header.clips[k];
  const std::size_t joints = static_cast<std::size_t>(data.header.num_joints());
  clip.skeleton = data.header.skeleton;
  if (!data.header.clip_joint_offset.empty())
    clip.skeleton.joint_offset.assign(data.header.clip_joint_offset.begin() + static_cast<std::ptrdiff_t>(k * joints * 3),
                                      data.header.clip_joint_offset.begin() + static_cast<std::ptrdiff_t>((k + 1) * joints * 3));
  clip.num_frames = info.length;
  const auto rot = data.frames.local_rotation.begin() + static_cast<std::ptrdiff_t>(info.start) * static_cast<std::ptrdiff_t>(joints * 4);
  clip.local_rotation.assign(rot, rot + info.length * static_cast<std::ptrdiff_t>(joints * 4));
  const auto root = data.frames.root_translation.begin() + info.start * 3;
  clip.root_translation.assign(root, root + info.length * 3);
  return clip;
}

std::vector<fs::path> real_bvh_files() {
  std::vector<fs::path> files;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(DECLASH_SHARED_DATA, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->path().extension() == ".bvh") files.push_back(it->path());
  std::sort(files.begin(), files.end());
  return files;
}

// the unit each folder's files are in: CMU-derived files use about 0.056 m per unit (SOURCES.md), and
// PyMO's sample is in inches (its hand End Site is 3.9370 = 10 cm long, its hips 35.4 in = 0.9 m high)
LengthUnit unit_for(const fs::path& file) {
  const std::string folder = file.parent_path().filename().string();
  if (folder == "cmu" || folder == "xia") return *parse_length_unit("0.056");
  if (folder == "pymo") return *parse_length_unit("in");
  return centimeters();
}

class RealBvh : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::is_directory(DECLASH_SHARED_DATA)) GTEST_SKIP() << "no real data folder at " << DECLASH_SHARED_DATA;
    files_ = real_bvh_files();
    if (files_.empty()) GTEST_SKIP() << "no .bvh files under " << DECLASH_SHARED_DATA;
  }
  std::vector<fs::path> files_;
};

TEST_F(RealBvh, FkOfEveryFileMatchesDirectEvaluationOfItsText) {
  for (const fs::path& file : files_) {
    SCOPED_TRACE(file.string());
    const LengthUnit unit = unit_for(file);
    std::vector<std::string> warnings;
    const BvhClip clip = read_bvh(file, unit, &warnings);
    const std::string text = read_text_file(file);
    const Positions direct = direct_positions(text, unit.meters_per_unit);
    EXPECT_LT(max_position_error(direct, clip_positions(clip)), 1e-5);
    // nothing of the file is lost but the static ancestors folded into a promoted root
    EXPECT_EQ(clip_positions(clip).size() + clip.dropped_joints.size(), direct.size());
    EXPECT_TRUE(clip.height > kMinPlausibleHeight && clip.height < kMaxPlausibleHeight) << clip.height;
    for (const std::string& w : warnings) EXPECT_NE(w.find("stored root"), std::string::npos) << w;
  }
}

TEST_F(RealBvh, RoundTripThroughBvhKeepsGlobalPositions) {
  for (const fs::path& file : files_) {
    SCOPED_TRACE(file.string());
    const LengthUnit unit = unit_for(file);
    const engine::MotionData first = import_bvh({{file, "clip"}}, unit);
    const fs::path out = fs::temp_directory_path() / ("declash_bvh_roundtrip_" + file.filename().string());
    write_bvh_file(out, first.header, 0, first.frames, unit);
    const engine::MotionData second = import_bvh({{out, "clip"}}, unit);
    fs::remove(out);
    EXPECT_EQ(second.header.skeleton.joint_name, first.header.skeleton.joint_name);
    EXPECT_EQ(second.header.skeleton.joint_parent, first.header.skeleton.joint_parent);
    EXPECT_EQ(second.header.clips[0].fps, first.header.clips[0].fps);
    EXPECT_LT(max_position_error(clip_positions(clip_of(first, 0)), clip_positions(clip_of(second, 0))), 1e-5);
  }
}

TEST_F(RealBvh, BandaiHipsBecomesTheRootAndCmuWarnsAboutCentimeters) {
  const fs::path bandai = fs::path(DECLASH_SHARED_DATA) / "bandai";
  const fs::path cmu = fs::path(DECLASH_SHARED_DATA) / "cmu" / "01_01.bvh";
  if (!fs::is_directory(bandai) || !fs::exists(cmu)) GTEST_SKIP() << "bandai/ or cmu/01_01.bvh absent";
  std::vector<std::string> warnings;
  const engine::MotionData data = import_bvh_paths({bandai}, centimeters(), &warnings);
  EXPECT_EQ(data.header.skeleton.joint_name[0], "Hips");
  EXPECT_EQ(data.header.clips.size(), 5u);
  // the promoted root's rest offset is zero: its folded OFFSET is a place in the capture volume
  // (-452 cm in bow_old), and a root sphere sized from it would swallow the hands
  for (int k = 0; k < 3; ++k) EXPECT_EQ(data.header.skeleton.joint_offset[k], 0.0f);
  for (std::size_t c = 0; c < data.header.clip_joint_offset.size(); c += data.header.num_joints() * 3u)
    for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(data.header.clip_joint_offset[c + k], 0.0f);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("4 more of 5 files: 'Hips' carries the body's translation"), std::string::npos) << warnings[0];
  warnings.clear();
  read_bvh(cmu, centimeters(), &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("outside the plausible"), std::string::npos) << warnings[0];
}

}  // namespace
}  // namespace declash::io
