#include "io/hdf5_reader.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "io/error.hpp"
#include "tests/io/hdf5_test_files.hpp"

namespace declash::io {
namespace {

using testing::RawFile;
using testing::TempDir;

// Expects the reader to refuse the file with the given kind and a message containing every fragment.
void expect_rejected(const std::string& path, ErrorKind kind, const std::vector<std::string>& fragments) {
  try {
    Hdf5Reader reader(path);
    ADD_FAILURE() << path << " was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    for (const std::string& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what() << "\n  lacks: " << f;
  }
}

std::string write_file(const TempDir& dir, const RawFile& raw, const std::string& name = "walk.h5") {
  const std::string path = dir.file(name);
  testing::write_raw(path, raw);
  return path;
}

void expect_header_equal(const engine::MotionHeader& got, const engine::MotionHeader& want) {
  EXPECT_EQ(got.skeleton.joint_name, want.skeleton.joint_name);
  EXPECT_EQ(got.skeleton.joint_parent, want.skeleton.joint_parent);
  EXPECT_EQ(got.skeleton.joint_offset, want.skeleton.joint_offset);
  EXPECT_EQ(got.skeleton.joint_radius, want.skeleton.joint_radius);
  EXPECT_EQ(got.num_frames, want.num_frames);
  EXPECT_EQ(got.clip_joint_offset, want.clip_joint_offset);
  ASSERT_EQ(got.clips.size(), want.clips.size());
  for (std::size_t k = 0; k < got.clips.size(); ++k) {
    EXPECT_EQ(got.clips[k].name, want.clips[k].name);
    EXPECT_EQ(got.clips[k].start, want.clips[k].start);
    EXPECT_EQ(got.clips[k].length, want.clips[k].length);
    EXPECT_EQ(got.clips[k].fps, want.clips[k].fps);
  }
}

TEST(Hdf5Reader, ReadsRawFilesExactlyInBothOrdersAndPrecisions) {
  const std::uint32_t seed = 11;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const engine::MotionData data = testing::random_motion(seed, {40, 0, 77, 13}, true);
  TempDir dir;
  for (QuatOrder order : {QuatOrder::xyzw, QuatOrder::wxyz}) {
    for (hid_t type : {H5T_IEEE_F32LE, H5T_IEEE_F64LE}) {
      // contiguous, chunked, chunked with gzip + shuffle
      for (const auto& [chunk, gzip] : {std::pair{0, -1}, std::pair{16, -1}, std::pair{16, 5}}) {
        SCOPED_TRACE(std::string(quat_order_name(order)) + (type == H5T_IEEE_F64LE ? " float64" : " float32") +
                     " chunk " + std::to_string(chunk) + " gzip " + std::to_string(gzip));
        RawFile raw = testing::motion_file(data, order, type);
        for (const char* name : {"/frames/local_rotation", "/frames/root_translation"}) {
          raw.dataset(name).chunk = chunk;
          raw.dataset(name).gzip = gzip;
          raw.dataset(name).shuffle = gzip >= 0;
        }
        const std::string path = write_file(dir, raw);
        Hdf5Reader reader(path);
        EXPECT_EQ(reader.quat_order(), order);
        // float32, unfiltered or shuffle + gzip, is read with pread (io/direct_rotations.hpp) and inflated
        // by io/deflate_chunks; float64 through libhdf5
        EXPECT_EQ(reader.reads_rotations_directly(), type == H5T_IEEE_F32LE);
        expect_header_equal(reader.header(), data.header);

        // uneven blocks that straddle chunk boundaries must reassemble the source exactly, in wxyz
        engine::FrameBlock block;
        std::vector<float> rotation, translation;
        for (std::int64_t begin = 0; begin < data.header.num_frames; begin += 23) {
          const std::int64_t count = std::min<std::int64_t>(23, data.header.num_frames - begin);
          reader.read(begin, count, block);
          EXPECT_EQ(block.begin, begin);
          EXPECT_EQ(block.count, count);
          rotation.insert(rotation.end(), block.local_rotation.begin(), block.local_rotation.end());
          translation.insert(translation.end(), block.root_translation.begin(), block.root_translation.end());
        }
        EXPECT_EQ(rotation, data.frames.local_rotation);
        EXPECT_EQ(translation, data.frames.root_translation);
      }
    }
  }
}

TEST(Hdf5Reader, ReportsChunkingAndFiltersOfTheFrames) {
  const engine::MotionData data = testing::random_motion(3, {50});
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  const std::string contiguous = write_file(dir, raw, "contiguous.h5");
  raw.dataset("/frames/local_rotation").chunk = 20;
  raw.dataset("/frames/local_rotation").gzip = 4;
  raw.dataset("/frames/local_rotation").shuffle = true;
  const std::string chunked = write_file(dir, raw, "chunked.h5");

  const Hdf5Reader a(contiguous);
  EXPECT_EQ(a.layout().chunk_frames, 1024);
  EXPECT_EQ(a.chunk_frames(), 1024);
  EXPECT_EQ(a.layout().gzip_level, -1);
  EXPECT_FALSE(a.layout().shuffle);
  const Hdf5Reader b(chunked);
  EXPECT_EQ(b.layout().chunk_frames, 20);
  EXPECT_EQ(b.chunk_frames(), 20);
  EXPECT_EQ(b.layout().gzip_level, 4);
  EXPECT_TRUE(b.layout().shuffle);
}

TEST(Hdf5Reader, ReaderRejectsWrongShape) {
  const engine::MotionData data = testing::random_motion(5, {12});
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/frames/local_rotation").dims = {12, 24, 3};
  raw.dataset("/frames/local_rotation").numbers.resize(12 * 24 * 3);
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data,
                  {"walk.h5:/frames/local_rotation: expected float32 or float64 [N,24,4], got float32 [12,24,3]"});

  // root translation whose N disagrees with the rotations
  raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/frames/root_translation").dims = {11, 3};
  raw.dataset("/frames/root_translation").numbers.resize(33);
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/frames/root_translation", "[12,3]", "[11,3]"});

  // a clip table whose columns disagree in length
  raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/clips/fps").dims = {2};
  raw.dataset("/clips/fps").numbers = {30, 30};
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/clips/fps", "[1]", "got float32 [2]"});
}

TEST(Hdf5Reader, ReaderRejectsIntegerFloats) {
  const engine::MotionData data = testing::random_motion(6, {12});
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/skeleton/local_translation").type = H5T_STD_I32LE;
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data,
                  {"walk.h5:/skeleton/local_translation: expected float32 or float64 [24,3], got int32 [24,3]"});

  // and floats where integers belong
  raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/clips/start").type = H5T_IEEE_F64LE;
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/clips/start: expected integers [1], got float64 [1]"});

  raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/frames/local_rotation").type = H5T_STD_I16LE;
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/frames/local_rotation", "got int16"});
}

TEST(Hdf5Reader, ReaderRejectsOverlappingClips) {
  engine::MotionData data = testing::random_motion(7, {30, 30, 30});
  // clip 2 starts inside clip 0 (listed out of order): [20, 50) against [0, 30)
  data.header.clips[2].start = 20;
  TempDir dir;
  expect_rejected(write_file(dir, testing::motion_file(data, QuatOrder::xyzw)), ErrorKind::bad_data,
                  {"walk.h5:/clips/start", "clip 2 (subject_2_walk) [20, 50) overlaps clip 0 (subject_0_walk) [0, 30)"});

  // an empty clip inside another occupies no frames and is fine
  data.header.clips[2] = {"empty", 10, 0, 30.0f};
  EXPECT_NO_THROW(Hdf5Reader(write_file(dir, testing::motion_file(data, QuatOrder::xyzw))));
}

TEST(Hdf5Reader, ReaderRejectsClipsPastN) {
  engine::MotionData data = testing::random_motion(8, {30, 30});
  data.header.clips[1].length = 31;
  TempDir dir;
  expect_rejected(write_file(dir, testing::motion_file(data, QuatOrder::xyzw)), ErrorKind::bad_data,
                  {"walk.h5:/clips/length", "clip 1 (subject_1_walk)", "[30, 61)", "N = 60"});

  data.header.clips[1].length = -1;
  expect_rejected(write_file(dir, testing::motion_file(data, QuatOrder::xyzw)), ErrorKind::bad_data,
                  {"walk.h5:/clips/length", "clip 1 (subject_1_walk): length -1 is negative"});

  data.header.clips[1].length = 30;
  data.header.clips[1].start = -2;
  expect_rejected(write_file(dir, testing::motion_file(data, QuatOrder::xyzw)), ErrorKind::bad_data,
                  {"walk.h5:/clips/start", "clip 1 (subject_1_walk): start -2 is negative"});
}

TEST(Hdf5Reader, ReaderRejectsMissingDataset) {
  const engine::MotionData data = testing::random_motion(9, {12});
  TempDir dir;
  for (const char* name : {"/skeleton/node_names", "/skeleton/parent_indices", "/skeleton/local_translation",
                           "/clips/name", "/clips/start", "/clips/length", "/clips/fps", "/frames/local_rotation",
                           "/frames/root_translation"}) {
    SCOPED_TRACE(name);
    RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
    raw.remove_dataset(name);
    expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {std::string("walk.h5:") + name + ": missing"});
  }
  // the quaternion order is never guessed
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.remove_attribute("quat_order");
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/ attribute quat_order: missing"});
}

TEST(Hdf5Reader, ReaderRejectsBadRootAttributes) {
  const engine::MotionData data = testing::random_motion(10, {12});
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.attribute("format").text = "poselib.motion";
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/ attribute format", "\"poselib.motion\""});
  raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.attribute("format_version").number = 2;
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/ attribute format_version: expected 1, got 2"});
  raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.attribute("quat_order").text = "xzyw";
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/ attribute quat_order", "\"xzyw\""});
}

TEST(Hdf5Reader, ReaderRejectsCyclicParents) {
  const engine::MotionData data = testing::random_motion(12, {12});
  TempDir dir;
  // L_Knee (4) and L_Ankle (7) point at each other: a cycle, which parents-first order rules out
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/skeleton/parent_indices").numbers[4] = 7;
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/skeleton/parent_indices", "joint 4 (L_Knee)"});
  // a second root
  raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/skeleton/parent_indices").numbers[5] = -1;
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/skeleton/parent_indices", "R_Knee"});
  // an out-of-range parent
  raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/skeleton/parent_indices").numbers[3] = 99;
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/skeleton/parent_indices", "joint 3 (Spine1)", "99"});
  // a non-finite offset names the translation dataset
  raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/skeleton/local_translation").numbers[3 * 6 + 1] = std::nan("");
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/skeleton/local_translation", "Spine2"});
}

TEST(Hdf5Reader, ReaderRejectsTruncatedFile) {
  const engine::MotionData data = testing::random_motion(13, {200});
  TempDir dir;
  const std::string path = write_file(dir, testing::motion_file(data, QuatOrder::xyzw));
  const auto size = std::filesystem::file_size(path);
  for (double fraction : {0.5, 0.95}) {
    SCOPED_TRACE(fraction);
    const std::string cut = dir.file("cut.h5");
    std::filesystem::copy_file(path, cut, std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(cut, static_cast<std::uintmax_t>(fraction * static_cast<double>(size)));
    expect_rejected(cut, ErrorKind::bad_data, {"cut.h5", "truncated"});
  }
}

TEST(Hdf5Reader, ReaderRejectsNonHdf5File) {
  TempDir dir;
  const std::string path = dir.file("walk.h5");
  std::ofstream(path) << "frame,x,y,z\n0,1,2,3\n";
  expect_rejected(path, ErrorKind::bad_data, {"walk.h5: not an HDF5 file"});
  expect_rejected(dir.file("absent.h5"), ErrorKind::missing_input, {"absent.h5: no such file"});
}

TEST(Hdf5Reader, ReaderRejectsNanRootTranslation) {
  const engine::MotionData data = testing::random_motion(14, {60});
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::wxyz);
  raw.dataset("/frames/root_translation").numbers[3 * 37 + 2] = std::numeric_limits<double>::infinity();
  raw.dataset("/frames/root_translation").numbers[3 * 41 + 0] = std::nan("");
  Hdf5Reader reader(write_file(dir, raw));
  engine::FrameBlock block;
  EXPECT_NO_THROW(reader.read(0, 37, block));
  EXPECT_NO_THROW(reader.read(38, 3, block));
  try {
    reader.read(30, 20, block);
    ADD_FAILURE() << "a non-finite root translation was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    EXPECT_NE(std::string(e.what()).find("walk.h5:/frames/root_translation: frame 37 is not finite"), std::string::npos)
        << e.what();
  }
}

TEST(Hdf5Reader, ReaderPassesBadQuaternionsToTheEngine) {
  engine::MotionData data = testing::random_motion(15, {10});
  // a zero quaternion and a NaN one: the engine marks these frames invalid, the reader returns them
  for (int c = 0; c < 4; ++c) data.frames.local_rotation[4 * (24 * 3 + 5) + c] = 0.0f;
  data.frames.local_rotation[4 * (24 * 6 + 2) + 1] = std::nanf("");
  TempDir dir;
  Hdf5Reader reader(write_file(dir, testing::motion_file(data, QuatOrder::xyzw)));
  engine::FrameBlock block;
  reader.read(0, 10, block);
  EXPECT_EQ(block.local_rotation[4 * (24 * 3 + 5)], 0.0f);
  EXPECT_TRUE(std::isnan(block.local_rotation[4 * (24 * 6 + 2) + 1]));
}

TEST(Hdf5Reader, ReaderAcceptsFixedLengthStrings) {
  const engine::MotionData data = testing::random_motion(16, {5, 9});
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::wxyz);
  raw.dataset("/skeleton/node_names").fixed_length = true;
  raw.dataset("/clips/name").fixed_length = true;
  raw.attribute("format").fixed_length = true;
  raw.attribute("quat_order").fixed_length = true;
  Hdf5Reader reader(write_file(dir, raw));
  EXPECT_EQ(reader.quat_order(), QuatOrder::wxyz);
  expect_header_equal(reader.header(), data.header);
}

TEST(Hdf5Reader, ReaderAcceptsAnyIntegerWidth) {
  const engine::MotionData data = testing::random_motion(17, {5, 9});
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.dataset("/skeleton/parent_indices").type = H5T_STD_I8LE;
  raw.dataset("/clips/start").type = H5T_STD_U16BE;
  raw.dataset("/clips/length").type = H5T_STD_U8LE;
  raw.attribute("format_version").type = H5T_STD_U8LE;
  Hdf5Reader reader(write_file(dir, raw));
  expect_header_equal(reader.header(), data.header);
}

TEST(Hdf5Reader, ReaderReadsOptionalSphereRadii) {
  engine::MotionData data = testing::random_motion(18, {5});
  data.header.skeleton.joint_radius.assign(24, 0.05f);
  data.header.skeleton.joint_radius[3] = 0.125f;
  TempDir dir;
  RawFile raw = testing::motion_file(data, QuatOrder::xyzw);
  raw.datasets.push_back(testing::raw_numbers("/skeleton/sphere_radius", H5T_IEEE_F32LE, {24},
                                              testing::as_doubles(data.header.skeleton.joint_radius)));
  EXPECT_EQ(Hdf5Reader(write_file(dir, raw)).header().skeleton.joint_radius, data.header.skeleton.joint_radius);
  raw.dataset("/skeleton/sphere_radius").numbers[3] = -1.0;
  expect_rejected(write_file(dir, raw), ErrorKind::bad_data, {"walk.h5:/skeleton/sphere_radius", "Spine1"});
}

}  // namespace
}  // namespace declash::io
