// MuJoCo qpos in .npz (io/robot/qpos_npz, io/robot/robot_motion): import, export with every member's
// bits kept for clean frames and only the changed values of changed frames rewritten (float32 and
// float64, Fortran order), ball joints (four coordinates), the CSV <-> npz conversions, and bad input.

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "io/error.hpp"
#include "io/npy_values.hpp"
#include "io/npz_reader.hpp"
#include "io/robot/joint_csv.hpp"
#include "io/robot/qpos_npz.hpp"
#include "io/robot/robot_motion.hpp"
#include "tests/io/hdf5_test_files.hpp"
#include "tests/io/robot_test_models.hpp"

namespace declash::test {
namespace {

using io::testing::TempDir;

io::NpzEntry float_array(const std::string& key, const char* descr, std::vector<std::int64_t> shape, const std::vector<double>& c_values,
                         bool fortran = false) {
  io::NpzEntry e;
  e.key = key;
  e.header.descr = descr;
  EXPECT_TRUE(io::parse_npy_descr(descr, e.header));
  e.header.shape = std::move(shape);
  e.header.fortran_order = false;
  e.data.resize(static_cast<std::size_t>(e.header.data_bytes()));
  for (std::size_t i = 0; i < c_values.size(); ++i) io::npy_set_float(e.data, e.header, i, c_values[i]);
  if (fortran) {
    e.header.fortran_order = true;
    e.data = io::npy_from_c_order(e.data, e.header);
  }
  return e;
}

// T frames of the toy robot in qpos order: pos, quat wxyz, arm, hip, knee, slide (or arm's 4 values)
std::vector<double> qpos_values(int frames, bool ball) {
  std::vector<double> v;
  for (int f = 0; f < frames; ++f) {
    v.insert(v.end(), {0.01 * f, 0.0, 0.9, std::cos(0.05 * f), 0.0, 0.0, std::sin(0.05 * f)});
    if (ball) v.insert(v.end(), {0.9, 0.1 * f, 0.0, 0.1});
    else v.push_back(0.1 * f - 0.3);
    v.insert(v.end(), {-0.2 + 0.05 * f, 0.5 + 0.1 * f, 0.001 * f});
  }
  return v;
}

std::string write_npz_file(const TempDir& dir, const std::string& name, const std::vector<io::NpzEntry>& entries) {
  const std::string path = dir.file(name);
  const std::string bytes = io::write_npz(entries);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string error_of(const io::RobotModel& model, const std::string& path) {
  try {
    io::import_robot_motion(model, {{path, "x", io::RobotMotionFormat::npz}}, 0.0);
  } catch (const io::Error& e) {
    EXPECT_EQ(e.kind(), io::ErrorKind::bad_data);
    return e.what();
  }
  return "no error";
}

TEST(QposNpz, ExportKeepsEveryMembersBitsForCleanFrames) {
  TempDir dir;
  for (const bool ball : {false, true}) {
    for (const char* descr : {"<f8", "<f4", ">f8"}) {
      SCOPED_TRACE(std::string(descr) + (ball ? " ball" : " hinge"));
      const io::RobotModel model = toy_robot(ball);
      const int width = ball ? 14 : 11;
      std::vector<io::NpzEntry> entries = {float_array("qpos", descr, {6, width}, qpos_values(6, ball), descr[1] == 'f' && descr[0] == '>'),
                                           float_array("fps", "<f8", {}, {50.0}),
                                           float_array("qvel", "<f4", {6, 2}, std::vector<double>(12, 0.5))};
      entries[1].compressed = true;
      const std::string path = write_npz_file(dir, "clip.npz", entries);
      const io::RobotImport imp = io::import_robot_motion(model, {{path, "clip", io::RobotMotionFormat::npz}}, 0.0);
      EXPECT_FLOAT_EQ(imp.data.header.clips[0].fps, 50.0f);
      ASSERT_EQ(imp.data.frames.count, 6);
      // FK consistency: local_rotation is joint_local_rotation of joint_position
      int p = 0;
      const std::vector<int> offset = engine::coordinate_offsets(model.skeleton.joint_dof, &p);
      for (int f = 0; f < 6; ++f)
        for (std::size_t j = 1; j < 6; ++j) {
          const std::array<double, 4> r =
              engine::joint_local_rotation(model.skeleton.joint_dof[j], &imp.data.frames.joint_position[static_cast<std::size_t>(f * p + offset[j])]);
          for (int k = 0; k < 4; ++k)
            EXPECT_EQ(imp.data.frames.local_rotation[(static_cast<std::size_t>(f) * 6 + j) * 4 + static_cast<std::size_t>(k)],
                      static_cast<float>(r[static_cast<std::size_t>(k)]));
        }
      io::RobotExportFacts facts;
      const std::vector<io::NpzEntry> back = io::export_robot_npz(imp.data.header, imp.source, &imp.npz_arrays[0], 0, imp.data.frames, &facts);
      EXPECT_EQ(facts.frames_verbatim, 6);
      EXPECT_EQ(io::write_npz(back), io::write_npz(entries));  // the same archive, byte for byte
    }
  }
}

TEST(QposNpz, ChangedFramesRewriteOnlyTheirChangedValues) {
  TempDir dir;
  const io::RobotModel model = toy_robot();
  const std::vector<double> values = qpos_values(5, false);
  const std::vector<io::NpzEntry> entries = {float_array("qpos", "<f4", {5, 11}, values, true)};
  const std::string path = write_npz_file(dir, "clip.npz", entries);
  io::RobotImport imp = io::import_robot_motion(model, {{path, "clip", io::RobotMotionFormat::npz}}, 0.0);
  EXPECT_FLOAT_EQ(imp.data.header.clips[0].fps, 30.0f);
  engine::FrameBlock fr = imp.data.frames;
  fr.joint_position[3 * 4 + 0] = 1.25;  // hip of frame 3 (qpos column 8)
  io::RobotExportFacts facts;
  std::vector<io::NpzEntry> back = io::export_robot_npz(imp.data.header, imp.source, &imp.npz_arrays[0], 0, fr, &facts);
  EXPECT_EQ(facts.frames_rewritten, 1);
  ASSERT_TRUE(back[0].header.fortran_order);
  const std::vector<double> got = io::qpos_values(back[0], 11, "back");
  const std::vector<double> was = io::qpos_values(entries[0], 11, "was");
  for (std::size_t i = 0; i < got.size(); ++i) {
    const double want = i == 3 * 11 + 8 ? static_cast<double>(1.25f) : was[i];
    EXPECT_EQ(got[i], want) << i;
  }
}

TEST(QposNpz, CsvAndNpzConvertIntoEachOther) {
  TempDir dir;
  const io::RobotModel model = toy_robot();
  const std::vector<io::NpzEntry> entries = {float_array("qpos", "<f8", {3, 11}, qpos_values(3, false))};
  const std::string path = write_npz_file(dir, "clip.npz", entries);
  const io::RobotImport imp = io::import_robot_motion(model, {{path, "clip", io::RobotMotionFormat::npz}}, 0.0);
  const std::string csv = io::export_robot_csv(imp.data.header, imp.source, &imp.npz_arrays[0], 0, imp.data.frames, nullptr);
  const io::JointCsvText t = io::parse_joint_csv(csv, 4, "csv");
  const std::vector<double> q = qpos_values(3, false);
  for (int f = 0; f < 3; ++f) {
    const double* a = &q[static_cast<std::size_t>(f) * 11];
    const double* b = &t.values[static_cast<std::size_t>(f) * 11];
    EXPECT_EQ(b[0], a[0]);
    EXPECT_EQ(b[3], a[4]);  // x
    EXPECT_EQ(b[6], a[3]);  // w last
    for (int k = 7; k < 11; ++k) EXPECT_EQ(b[k], a[k]);
  }
  // and the CSV back into qpos float64 with its frame rate
  const std::string csv_path = dir.file("clip.csv");
  std::ofstream(csv_path, std::ios::binary) << csv;
  const io::RobotImport from_csv = io::import_robot_motion(model, {{csv_path, "clip", io::RobotMotionFormat::csv}}, 24.0);
  const std::vector<io::NpzEntry> npz = io::export_robot_npz(from_csv.data.header, from_csv.source, nullptr, 0, from_csv.data.frames, nullptr);
  ASSERT_EQ(npz.size(), 2u);
  EXPECT_EQ(io::qpos_values(npz[0], 11, "qpos"), q);
  EXPECT_EQ(io::npy_float_at(npz[1].data, npz[1].header, 0), 24.0);
}

TEST(QposNpz, BadInputNamesFileKeyFrameAndColumn) {
  TempDir dir;
  const io::RobotModel model = toy_robot();
  EXPECT_NE(error_of(model, write_npz_file(dir, "a.npz", {float_array("pos", "<f8", {2, 11}, std::vector<double>(22, 0.0))}))
                .find("a.npz: no 'qpos' array (keys: pos)"),
            std::string::npos);
  const std::string wide = error_of(model, write_npz_file(dir, "b.npz", {float_array("qpos", "<f8", {2, 12}, qpos_values(2, false))}));
  EXPECT_NE(wide.find("b.npz:qpos: 12 columns, expected 7 + 4 = 11"), std::string::npos) << wide;
  std::vector<double> v = qpos_values(3, false);
  v[2 * 11 + 9] = std::nan("");
  const std::string nan = error_of(model, write_npz_file(dir, "c.npz", {float_array("qpos", "<f8", {3, 11}, v)}));
  EXPECT_NE(nan.find("c.npz:qpos: frame 2, column 9 is nan"), std::string::npos) << nan;
  const std::string fps = error_of(model, write_npz_file(dir, "d.npz", {float_array("qpos", "<f8", {3, 11}, qpos_values(3, false)),
                                                                       float_array("fps", "<f8", {}, {-1.0})}));
  EXPECT_NE(fps.find("d.npz:fps: expected a positive frame rate"), std::string::npos) << fps;
  const std::string ints = error_of(model, write_npz_file(dir, "e.npz", {float_array("qpos", "<f8", {33}, qpos_values(3, false))}));
  EXPECT_NE(ints.find("e.npz:qpos: expected float32 or float64 [T, 11]"), std::string::npos) << ints;
}

}  // namespace
}  // namespace declash::test
