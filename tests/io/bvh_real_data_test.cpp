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
#include "tests/io/bvh_test_support.hpp"
#include "tests/support/temp_path.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;

using namespace bvh_test;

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
    const fs::path out = test_support::unique_temp_path("declash_bvh_roundtrip_" + file.stem().string(), ".bvh");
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
