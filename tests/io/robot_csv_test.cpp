// The LAFAN1 CSV layout of joint-angle motion (io/robot/joint_csv, io/robot/robot_motion): reading,
// forward kinematics of the coordinates against Eigen, export byte-identical for clean frames and only
// the changed fields of changed frames, through an HDF5 file too, and bad input with clear messages.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>

#include "engine/pipeline/copy_frames.hpp"
#include "io/error.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"
#include "io/robot/joint_csv.hpp"
#include "io/robot/robot_motion.hpp"
#include "tests/io/hdf5_test_files.hpp"
#include "tests/io/robot_test_models.hpp"
#include "tests/fuzz/fuzz_bodies.hpp"

namespace declash::test {
namespace {

using io::testing::TempDir;

// 4 frames of the toy robot (arm, hip, knee, slide), CRLF on one row, odd spacing and number forms,
// no final line end: every byte must come back
const char* const kCsv =
    "0.1,0.2,0.9,0,0,0,1,0.25,-0.5,1.0,0.01\n"
    "0.1, 0.2 ,0.9,0.0,0.0,0.0,1.0,0.3,-0.4,1.2,0.02\r\n"
    "1e-1,2E-1,9.0e-1,0.0871557,0,0,0.9961947,+0.35,-0.3,1.4,0.03\n"
    "0.1,0.2,0.9,0,0,0.7071068,0.7071068,0.4,-0.2,1.6,-0.04";

std::string write_text(const TempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.file(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string error_of(const std::string& text, int joints = 4) {
  try {
    io::parse_joint_csv(text, joints, "clip.csv");
  } catch (const io::Error& e) {
    EXPECT_EQ(e.kind(), io::ErrorKind::bad_data);
    return e.what();
  }
  return "no error";
}

TEST(JointCsv, ParsesRowsAndKeepsTheirText) {
  const io::JointCsvText t = io::parse_joint_csv(kCsv, 4, "clip.csv");
  ASSERT_EQ(t.frames, 4);
  EXPECT_EQ(t.width, 11);
  EXPECT_EQ(t.lines[1], "0.1, 0.2 ,0.9,0.0,0.0,0.0,1.0,0.3,-0.4,1.2,0.02\r");
  EXPECT_EQ(t.tail, "");
  EXPECT_DOUBLE_EQ(t.values[2 * 11 + 0], 0.1);
  EXPECT_DOUBLE_EQ(t.values[2 * 11 + 7], 0.35);
  EXPECT_EQ(io::parse_joint_csv("1,2,3,0,0,0,1,1,2,3,4\n\n \n", 4, "x").tail, "\n\n \n");
}

TEST(JointCsv, BadInputNamesFileLineAndColumn) {
  EXPECT_EQ(error_of(""), "clip.csv: empty (no rows)");
  EXPECT_EQ(error_of("\n \n"), "clip.csv: empty (no rows)");
  const std::string cols = error_of("0,0,0,0,0,0,1,1,2,3,4\n0,0,0,0,0,0,1,1,2,3\n");
  EXPECT_NE(cols.find("clip.csv:2: 10 columns, expected 7 + 4 = 11"), std::string::npos) << cols;
  const std::string nan = error_of("0,0,0,0,0,0,1,1,nan,3,4\n");
  EXPECT_NE(nan.find("clip.csv:1, column 9: nan is not a finite number"), std::string::npos) << nan;
  const std::string inf = error_of("0,0,0,0,0,0,1,1,2,-inf,4\n");
  EXPECT_NE(inf.find("clip.csv:1, column 10"), std::string::npos) << inf;
  const std::string garbage = error_of("0,0,0,0,0,0,1,1,2,3,4\n0,0,0,0,0,0,1,1,2x,3,4\n");
  EXPECT_NE(garbage.find("clip.csv:2, column 9: '2x' is not a number"), std::string::npos) << garbage;
  EXPECT_NE(error_of("0,0,0,0,0,0,1,1,,3,4\n").find("column 9: '' is not a number"), std::string::npos);
  EXPECT_NE(error_of("0,0,0,0,0,0,1,1,2,3,4\n\n0,0,0,0,0,0,1,1,2,3,4\n").find("clip.csv:2: blank line"), std::string::npos);
  EXPECT_NE(error_of("0,0,0,0,0,0,1,1,2,3,1e999\n").find("column 11"), std::string::npos);
}

TEST(JointCsv, ZeroRootQuaternionIsBadData) {
  TempDir dir;
  const std::string f = write_text(dir, "zero.csv", "0,0,0,1,1,1,1,0,0,0,0\n0,0,0,0,0,0,0,0,0,0,0\n");
  try {
    io::import_robot_motion(toy_robot(), {{f, "zero", io::RobotMotionFormat::csv}}, 0.0);
    FAIL() << "no error";
  } catch (const io::Error& e) {
    EXPECT_EQ(e.kind(), io::ErrorKind::bad_data);
    EXPECT_EQ(std::string(e.what()), f + ":2: the root quaternion has no length");
  }
}

TEST(JointCsv, CoordinatesGiveTheFramesRotationsByHand) {
  TempDir dir;
  const io::RobotModel model = toy_robot();
  const std::string f = write_text(dir, "walk.csv", kCsv);
  const io::RobotImport imp = io::import_robot_motion(model, {{f, "walk", io::RobotMotionFormat::csv}}, 0.0);
  const engine::FrameBlock& fr = imp.data.frames;
  ASSERT_EQ(fr.count, 4);
  EXPECT_FLOAT_EQ(imp.data.header.clips[0].fps, 30.0f);
  const io::JointCsvText t = io::parse_joint_csv(kCsv, 4, "x");
  // joint_position is in skeleton order: hip 0, knee 1, slide 2, arm 3
  ASSERT_EQ(fr.joint_position.size(), 4u * 4u);
  for (int frame = 0; frame < 4; ++frame) {
    const double* row = &t.values[static_cast<std::size_t>(frame) * 11];
    const double* p = &fr.joint_position[static_cast<std::size_t>(frame) * 4];
    EXPECT_EQ(p[0], row[8]);
    EXPECT_EQ(p[1], row[9]);
    EXPECT_EQ(p[2], row[10]);
    EXPECT_EQ(p[3], row[7]);
    const float* q = &fr.local_rotation[static_cast<std::size_t>(frame) * 6 * 4];
    // root: x y z w in the file
    const Eigen::Quaterniond root(row[6], row[3], row[4], row[5]);
    const Eigen::Quaterniond rn = root.normalized();
    EXPECT_NEAR(q[0], rn.w(), 1e-7);
    EXPECT_NEAR(q[1], rn.x(), 1e-7);
    EXPECT_NEAR(q[3], rn.z(), 1e-7);
    // knee: frame (90 degrees about x) times a turn about y
    const Eigen::Quaterniond knee = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())) *
                                    Eigen::Quaterniond(Eigen::AngleAxisd(row[9], Eigen::Vector3d::UnitY()));
    EXPECT_NEAR(q[2 * 4 + 0], knee.w(), 1e-6);
    EXPECT_NEAR(q[2 * 4 + 1], knee.x(), 1e-6);
    EXPECT_NEAR(q[2 * 4 + 2], knee.y(), 1e-6);
    EXPECT_NEAR(q[2 * 4 + 3], knee.z(), 1e-6);
    const Eigen::Quaterniond arm(Eigen::AngleAxisd(row[7], Eigen::Vector3d::UnitX()));
    EXPECT_NEAR(q[5 * 4 + 0], arm.w(), 1e-6);
    EXPECT_NEAR(q[5 * 4 + 1], arm.x(), 1e-6);
    // slide and fixed joints: their frames
    EXPECT_EQ(q[3 * 4 + 0], 1.0f);
    EXPECT_NEAR(q[4 * 4 + 0], std::sqrt(0.5), 1e-7);
    EXPECT_NEAR(q[4 * 4 + 3], std::sqrt(0.5), 1e-7);
    EXPECT_EQ(fr.root_translation[static_cast<std::size_t>(frame) * 3 + 2], static_cast<float>(row[2]));
  }
}

TEST(JointCsv, CleanFramesExportByteIdenticalChangedOnesOnlyTheirFields) {
  TempDir dir;
  const io::RobotModel model = toy_robot();
  for (const std::string& text : {std::string(kCsv), std::string(kCsv) + "\n", std::string(kCsv) + "\r\n\n"}) {
    const std::string f = write_text(dir, "walk.csv", text);
    io::RobotImport imp = io::import_robot_motion(model, {{f, "walk", io::RobotMotionFormat::csv}}, 0.0);
    io::RobotExportFacts facts;
    EXPECT_EQ(io::export_robot_csv(imp.data.header, imp.source, nullptr, 0, imp.data.frames, &facts), text);
    EXPECT_EQ(facts.frames_verbatim, 4);
    EXPECT_EQ(facts.frames_rewritten, 0);
  }
  // a repair turned the knee of frame 1 (its coordinate and its rotation)
  const std::string f = write_text(dir, "walk.csv", kCsv);
  io::RobotImport imp = io::import_robot_motion(model, {{f, "walk", io::RobotMotionFormat::csv}}, 0.0);
  engine::FrameBlock fr = imp.data.frames;
  fr.joint_position[1 * 4 + 1] = 0.75;
  const std::array<double, 4> r = engine::joint_local_rotation(model.skeleton.joint_dof[2], &fr.joint_position[1 * 4 + 1]);
  for (int k = 0; k < 4; ++k) fr.local_rotation[(1 * 6 + 2) * 4 + k] = static_cast<float>(r[static_cast<std::size_t>(k)]);
  io::RobotExportFacts facts;
  const std::string out = io::export_robot_csv(imp.data.header, imp.source, nullptr, 0, fr, &facts);
  EXPECT_EQ(facts.frames_rewritten, 1);
  const std::string want = std::string(kCsv).replace(std::string(kCsv).find(",1.2,"), 5, ",0.75,");
  EXPECT_EQ(out, want);
  // without stored coordinates the changed rotation alone gives the angle (to float precision)
  fr.joint_position.clear();
  const io::JointCsvText back = io::parse_joint_csv(io::export_robot_csv(imp.data.header, imp.source, nullptr, 0, fr, nullptr), 4, "x");
  EXPECT_NEAR(back.values[1 * 11 + 9], 0.75, 1e-6);
  const io::JointCsvText source = io::parse_joint_csv(kCsv, 4, "x");
  for (int k = 0; k < 11; ++k) {
    if (k != 9) {
      EXPECT_EQ(back.values[11 + k], source.values[11 + k]) << k;
    }
  }
  EXPECT_EQ(back.lines[1].substr(0, 36), source.lines[1].substr(0, 36));  // the untouched fields' text
  EXPECT_EQ(back.lines[0], io::parse_joint_csv(kCsv, 4, "x").lines[0]);
  EXPECT_EQ(back.lines[2], io::parse_joint_csv(kCsv, 4, "x").lines[2]);
}

TEST(JointCsv, ThroughAnHdf5FileByteIdentical) {
  TempDir dir;
  const io::RobotModel model = toy_robot();
  const std::string a = write_text(dir, "a.csv", kCsv);
  const std::string b = write_text(dir, "b.csv", "0,0,0.8,0,0,0,1,0.1,0.2,0.3,0.4\r\n0,0,0.8,0,0,0,1,0.1,0.2,0.3,0.5\r\n");
  const io::RobotImport imp = io::import_robot_motion(
      model, io::collect_robot_motion({a, b}, std::nullopt), 25.0);
  ASSERT_EQ(imp.data.header.clips.size(), 2u);
  EXPECT_EQ(imp.data.header.clips[1].name, "b");
  EXPECT_FLOAT_EQ(imp.data.header.clips[1].fps, 25.0f);
  const std::string h5 = dir.file("robot.h5");
  {
    io::WriteOptions w;
    w.write_extra = [&imp](io::h5::Id file, io::h5::Id, io::h5::Id, const std::string& path) {
      io::write_robot_source(file, imp.source, path);
    };
    io::Hdf5Writer writer(h5, imp.data.header, w);
    engine::MemorySource source(imp.data);
    engine::copy_frames(source, writer, 1024);
  }
  io::Hdf5Reader reader(h5);
  engine::MotionHeader header = reader.header();
  // the skeleton's joint degrees of freedom are stored by the HDF5 writer once it knows them; until
  // then the model gives them
  if (header.skeleton.joint_dof.empty()) header.skeleton.joint_dof = model.skeleton.joint_dof;
  const std::optional<io::RobotSourceSet> source = io::read_robot_source(h5, header);
  ASSERT_TRUE(source.has_value());
  EXPECT_EQ(source->column_coordinate, imp.source.column_coordinate);
  EXPECT_EQ(source->model, "toy.urdf");
  for (std::size_t k = 0; k < 2; ++k) {
    engine::FrameBlock frames;
    reader.read(header.clips[k].start, header.clips[k].length, frames);
    io::RobotExportFacts facts;
    EXPECT_EQ(io::export_robot_csv(header, *source, nullptr, k, frames, &facts), read_text(k == 0 ? a : b));
    EXPECT_EQ(facts.frames_rewritten, 0);
  }
}

TEST(JointCsv, BallJointsAreRefusedForTheCsvLayout) {
  TempDir dir;
  const std::string f = write_text(dir, "x.csv", "0,0,0,0,0,0,1,1,2,3,4\n");
  try {
    io::import_robot_motion(toy_robot(true), {{f, "x", io::RobotMotionFormat::csv}}, 0.0);
    FAIL();
  } catch (const io::Error& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'arm_joint' is a ball joint"), std::string::npos) << e.what();
  }
}

TEST(JointCsv, FolderInputsSortedWithRelativeClipNames) {
  TempDir dir;
  std::filesystem::create_directories(dir.file("in/sub"));
  write_text(dir, "in/sub/b.csv", "x");
  write_text(dir, "in/a.CSV", "x");
  write_text(dir, "in/c.npz", "x");
  write_text(dir, "in/notes.txt", "x");
  const std::vector<io::RobotMotionFile> all = io::collect_robot_motion({dir.file("in")}, std::nullopt);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].clip_name, "a");
  EXPECT_EQ(all[1].clip_name, "c");
  EXPECT_EQ(all[1].format, io::RobotMotionFormat::npz);
  EXPECT_EQ(all[2].clip_name, "sub/b");
  EXPECT_EQ(io::collect_robot_motion({dir.file("in")}, io::RobotMotionFormat::csv).size(), 2u);
  EXPECT_THROW(io::collect_robot_motion({dir.file("in/notes.txt")}, std::nullopt), io::Error);
  EXPECT_THROW(io::collect_robot_motion({dir.file("missing")}, std::nullopt), io::Error);
}

TEST(JointCsv, FuzzSeedsKeepTheFuzzContract) {
  // the fuzz target's body on its seeds (tests/fuzz/fuzz_robot_csv.cpp): two parse, two are refused
  int accepted = 0, files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::filesystem::path(DECLASH_SOURCE_DIR) / "tests/fuzz/corpus/robot_csv")) {
    ++files;
    accepted += fuzz::run_robot_csv_input(read_text(entry.path().string())) ? 1 : 0;
  }
  EXPECT_EQ(files, 4);
  EXPECT_EQ(accepted, 2);
}

}  // namespace
}  // namespace declash::test
