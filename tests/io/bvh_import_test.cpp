// Tests of io/bvh_import: folders and file lists into one dataset, clip names and order, topology
// checks listing every differing file, per-clip offsets, and warnings summarised over files.

#include "io/bvh_import.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/error.hpp"
#include "tests/support/temp_path.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;

// a two-joint body: Hips (moving root) and Head at height `neck` cm, `frames` frames
std::string body(double neck, int frames, const std::string& head_name = "Head") {
  std::string text = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation "
                     "Yrotation Xrotation\nJOINT " + head_name + "\n{\nOFFSET 0 " + std::to_string(neck) +
                     " 0\nCHANNELS 3 Zrotation Yrotation Xrotation\nEnd Site\n{\nOFFSET 0 80 0\n}\n}\n}\n"
                     "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.04\n";
  for (int f = 0; f < frames; ++f) text += std::to_string(f) + " 90 0 0 0 0 " + std::to_string(10 * f) + " 0 0\n";
  return text;
}

class BvhImport : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = test_support::unique_temp_path("declash_bvh_import_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path put(const std::string& relative, const std::string& text) {
    const fs::path p = root_ / relative;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path root_;
};

TEST_F(BvhImport, FolderImportIsRecursiveSortedAndNamesClipsByRelativePath) {
  put("b.bvh", body(80, 3));
  put("a.bvh", body(80, 2));
  put("sub/deeper/c.BVH", body(80, 4));
  put("notes.txt", "not a bvh");
  const engine::MotionData d = import_bvh_paths({root_}, centimeters());
  ASSERT_EQ(d.header.clips.size(), 3u);
  EXPECT_EQ(d.header.clips[0].name, "a");
  EXPECT_EQ(d.header.clips[1].name, "b");
  EXPECT_EQ(d.header.clips[2].name, "sub_deeper_c");
  // frames are concatenated in clip order
  EXPECT_EQ(d.header.clips[1].start, 2);
  EXPECT_EQ(d.header.clips[2].start, 5);
  EXPECT_EQ(d.header.clips[2].length, 4);
  EXPECT_EQ(d.header.num_frames, 9);
  EXPECT_EQ(d.frames.count, 9);
  EXPECT_EQ(d.frames.local_rotation.size(), 9u * 3u * 4u);
  EXPECT_EQ(d.header.clips[2].fps, 25.0f);
  // the first frame of clip b has root x = 0 cm, its second 1 cm
  EXPECT_FLOAT_EQ(d.frames.root_translation[3 * 3], 0.01f);
  EXPECT_TRUE(d.header.clip_joint_offset.empty());  // same bone lengths everywhere
}

TEST_F(BvhImport, FileListNamesClipsByFileNameAndKeepsTheGivenOrder) {
  const fs::path z = put("x/zeta.bvh", body(80, 1)), a = put("y/alpha.bvh", body(80, 1));
  const engine::MotionData d = import_bvh_paths({z, a}, centimeters());
  EXPECT_EQ(d.header.clips[0].name, "zeta");
  EXPECT_EQ(d.header.clips[1].name, "alpha");
  EXPECT_EQ(bvh_clip_name("xia/angry_13_000.bvh"), "xia_angry_13_000");
}

TEST_F(BvhImport, DifferentBoneLengthsGetPerClipOffsets) {
  put("a.bvh", body(80, 1));
  put("b.bvh", body(60, 2));
  const engine::MotionData d = import_bvh_paths({root_}, centimeters());
  const std::size_t per_clip = 3 * 3;
  ASSERT_EQ(d.header.clip_joint_offset.size(), 2 * per_clip);
  // the skeleton's offsets are the first file's, and each clip has its own
  EXPECT_FLOAT_EQ(d.header.skeleton.joint_offset[4], 0.8f);
  EXPECT_FLOAT_EQ(d.header.clip_joint_offset[4], 0.8f);
  EXPECT_FLOAT_EQ(d.header.clip_joint_offset[per_clip + 4], 0.6f);
}

TEST_F(BvhImport, TopologyMismatchListsEveryDifferingFile) {
  put("a.bvh", body(80, 1));
  put("b.bvh", body(80, 1, "Neck"));
  put("c.bvh", body(80, 1));
  put("d.bvh", "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0\n");
  try {
    import_bvh_paths({root_}, centimeters());
    FAIL() << "expected io::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    const std::string m = e.what();
    EXPECT_NE(m.find("2 of 4 BVH files differ in topology"), std::string::npos) << m;
    EXPECT_NE(m.find("b.bvh (joint 1 is 'Neck' (parent 'Hips'), expected 'Head' (parent 'Hips'))"), std::string::npos) << m;
    EXPECT_NE(m.find("d.bvh (1 joints, expected 3)"), std::string::npos) << m;
    EXPECT_EQ(m.find("c.bvh"), std::string::npos) << m;
  }
}

TEST_F(BvhImport, MalformedFileInAFolderNamesThatFile) {
  put("a.bvh", body(80, 1));
  put("b.bvh", body(80, 2).substr(0, 40));
  try {
    import_bvh_paths({root_}, centimeters());
    FAIL() << "expected io::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    EXPECT_NE(std::string(e.what()).find((root_ / "b.bvh").string() + ":"), std::string::npos) << e.what();
  }
}

TEST_F(BvhImport, MissingInputsAndDuplicateNamesAreClearErrors) {
  auto kind_of = [](const std::vector<fs::path>& inputs) {
    try {
      import_bvh_paths(inputs, centimeters());
    } catch (const Error& e) {
      return e.kind();
    }
    return ErrorKind::write_failed;  // no error: not what any case expects
  };
  EXPECT_EQ(kind_of({root_ / "nope.bvh"}), ErrorKind::missing_input);
  EXPECT_EQ(kind_of({root_}), ErrorKind::missing_input);  // a folder without BVH files
  EXPECT_EQ(kind_of({}), ErrorKind::missing_input);
  const fs::path a = put("x/walk.bvh", body(80, 1)), b = put("y/walk.bvh", body(80, 1));
  EXPECT_EQ(kind_of({a, b}), ErrorKind::bad_data);  // both would be clip "walk"
}

TEST_F(BvhImport, WarningsAreSummarisedOverFiles) {
  // 90-unit-tall bodies: 0.9 m in cm, but 0.09 m in mm and 90 m in m, reported once for all files
  for (const char* name : {"a.bvh", "b.bvh", "c.bvh"}) put(name, body(10, 1));
  std::vector<std::string> warnings;
  import_bvh_paths({root_}, *parse_length_unit("mm"), &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("a.bvh and 2 more of 3 files: the skeleton is 0.09 m tall"), std::string::npos) << warnings[0];
  warnings.clear();
  import_bvh_paths({root_}, *parse_length_unit("m"), &warnings);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("is 90 m tall"), std::string::npos) << warnings[0];
  warnings.clear();
  import_bvh_paths({root_}, centimeters(), &warnings);
  EXPECT_TRUE(warnings.empty());
}

TEST_F(BvhImport, ThreadsGiveTheSerialDatasetAndTheSerialError) {
  // more files than the workers' window, of different lengths, so that they finish out of order
  for (int k = 0; k < 40; ++k) put("f" + std::to_string(100 + k) + ".bvh", body(70 + k % 7, 1 + (k * 37) % 23));
  BvhSourceSet serial_layout, parallel_layout;
  const engine::MotionData serial = import_bvh_paths({root_}, centimeters(), nullptr, nullptr, &serial_layout, 1);
  const engine::MotionData parallel = import_bvh_paths({root_}, centimeters(), nullptr, nullptr, &parallel_layout, 3);
  ASSERT_EQ(parallel.header.clips.size(), 40u);
  for (std::size_t k = 0; k < 40; ++k) {
    EXPECT_EQ(parallel.header.clips[k].name, serial.header.clips[k].name);
    EXPECT_EQ(parallel.header.clips[k].start, serial.header.clips[k].start);
  }
  EXPECT_EQ(parallel.frames.local_rotation, serial.frames.local_rotation);
  EXPECT_EQ(parallel.frames.root_translation, serial.frames.root_translation);
  EXPECT_EQ(parallel.header.clip_joint_offset, serial.header.clip_joint_offset);
  EXPECT_EQ(parallel_layout.frame_text, serial_layout.frame_text);
  EXPECT_EQ(parallel_layout.line_start, serial_layout.line_start);
  EXPECT_EQ(parallel_layout.file, serial_layout.file);
  // two bad files: the first in order is named, for any number of threads (the later one may parse first)
  put("f110.bvh", body(80, 3).substr(0, 60));
  put("f130.bvh", "HIERARCHY\n");
  for (int threads : {1, 3}) {
    try {
      import_bvh_paths({root_}, centimeters(), nullptr, nullptr, nullptr, threads);
      FAIL() << "expected io::Error, threads " << threads;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_data);
      EXPECT_EQ(std::string(e.what()).rfind((root_ / "f110.bvh").string() + ":", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace declash::io
