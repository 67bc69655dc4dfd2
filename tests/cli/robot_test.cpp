// declash import robot / export robot / generate --model end to end: CSV and qpos .npz files through an
// HDF5 dataset and back (clean files byte-identical), the frames' FK consistency, bad input exit 65 with
// the file, line and column, a generated corpus checked and repaired, and the real G1 description.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "engine/joint_dof.hpp"
#include "engine/frame_stats.hpp"
#include "io/hdf5_reader.hpp"
#include "io/npy_values.hpp"
#include "io/npz_writer.hpp"
#include "io/robot/joint_csv.hpp"
#include "io/robot/urdf_reader.hpp"
#include "io/stats_reader.hpp"
#include "tests/io/hdf5_test_files.hpp"
#include "tests/support/declash_run.hpp"

namespace declash::test {
namespace {

using io::testing::TempDir;
namespace fs = std::filesystem;

// two legs (hip pitch, knee) and one arm; capsule-like cylinders on the thighs, shins and the torso
const char* const kUrdf = R"(<?xml version="1.0"?>
<robot name="toy">
  <link name="pelvis"><collision><origin xyz="0 0 0.15"/><geometry><cylinder radius="0.08" length="0.2"/></geometry></collision></link>
  <link name="l_thigh"><collision><origin xyz="0 0 -0.2"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision></link>
  <link name="l_shin"><collision><origin xyz="0 0 -0.2"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision></link>
  <link name="r_thigh"><collision><origin xyz="0 0 -0.2"/><geometry><cylinder radius="0.05" length="0.3"/></geometry></collision></link>
  <link name="r_shin"><collision><origin xyz="0 0 -0.2"/><geometry><cylinder radius="0.04" length="0.3"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="0 0 -0.15"/><geometry><sphere radius="0.04"/></geometry></collision></link>
  <joint name="l_hip" type="revolute"><parent link="pelvis"/><child link="l_thigh"/><origin xyz="0 0.1 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="1" velocity="1"/></joint>
  <joint name="l_knee" type="revolute"><parent link="l_thigh"/><child link="l_shin"/><origin xyz="0 0 -0.4"/><axis xyz="0 1 0"/><limit lower="0" upper="2.2" effort="1" velocity="1"/></joint>
  <joint name="r_hip" type="revolute"><parent link="pelvis"/><child link="r_thigh"/><origin xyz="0 -0.1 0"/><axis xyz="1 0 0"/><limit lower="-0.8" upper="0.8" effort="1" velocity="1"/></joint>
  <joint name="r_knee" type="revolute"><parent link="r_thigh"/><child link="r_shin"/><origin xyz="0 0 -0.4"/><axis xyz="0 1 0"/><limit lower="0" upper="2.2" effort="1" velocity="1"/></joint>
  <joint name="shoulder" type="revolute"><parent link="pelvis"/><child link="arm"/><origin xyz="0 0.2 0.3" rpy="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
</robot>
)";

std::string write_text(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// rows of the toy robot: root, then l_hip l_knee r_hip r_knee shoulder (URDF document order)
std::string toy_csv(int frames, const char* eol, double phase) {
  std::string text;
  char buf[512];
  for (int f = 0; f < frames; ++f) {
    const double s = 0.1 * f + phase;
    std::snprintf(buf, sizeof buf, "%.6f,%.6f,0.9,0,0,%.7f,%.7f,%.5f,%.5f,%.5f,%.5f,%.5f%s", 0.01 * f, -0.002 * f, std::sin(0.01 * f),
                  std::cos(0.01 * f), 0.5 * std::sin(s), 1.0 + std::sin(2 * s), -0.5 * std::sin(s), 1.0 - std::sin(2 * s), std::cos(s), eol);
    text += buf;
  }
  return text;
}

bool has_model_readers(const ProcessResult& r) {
  return r.err.find("has no URDF reader") == std::string::npos && r.err.find("has no MJCF reader") == std::string::npos;
}

#define REQUIRE_READERS(result)                                                                          \
  if (!has_model_readers(result)) GTEST_SKIP() << "this build has no URDF / MJCF reader yet";   \
  static_cast<void>(0)

TEST(RobotMotion, CsvFolderRoundTripsByteIdentical) {
  TempDir dir;
  const std::string urdf = write_text(dir.file("toy.urdf"), kUrdf);
  const std::string a = write_text(dir.file("in/walk.csv"), toy_csv(40, "\n", 0.0));
  const std::string b = write_text(dir.file("in/sub/kick.csv"), toy_csv(25, "\r\n", 1.0).substr(0, toy_csv(25, "\r\n", 1.0).size() - 2));
  const ProcessResult imp = run_declash_binary({"import", "robot", "--model", urdf, dir.file("in"), "-o", dir.file("m.h5")});
  REQUIRE_READERS(imp);
  ASSERT_EQ(imp.exit_code, 0) << imp.describe();
  {
    io::Hdf5Reader reader(dir.file("m.h5"));
    const engine::MotionHeader& h = reader.header();
    ASSERT_EQ(h.clips.size(), 2u);
    EXPECT_EQ(h.clips[0].name, "sub/kick");
    EXPECT_EQ(h.clips[1].name, "walk");
    EXPECT_FLOAT_EQ(h.clips[1].fps, 30.0f);
    EXPECT_EQ(h.num_frames, 65);
  }
  const ProcessResult exp = run_declash_binary({"export", "robot", dir.file("m.h5"), "-o", dir.file("out")});
  ASSERT_EQ(exp.exit_code, 0) << exp.describe();
  EXPECT_EQ(read_text(dir.file("out/walk.csv")), read_text(a));
  EXPECT_EQ(read_text(dir.file("out/sub/kick.csv")), read_text(b));
  // the same numbers as qpos (w first), and that .npz back to the same CSV values
  ASSERT_EQ(run_declash_binary({"export", "robot", dir.file("m.h5"), "-o", dir.file("npz"), "--format", "npz"}).exit_code, 0);
  ASSERT_TRUE(fs::exists(dir.file("npz/walk.npz")));
  const ProcessResult again = run_declash_binary({"import", "robot", "--model", urdf, dir.file("npz/walk.npz"), "-o", dir.file("n.h5")});
  ASSERT_EQ(again.exit_code, 0) << again.describe();
  ASSERT_EQ(run_declash_binary({"export", "robot", dir.file("n.h5"), "-o", dir.file("csv2"), "--format", "csv"}).exit_code, 0);
  io::Hdf5Reader first(dir.file("m.h5")), second(dir.file("n.h5"));
  engine::FrameBlock x, y;
  first.read(first.header().clips[1].start, 40, x);
  second.read(0, 40, y);
  EXPECT_EQ(x.local_rotation, y.local_rotation);
  EXPECT_EQ(x.root_translation, y.root_translation);
}

TEST(RobotMotion, FramesAreTheForwardKinematicsOfTheAngles) {
  TempDir dir;
  const std::string urdf = write_text(dir.file("toy.urdf"), kUrdf);
  const std::string csv = write_text(dir.file("walk.csv"), toy_csv(10, "\n", 0.3));
  const ProcessResult imp = run_declash_binary({"import", "robot", "--model", urdf, csv, "-o", dir.file("m.h5"), "--fps", "50"});
  REQUIRE_READERS(imp);
  ASSERT_EQ(imp.exit_code, 0) << imp.describe();
  io::Hdf5Reader reader(dir.file("m.h5"));
  const engine::MotionHeader& h = reader.header();
  EXPECT_FLOAT_EQ(h.clips[0].fps, 50.0f);
  engine::FrameBlock fr;
  reader.read(0, 10, fr);
  if (h.skeleton.joint_dof.empty() || fr.joint_position.empty())
    GTEST_SKIP() << "the HDF5 file does not hold /skeleton/dof_type and /frames/joint_position yet";
  int p = 0;
  const std::vector<int> offset = engine::coordinate_offsets(h.skeleton.joint_dof, &p);
  ASSERT_EQ(p, 5);
  const std::size_t J = static_cast<std::size_t>(h.num_joints());
  for (std::size_t f = 0; f < 10; ++f)
    for (std::size_t j = 1; j < J; ++j) {
      const std::array<double, 4> r = engine::joint_local_rotation(h.skeleton.joint_dof[j], &fr.joint_position[f * 5 + static_cast<std::size_t>(offset[j])]);
      for (std::size_t k = 0; k < 4; ++k) EXPECT_EQ(fr.local_rotation[(f * J + j) * 4 + k], static_cast<float>(r[k]));
    }
}

TEST(RobotMotion, BadFilesExit65NamingFileLineAndColumn) {
  TempDir dir;
  const std::string urdf = write_text(dir.file("toy.urdf"), kUrdf);
  struct Case {
    const char* name;
    std::string text;
    std::string message;
  };
  const std::string good = "0,0,0.9,0,0,0,1,0.1,0.2,0.3,0.4,0.5\n";
  const std::vector<Case> cases = {
      {"cols.csv", good + "0,0,0.9,0,0,0,1,0.1,0.2,0.3,0.4\n", "cols.csv:2: 11 columns, expected 7 + 5 = 12"},
      {"nan.csv", good + good + "0,0,0.9,0,0,0,1,0.1,NaN,0.3,0.4,0.5\n", "nan.csv:3, column 9: NaN is not a finite number"},
      {"garbage.csv", "0,0,0.9,0,0,0,1,0.1,0.2,zero,0.4,0.5\n", "garbage.csv:1, column 10: 'zero' is not a number"},
      {"empty.csv", "", "empty.csv: empty (no rows)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string file = write_text(dir.file(c.name), c.text);
    const ProcessResult r = run_declash_binary({"import", "robot", "--model", urdf, file, "-o", dir.file("bad.h5")});
    REQUIRE_READERS(r);
    EXPECT_EQ(r.exit_code, 65) << r.describe();
    EXPECT_NE(r.err.find(c.message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir.file("bad.h5")));
  }
  const ProcessResult missing = run_declash_binary({"import", "robot", "--model", urdf, dir.file("none.csv"), "-o", dir.file("bad.h5")});
  EXPECT_EQ(missing.exit_code, 66) << missing.describe();
  const ProcessResult no_model = run_declash_binary({"import", "robot", "--model", dir.file("none.urdf"), dir.file("nan.csv"), "-o", dir.file("bad.h5")});
  EXPECT_EQ(no_model.exit_code, 66) << no_model.describe();
  // export of a dataset that was not imported from robot motion
  ASSERT_EQ(run_declash_binary({"generate", "-o", dir.file("g.h5"), "--frames", "20", "--clips", "1"}).exit_code, 0);
  const ProcessResult exp = run_declash_binary({"export", "robot", dir.file("g.h5"), "-o", dir.file("out")});
  EXPECT_EQ(exp.exit_code, 65) << exp.describe();
  EXPECT_NE(exp.err.find("has no /source/robot"), std::string::npos) << exp.err;
}

TEST(RobotMotion, NpzRoundTripsItsBytes) {
  TempDir dir;
  const std::string urdf = write_text(dir.file("toy.urdf"), kUrdf);
  io::NpzEntry qpos;
  qpos.key = "qpos";
  qpos.header.descr = "<f4";
  ASSERT_TRUE(io::parse_npy_descr(qpos.header.descr, qpos.header));
  qpos.header.shape = {30, 12};
  qpos.data.resize(30 * 12 * 4);
  for (std::size_t f = 0; f < 30; ++f) {
    const double s = 0.1 * static_cast<double>(f);
    const double row[12] = {0.0, 0.0, 0.8, std::cos(s / 4), 0.0, 0.0, std::sin(s / 4), 0.3 * std::sin(s), 1.0, -0.3 * std::sin(s), 1.2, 0.5};
    for (std::size_t k = 0; k < 12; ++k) io::npy_set_float(qpos.data, qpos.header, f * 12 + k, row[k]);
  }
  io::NpzEntry fps = qpos;
  fps.key = "fps";
  fps.header.shape = {};
  fps.data.assign(4, '\0');
  io::npy_set_float(fps.data, fps.header, 0, 60.0);
  fps.compressed = true;
  const std::string bytes = io::write_npz({qpos, fps});
  const std::string file = write_text(dir.file("clip.npz"), bytes);
  const ProcessResult imp = run_declash_binary({"import", "robot", "--model", urdf, file, "-o", dir.file("m.h5")});
  REQUIRE_READERS(imp);
  ASSERT_EQ(imp.exit_code, 0) << imp.describe();
  EXPECT_FLOAT_EQ(io::Hdf5Reader(dir.file("m.h5")).header().clips[0].fps, 60.0f);
  ASSERT_EQ(run_declash_binary({"export", "robot", dir.file("m.h5"), "-o", dir.file("out")}).exit_code, 0);
  EXPECT_EQ(read_text(dir.file("out/clip.npz")), bytes);
}

TEST(RobotMotion, GeneratedCorpusIsCheckedAndRepaired) {
  TempDir dir;
  const std::string urdf = write_text(dir.file("toy.urdf"), kUrdf);
  const ProcessResult gen = run_declash_binary({"generate", "--skeleton", "model", "--model", urdf, "-o", dir.file("g.h5"), "--frames", "600",
                                                "--clips", "2", "--colliding", "0.4", "--seed", "7"});
  REQUIRE_READERS(gen);
  ASSERT_EQ(gen.exit_code, 0) << gen.describe();
  // deterministic for a seed
  ASSERT_EQ(run_declash_binary({"generate", "--skeleton", "model", "--model", urdf, "-o", dir.file("g2.h5"), "--frames", "600", "--clips", "2",
                                "--colliding", "0.4", "--seed", "7"})
                .exit_code,
            0);
  EXPECT_EQ(read_text(dir.file("g.h5")), read_text(dir.file("g2.h5")));
  io::Hdf5Reader reader(dir.file("g.h5"));
  engine::FrameBlock fr;
  reader.read(0, 600, fr);
  const engine::MotionHeader& h = reader.header();
  if (!h.skeleton.joint_dof.empty() && !fr.joint_position.empty()) {
    int p = 0;
    const std::vector<int> offset = engine::coordinate_offsets(h.skeleton.joint_dof, &p);
    for (std::size_t f = 0; f < 600; ++f)
      for (std::size_t j = 1; j < h.skeleton.joint_dof.size(); ++j) {
        const engine::JointDof& d = h.skeleton.joint_dof[j];
        if (d.type != engine::DofType::hinge) continue;
        const double q = fr.joint_position[f * static_cast<std::size_t>(p) + static_cast<std::size_t>(offset[j])];
        EXPECT_GE(q, static_cast<double>(d.lower));
        EXPECT_LE(q, static_cast<double>(d.upper));
      }
  }
  const ProcessResult check = run_declash_binary({"check", dir.file("g.h5"), "--json", dir.file("c.json")});
  EXPECT_EQ(check.exit_code, 0) << check.describe();
  const double colliding = json_field(read_text(dir.file("c.json")), "colliding_frames_before");
  EXPECT_GT(colliding, 20.0) << read_text(dir.file("c.json"));
  const ProcessResult repair = run_declash_binary({"repair", dir.file("g.h5"), "-o", dir.file("r.h5")});
  EXPECT_EQ(repair.exit_code, 0) << repair.describe();
}

// Two arms on ball shoulders with 60-degree cones, nothing else that moves: the generator drives the balls
// themselves into collision, and every ball stays within its cone in the generated file and after either
// method's repair (its coordinates and its rotation both).
const char* const kBallArms = R"(<mujoco model="ball_arms">
  <worldbody>
    <body name="torso" pos="0 0 1">
      <freejoint name="root"/>
      <geom name="torso_g" type="capsule" fromto="0 0 -0.3 0 0 0.3" size="0.08"/>
      <body name="l_arm" pos="0 0.15 0.25">
        <joint name="l_shoulder" type="ball" range="0 60"/>
        <geom name="l_arm_g" type="capsule" fromto="0 0 0 0 0 -0.45" size="0.04"/>
      </body>
      <body name="r_arm" pos="0 -0.15 0.25">
        <joint name="r_shoulder" type="ball" range="0 60"/>
        <geom name="r_arm_g" type="capsule" fromto="0 0 0 0 0 -0.45" size="0.04"/>
      </body>
    </body>
  </worldbody>
  <contact><pair geom1="l_arm_g" geom2="r_arm_g"/></contact>
</mujoco>
)";

// the largest turn of any ball joint from its frame, in a file's coordinates and in its rotations
void largest_ball_turns(const std::string& file, double* in_coordinates, double* in_rotations) {
  io::Hdf5Reader reader(file);
  const engine::MotionHeader& h = reader.header();
  engine::FrameBlock fr;
  reader.read(0, h.num_frames, fr);
  int p = 0;
  const std::vector<int> offset = engine::coordinate_offsets(h.skeleton.joint_dof, &p);
  const std::size_t J = h.skeleton.joint_dof.size();
  *in_coordinates = *in_rotations = 0.0;
  for (std::size_t f = 0; f < static_cast<std::size_t>(h.num_frames); ++f)
    for (std::size_t j = 1; j < J; ++j) {
      const engine::JointDof& d = h.skeleton.joint_dof[j];
      if (d.type != engine::DofType::ball) continue;
      const double* c = fr.joint_position.data() + f * static_cast<std::size_t>(p) + static_cast<std::size_t>(offset[j]);
      *in_coordinates = std::max(*in_coordinates, 2.0 * std::atan2(std::sqrt(c[1] * c[1] + c[2] * c[2] + c[3] * c[3]), std::abs(c[0])));
      // F^-1 q of the stored rotation
      const float* q = fr.local_rotation.data() + (f * J + j) * 4;
      const std::array<float, 4>& F = d.frame;
      double w = 0.0, n2 = 0.0;
      for (std::size_t k = 0; k < 4; ++k) {
        w += static_cast<double>(F[k]) * static_cast<double>(q[k]);
        n2 += static_cast<double>(q[k]) * static_cast<double>(q[k]);
      }
      const double n = std::sqrt(n2);
      *in_rotations = std::max(*in_rotations, 2.0 * std::acos(std::min(1.0, std::abs(w) / n)));
    }
}

TEST(RobotMotion, BallJointsAreDrivenIntoCollisionAndStayInTheirCones) {
  TempDir dir;
  const std::string mjcf = write_text(dir.file("arms.xml"), kBallArms);
  const double cone = 60.0 * 3.14159265358979323846 / 180.0;
  double colliding[2] = {0.0, 0.0};
  for (const int driven : {0, 1}) {
    const std::string out = dir.file(driven ? "g.h5" : "calm.h5");
    const ProcessResult gen = run_declash_binary({"generate", "--skeleton", "model", "--model", mjcf, "-o", out, "--frames", "1200",
                                                  "--clips", "2", "--colliding", driven ? "0.4" : "0", "--seed", "5", "-q"});
    REQUIRE_READERS(gen);
    ASSERT_EQ(gen.exit_code, 0) << gen.describe();
    double coords = 0.0, rotations = 0.0;
    largest_ball_turns(out, &coords, &rotations);
    EXPECT_LE(coords, cone + 1e-6);
    EXPECT_LE(rotations, cone + 1e-3);
    const std::string json = dir.file("c" + std::to_string(driven) + ".json");
    ASSERT_EQ(run_declash_binary({"check", out, "--json", json, "-q"}).exit_code, 0);
    colliding[driven] = json_field(read_text(json), "colliding_frames_before");
  }
  // the windows drove the balls: many more colliding frames than the calm swing alone has (136 against 0
  // on x86-64, 72 against 0 on aarch64, whose libm's last bits steer the generator's descent elsewhere)
  EXPECT_GT(colliding[1], colliding[0] + 30.0) << colliding[0] << " / " << colliding[1];
  for (const std::string method : {"seed", "separate"}) {
    SCOPED_TRACE(method);
    const std::string out = dir.file("r_" + method + ".h5");
    const std::string json = dir.file("r_" + method + ".json");
    const ProcessResult r = run_declash_binary({"repair", dir.file("g.h5"), "-o", out, "--method", method, "--json", json, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    double coords = 0.0, rotations = 0.0;
    largest_ball_turns(out, &coords, &rotations);
    EXPECT_LE(coords, cone + 1e-5);
    EXPECT_LE(rotations, cone + 1e-3);
    if (method == "separate") {
      EXPECT_LT(json_field(read_text(json), "colliding_frames_after"), 0.05 * colliding[1]);
    }
  }
}

// Two arms whose forearms telescope on slide joints (MJCF `slide`, URDF `prismatic`): the generator swings
// the shoulders into each other, and a repair may also slide the forearms within their ranges.
const char* const kSlideArms = R"(<mujoco model="slide_arms">
  <worldbody>
    <body name="torso" pos="0 0 1">
      <freejoint name="root"/>
      <geom name="torso_g" type="capsule" fromto="0 0 -0.3 0 0 0.3" size="0.08"/>
      <body name="l_arm" pos="0 0.25 0.25">
        <joint name="l_shoulder" type="hinge" axis="1 0 0" range="-45 45"/>
        <geom name="l_arm_g" type="capsule" fromto="0 0 0 0 0 -0.25" size="0.04"/>
        <body name="l_fore" pos="0 0 -0.25">
          <joint name="l_reach" type="slide" axis="0 0 -1" range="-0.08 0.12"/>
          <geom name="l_fore_g" type="capsule" fromto="0 0 0 0 0 -0.2" size="0.035"/>
        </body>
      </body>
      <body name="r_arm" pos="0 -0.25 0.25">
        <joint name="r_shoulder" type="hinge" axis="1 0 0" range="-45 45"/>
        <geom name="r_arm_g" type="capsule" fromto="0 0 0 0 0 -0.25" size="0.04"/>
        <body name="r_fore" pos="0 0 -0.25">
          <joint name="r_reach" type="slide" axis="0 0 -1" range="-0.08 0.12"/>
          <geom name="r_fore_g" type="capsule" fromto="0 0 0 0 0 -0.2" size="0.035"/>
        </body>
      </body>
    </body>
  </worldbody>
  <contact><pair geom1="l_fore_g" geom2="r_fore_g"/><pair geom1="l_fore_g" geom2="torso_g"/>
           <pair geom1="r_fore_g" geom2="torso_g"/></contact>
</mujoco>
)";

// Slides end to end: every written slide position is within its range, its rotation slot holds its frame
// bit for bit, a frame the repair did not move keeps its coordinates bit for bit, some repaired frame slid,
// and a check of the written file finds what the repair reported (the detection reads the written slides).
TEST(RobotMotion, SlideJointsAreRepairedWithinTheirRanges) {
  TempDir dir;
  const std::string mjcf = write_text(dir.file("arms.xml"), kSlideArms);
  const std::string in = dir.file("g.h5");
  const ProcessResult gen = run_declash_binary({"generate", "--skeleton", "model", "--model", mjcf, "-o", in, "--frames", "1200",
                                                "--clips", "2", "--colliding", "0.4", "--seed", "7", "-q"});
  REQUIRE_READERS(gen);
  ASSERT_EQ(gen.exit_code, 0) << gen.describe();
  EXPECT_EQ(gen.err.find("slide"), std::string::npos) << gen.err;  // no note that slides are held
  const std::string checked = dir.file("g.json");
  ASSERT_EQ(run_declash_binary({"check", in, "--json", checked, "-q"}).exit_code, 0);
  const double colliding = json_field(read_text(checked), "colliding_frames_before");
  EXPECT_GT(colliding, 50.0);
  engine::FrameBlock before;
  io::Hdf5Reader input(in);
  const engine::MotionHeader& h = input.header();
  input.read(0, h.num_frames, before);
  int p = 0;
  const std::vector<int> offset = engine::coordinate_offsets(h.skeleton.joint_dof, &p);
  const std::size_t J = h.skeleton.joint_dof.size(), P = static_cast<std::size_t>(p);
  std::vector<std::size_t> slides;
  for (std::size_t j = 1; j < J; ++j)
    if (h.skeleton.joint_dof[j].type == engine::DofType::slide) slides.push_back(j);
  ASSERT_EQ(slides.size(), 2u);
  for (const std::string method : {"seed", "separate"}) {
    SCOPED_TRACE(method);
    const std::string out = dir.file("r_" + method + ".h5");
    const std::string json = dir.file("r_" + method + ".json");
    const ProcessResult r = run_declash_binary({"repair", in, "-o", out, "--method", method, "--json", json, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    engine::FrameBlock after;
    io::Hdf5Reader(out).read(0, h.num_frames, after);
    io::FrameStatsBlock stats;
    io::FrameStatsReader(out, h.num_frames).read(0, h.num_frames, stats);
    int slid = 0;
    for (std::size_t f = 0; f < static_cast<std::size_t>(h.num_frames); ++f) {
      const bool moved = engine::pose_moved(static_cast<engine::FrameStatus>(stats.status[f]));
      const double* was = before.joint_position.data() + f * P;
      const double* now = after.joint_position.data() + f * P;
      if (!moved) {
        EXPECT_EQ(std::memcmp(was, now, P * sizeof(double)), 0) << "frame " << f << " was not repaired but changed";
      }
      for (const std::size_t j : slides) {
        const engine::JointDof& d = h.skeleton.joint_dof[j];
        const double s = now[offset[j]];
        EXPECT_GE(s, double(d.lower) - 1e-6) << "frame " << f;
        EXPECT_LE(s, double(d.upper) + 1e-6) << "frame " << f;
        EXPECT_EQ(std::memcmp(after.local_rotation.data() + (f * J + j) * 4, d.frame.data(), 4 * sizeof(float)), 0)
            << "frame " << f << ": a slide's rotation is its frame";
        slid += std::abs(s - was[offset[j]]) > 1e-3 ? 1 : 0;
      }
    }
    EXPECT_GT(slid, 0) << "no repair used a slide";
    const std::string again = dir.file("again_" + method + ".json");
    ASSERT_EQ(run_declash_binary({"check", out, "--json", again, "-q"}).exit_code, 0);
    EXPECT_EQ(json_field(read_text(again), "colliding_frames_before"), json_field(read_text(json), "colliding_frames_after"));
    if (method == "separate") {
      // the ones left are the deepest windows (11.5 cm), as with the slides held (measured: 32 of 597 frames
      // left with slides, 29 of 560 with them held)
      EXPECT_LT(json_field(read_text(json), "colliding_frames_after"), 0.1 * colliding);
    }
  }
}

// A robot repaired in parts (--part K/3, both methods) merges to the one-machine file byte for byte: the
// joint coordinates of the frames each part moved travel with its frames.
TEST(RobotMotion, RepairedPartsMergeToTheOneMachineBytes) {
  TempDir dir;
  const std::string urdf = write_text(dir.file("toy.urdf"), kUrdf);
  const std::string in = dir.file("g.h5");
  const ProcessResult gen = run_declash_binary({"generate", "--skeleton", "model", "--model", urdf, "-o", in, "--frames", "3000",
                                                "--clips", "7", "--colliding", "0.4", "--seed", "11", "-q"});
  REQUIRE_READERS(gen);
  ASSERT_EQ(gen.exit_code, 0) << gen.describe();
  for (const std::string method : {"seed", "separate"}) {
    SCOPED_TRACE(method);
    const std::string whole = dir.file("whole_" + method + ".h5");
    ASSERT_EQ(run_declash_binary({"repair", in, "-o", whole, "--method", method, "-q"}).exit_code, 0);
    std::vector<std::string> merge{"merge"};
    for (int k = 1; k <= 3; ++k) {
      const std::string part = dir.file(method + "_part" + std::to_string(k) + ".h5");
      const ProcessResult r = run_declash_binary({"repair", in, "-o", part, "--part", std::to_string(k) + "/3", "--method", method, "-q"});
      ASSERT_EQ(r.exit_code, 0) << r.describe();
      merge.push_back(part);
    }
    const std::string merged = dir.file("merged_" + method + ".h5");
    merge.insert(merge.end(), {"-o", merged, "-q"});
    const ProcessResult r = run_declash_binary(merge);
    ASSERT_EQ(r.exit_code, 0) << r.describe();
    EXPECT_TRUE(read_text(merged) == read_text(whole)) << merged << " differs from " << whole;
    // the repair moved coordinates, so the merge carried changed values, not only the input's
    engine::FrameBlock before, after;
    io::Hdf5Reader(in).read(0, 3000, before);
    io::Hdf5Reader(merged).read(0, 3000, after);
    ASSERT_FALSE(after.joint_position.empty());
    EXPECT_NE(before.joint_position, after.joint_position);
  }
}

TEST(RobotMotion, RepairedCsvDiffersOnlyInRepairedFrames) {
  TempDir dir;
  const std::string urdf = write_text(dir.file("toy.urdf"), kUrdf);
  const ProcessResult gen = run_declash_binary({"generate", "--skeleton", "model", "--model", urdf, "-o", dir.file("g.h5"), "--frames", "300",
                                                "--clips", "1", "--colliding", "0.5", "--seed", "3"});
  REQUIRE_READERS(gen);
  ASSERT_EQ(gen.exit_code, 0) << gen.describe();
  // the generated angles as a CSV in the description's joint order
  const io::RobotModel model = io::read_urdf(urdf);
  io::Hdf5Reader g(dir.file("g.h5"));
  engine::FrameBlock fr;
  g.read(0, 300, fr);
  const int p = g.header().num_coordinates();
  ASSERT_EQ(fr.joint_position.size(), static_cast<std::size_t>(300 * p));
  const std::vector<int> offset = engine::coordinate_offsets(model.skeleton.joint_dof);
  std::string csv;
  const std::size_t J = static_cast<std::size_t>(g.header().num_joints());
  for (std::size_t f = 0; f < 300; ++f) {
    const float* q = &fr.local_rotation[f * J * 4];
    const double row[7] = {fr.root_translation[f * 3], fr.root_translation[f * 3 + 1], fr.root_translation[f * 3 + 2], q[1], q[2], q[3], q[0]};
    for (int k = 0; k < 7; ++k) csv += (k ? "," : "") + io::csv_number(row[k]);
    for (const std::int32_t j : model.coordinate_skeleton_joint)
      csv += "," + io::csv_number(fr.joint_position[f * static_cast<std::size_t>(p) + static_cast<std::size_t>(offset[static_cast<std::size_t>(j)])]);
    csv += "\n";
  }
  const std::string file = write_text(dir.file("in/clip.csv"), csv);
  ASSERT_EQ(run_declash_binary({"import", "robot", "--model", urdf, file, "-o", dir.file("m.h5")}).exit_code, 0);
  const ProcessResult rep = run_declash_binary({"repair", dir.file("m.h5"), "-o", dir.file("r.h5")});
  ASSERT_EQ(rep.exit_code, 0) << rep.describe();
  const ProcessResult exp = run_declash_binary({"export", "robot", dir.file("r.h5"), "-o", dir.file("out")});
  ASSERT_EQ(exp.exit_code, 0) << exp.describe();
  const io::JointCsvText before = io::parse_joint_csv(csv, 5, "in");
  const io::JointCsvText after = io::parse_joint_csv(read_text(dir.file("out/clip.csv")), 5, "out");
  ASSERT_EQ(after.frames, 300);
  io::Hdf5Reader a(dir.file("m.h5")), b(dir.file("r.h5"));
  engine::FrameBlock x, y;
  a.read(0, 300, x);
  b.read(0, 300, y);
  int repaired = 0;
  for (std::size_t f = 0; f < 300; ++f) {
    bool moved = false;
    for (std::size_t i = 0; i < J * 4; ++i) moved |= x.local_rotation[f * J * 4 + i] != y.local_rotation[f * J * 4 + i];
    repaired += moved ? 1 : 0;
    EXPECT_EQ(after.lines[f] != before.lines[f], moved) << "frame " << f;
    for (std::size_t k = 0; k < 7; ++k) EXPECT_EQ(after.values[f * 12 + k], before.values[f * 12 + k]);  // the root never moves
    // every written angle inside its range
    for (std::size_t c = 0; c < model.coordinate_skeleton_joint.size(); ++c) {
      const engine::JointDof& d = model.skeleton.joint_dof[static_cast<std::size_t>(model.coordinate_skeleton_joint[c])];
      EXPECT_GE(after.values[f * 12 + 7 + c], static_cast<double>(d.lower) - 1e-9);
      EXPECT_LE(after.values[f * 12 + 7 + c], static_cast<double>(d.upper) + 1e-9);
    }
  }
  EXPECT_GT(repaired, 10);
}

TEST(RobotMotion, RealG1DescriptionRoundTrip) {
  const fs::path dir_g1 = fs::path(DECLASH_SHARED_DATA) / "robots/g1";
  const fs::path urdf = dir_g1 / "g1_29dof_rev_1_0.urdf", mjcf = dir_g1 / "g1_29dof_rev_1_0.xml";
  if (!fs::exists(urdf)) GTEST_SKIP() << urdf << " is absent";
  TempDir dir;
  // a generated corpus of the G1, every angle within its range, checked
  const ProcessResult gen = run_declash_binary({"generate", "--skeleton", "g1", "--model", urdf.string(), "-o", dir.file("g.h5"), "--frames",
                                                "300", "--clips", "1", "--colliding", "0.5"});
  ASSERT_EQ(gen.exit_code, 0) << gen.describe();
  {
    io::Hdf5Reader reader(dir.file("g.h5"));
    const engine::MotionHeader& h = reader.header();
    EXPECT_EQ(h.num_coordinates(), 29);
    engine::FrameBlock fr;
    reader.read(0, 300, fr);
    const std::vector<int> offset = engine::coordinate_offsets(h.skeleton.joint_dof);
    for (std::size_t f = 0; f < 300; ++f)
      for (std::size_t j = 1; j < h.skeleton.joint_dof.size(); ++j) {
        const engine::JointDof& d = h.skeleton.joint_dof[j];
        if (d.type != engine::DofType::hinge) continue;
        const double q = fr.joint_position[f * 29 + static_cast<std::size_t>(offset[j])];
        ASSERT_GE(q, static_cast<double>(d.lower)) << h.skeleton.joint_name[j];
        ASSERT_LE(q, static_cast<double>(d.upper)) << h.skeleton.joint_name[j];
      }
  }
  const ProcessResult check = run_declash_binary({"check", dir.file("g.h5"), "--json", dir.file("c.json")});
  ASSERT_EQ(check.exit_code, 0) << check.describe();
  EXPECT_GT(json_field(read_text(dir.file("c.json")), "colliding_frames_before"), 0.0) << read_text(dir.file("c.json"));
  // 29 angles a row, through both descriptions
  std::string csv;
  for (int f = 0; f < 20; ++f) {
    csv += "0,0,0.79,0,0,0,1";
    for (int k = 0; k < 29; ++k) csv += "," + std::to_string(0.01 * ((f + k) % 7));
    csv += "\n";
  }
  const std::string file = write_text(dir.file("dance.csv"), csv);
  for (const fs::path& model : {urdf, mjcf}) {
    SCOPED_TRACE(model.string());
    const ProcessResult imp = run_declash_binary({"import", "robot", "--model", model.string(), file, "-o", dir.file("d.h5"), "--force"});
    if (!has_model_readers(imp)) continue;  // the MJCF reader is not in this build yet
    ASSERT_EQ(imp.exit_code, 0) << imp.describe();
    ASSERT_EQ(run_declash_binary({"export", "robot", dir.file("d.h5"), "-o", dir.file("out"), "--force"}).exit_code, 0);
    EXPECT_EQ(read_text(dir.file("out/dance.csv")), csv);
  }
}

}  // namespace
}  // namespace declash::test
