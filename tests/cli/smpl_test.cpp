// declash import smpl / export smpl end to end: NumPy writes AMASS- and AIST++-layout files, declash
// imports, repairs and exports them, NumPy checks what came back; the real AIST++ clip against an
// independent Rodrigues forward kinematics in double.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>

#include "io/hdf5_reader.hpp"
#include "io/npy_values.hpp"
#include "io/npz_reader.hpp"
#include "engine/scalar_reference.hpp"
#include "engine/skeleton.hpp"
#include "io/smpl_layout.hpp"
#include "tests/cli/smpl_py.hpp"
#include "tests/io/hdf5_test_files.hpp"
#include "tests/support/declash_run.hpp"
#include "tests/support/python_numpy.hpp"

namespace declash::test {
namespace {

using io::testing::TempDir;

#define REQUIRE_NUMPY()                                                       \
  if (python_with_numpy().empty()) GTEST_SKIP() << "no python3 with numpy"; \
  static_cast<void>(0)

std::string py(const TempDir& dir, const std::vector<std::string>& args) {
  std::string out;
  const int code = run_python(dir.file("smpl.py"), kSmplScript, args, &out);
  EXPECT_EQ(code, 0) << out;
  return out;
}

TEST(ImportSmpl, AmassAndAistFoldersRoundTripBitIdentical) {
  REQUIRE_NUMPY();
  TempDir dir;
  const std::string src = dir.file("amass");
  py(dir, {"amass", src});
  for (const char* threads : {"1", "2"}) {
    const std::string h5 = dir.file(std::string("all") + threads + ".h5");
    const ProcessResult r = run_declash_binary({"import", "smpl", src, "-o", h5, "--threads", threads});
    ASSERT_EQ(r.exit_code, 0) << r.describe();
  }
  // the same bytes for any thread count
  std::string out;
  ASSERT_EQ(run_shell("cmp '" + dir.file("all1.h5") + "' '" + dir.file("all2.h5") + "'", out), 0) << out;
  io::Hdf5Reader reader(dir.file("all2.h5"));
  const engine::MotionHeader& h = reader.header();
  ASSERT_EQ(h.clips.size(), 4u);
  EXPECT_EQ(h.clips[0].name, "dance");
  EXPECT_EQ(h.clips[1].name, "subject1/walk_poses");
  EXPECT_EQ(h.clips[2].name, "subject2/big_endian_fortran");
  EXPECT_EQ(h.clips[3].name, "subject2/deep/run_stageii");
  EXPECT_FLOAT_EQ(h.clips[0].fps, 60.0f);
  EXPECT_FLOAT_EQ(h.clips[1].fps, 120.0f);
  EXPECT_FLOAT_EQ(h.clips[2].fps, 30.0f);
  EXPECT_EQ(h.num_frames, 19 + 37 + 11 + 23);
  EXPECT_EQ(h.num_joints(), 24);

  const ProcessResult e = run_declash_binary({"export", "smpl", dir.file("all2.h5"), "-o", dir.file("back")});
  ASSERT_EQ(e.exit_code, 0) << e.describe();
  EXPECT_NE(py(dir, {"compare", src, dir.file("back")}).find("compared 4"), std::string::npos);
  // and through repair, which carries /source
  const ProcessResult rep = run_declash_binary({"repair", dir.file("all2.h5"), "-o", dir.file("rep.h5")});
  ASSERT_EQ(rep.exit_code, 0) << rep.describe();
  ASSERT_EQ(run_declash_binary({"export", "smpl", dir.file("rep.h5"), "-o", dir.file("back_rep")}).exit_code, 0);
}

TEST(ImportSmpl, RepairChangesOnlyBodyPoseOfRepairedAndSmoothedFrames) {
  REQUIRE_NUMPY();
  TempDir dir;
  ASSERT_EQ(run_declash_binary({"generate", "-o", dir.file("g.h5"), "--frames", "400", "--clips", "1", "--colliding", "0.3"}).exit_code, 0);
  py(dir, {"to_aist", dir.file("g.h5"), dir.file("clip.npz")});
  ASSERT_EQ(run_declash_binary({"import", "smpl", dir.file("clip.npz"), "-o", dir.file("clip.h5")}).exit_code, 0);
  const ProcessResult r = run_declash_binary({"repair", dir.file("clip.h5"), "-o", dir.file("rep.h5")});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  ASSERT_EQ(run_declash_binary({"export", "smpl", dir.file("rep.h5"), "-o", dir.file("out")}).exit_code, 0);
  const std::string out = py(dir, {"check_repaired", dir.file("clip.npz"), dir.file("out/clip.npz"), dir.file("rep.h5")});
  EXPECT_NE(out.find("changed frames"), std::string::npos) << out;
}

TEST(ImportSmpl, BodyModelGivesEachClipItsOffsets) {
  REQUIRE_NUMPY();
  TempDir dir;
  py(dir, {"body_model", dir.file("model.npz"), dir.file("clips")});
  const ProcessResult r =
      run_declash_binary({"import", "smpl", dir.file("clips"), "-o", dir.file("m.h5"), "--body-model", dir.file("model.npz")});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_NE(py(dir, {"check_offsets", dir.file("model.npz"), dir.file("clips"), dir.file("m.h5")}).find("offsets ok 2"),
            std::string::npos);
}

TEST(ImportSmpl, BadFilesExit65NamingFileAndKeyAndSkipBadListsThem) {
  REQUIRE_NUMPY();
  TempDir dir;
  const std::string bad = dir.file("bad");
  py(dir, {"bad", bad});
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"b_width.npz", "b_width.npz:poses: expected float32 or float64 [F, 156]"},
      {"c_nan.npz", "c_nan.npz:poses: frame 2, column 7 is NaN"},
      {"d_fps0.npz", "d_fps0.npz:mocap_framerate: frame rate must be a positive number"},
      {"e_truncated.npz", "e_truncated.npz: not a valid .npz"},
      {"f_object.npz", "f_object.npz:gender: object array"},
  };
  for (const auto& [file, message] : cases) {
    const ProcessResult r = run_declash_binary({"import", "smpl", bad + "/" + file, "-o", dir.file("x.h5")});
    EXPECT_EQ(r.exit_code, 65) << file << "\n" << r.describe();
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.file("x.h5")));
  }
  const ProcessResult folder = run_declash_binary({"import", "smpl", bad, "-o", dir.file("x.h5")});
  EXPECT_EQ(folder.exit_code, 65) << folder.describe();
  EXPECT_NE(folder.err.find("--skip-bad"), std::string::npos) << folder.err;
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.h5")));
  const ProcessResult skip = run_declash_binary({"import", "smpl", bad, "-o", dir.file("x.h5"), "--skip-bad"});
  ASSERT_EQ(skip.exit_code, 0) << skip.describe();
  EXPECT_NE(skip.err.find("skipped 5 bad files"), std::string::npos) << skip.err;
  for (const auto& c : cases) EXPECT_NE(skip.err.find(c.second), std::string::npos) << skip.err;
  io::Hdf5Reader reader(dir.file("x.h5"));
  ASSERT_EQ(reader.header().clips.size(), 1u);
  EXPECT_EQ(reader.header().clips[0].name, "a_good");
}

// Rodrigues' formula in double: R = I + sin(a) K + (1 - cos(a)) K^2
Eigen::Matrix3d rodrigues(double x, double y, double z) {
  const double a = std::sqrt(x * x + y * y + z * z);
  if (a < 1e-15) return Eigen::Matrix3d::Identity();
  Eigen::Matrix3d k;
  k << 0, -z / a, y / a, z / a, 0, -x / a, -y / a, x / a, 0;
  return Eigen::Matrix3d::Identity() + std::sin(a) * k + (1 - std::cos(a)) * k * k;
}

TEST(ImportSmpl, RealAistClipMatchesRodriguesForwardKinematics) {
  const std::string clip = std::string(DECLASH_SHARED_DATA) + "/smpl/aist/gWA_sFM_cAll_d26_mWA1_ch09.npz";
  if (!std::filesystem::exists(clip)) GTEST_SKIP() << clip << " is absent (real data, ../shared/datasets/real)";
  TempDir dir;
  ASSERT_EQ(run_declash_binary({"import", "smpl", clip, "-o", dir.file("a.h5")}).exit_code, 0);
  EXPECT_EQ(run_declash_binary({"check", dir.file("a.h5")}).exit_code, 0);
  const ProcessResult rep = run_declash_binary({"repair", dir.file("a.h5"), "-o", dir.file("r.h5")});
  ASSERT_EQ(rep.exit_code, 0) << rep.describe();
  EXPECT_EQ(run_declash_binary({"export", "smpl", dir.file("r.h5"), "-o", dir.file("out")}).exit_code, 0);

  io::Hdf5Reader reader(dir.file("a.h5"));
  const engine::MotionHeader& h = reader.header();
  engine::FrameBlock frames;
  reader.read(0, h.num_frames, frames);
  const engine::Skeleton skel = engine::build_skeleton(h.skeleton, engine::Params{});
  const io::NpzReader npz = io::NpzReader::open_file(clip);
  const io::NpyArray poses = npz.read(npz.find("smpl_poses"));
  const io::NpyArray trans = npz.read(npz.find("smpl_trans"));
  const io::NpyArray scaling = npz.read(npz.find("smpl_scaling"));
  const double scale = io::npy_float_at(scaling.data, scaling.header, 0);
  ASSERT_EQ(poses.header.shape[0], h.num_frames);
  double worst = 0.0;
  std::vector<engine::scalar::Quat<double>> q(24);
  std::vector<engine::scalar::Vec3<double>> x(24);
  std::vector<engine::scalar::Quat<double>> world(24);
  for (std::int64_t f = 0; f < h.num_frames; ++f) {
    for (int j = 0; j < 24; ++j) {
      const float* p = frames.local_rotation.data() + (f * 24 + j) * 4;
      q[static_cast<std::size_t>(j)] = engine::scalar::Quat<double>(p[0], p[1], p[2], p[3]);
    }
    const engine::scalar::Vec3<double> root(frames.root_translation[3 * f], frames.root_translation[3 * f + 1],
                                            frames.root_translation[3 * f + 2]);
    engine::scalar::forward_kinematics<double>(skel, q.data(), root, x.data(), world.data());
    // the independent chain: axis-angle straight from the file, offsets from the JSON table
    std::vector<Eigen::Matrix3d> R(24);
    std::vector<Eigen::Vector3d> X(24);
    const engine::SkeletonSpec mean = io::smpl24_mean_skeleton();
    for (int j = 0; j < 24; ++j) {
      const auto at = static_cast<std::size_t>(f * 72 + 3 * j);
      const Eigen::Matrix3d local = rodrigues(io::npy_float_at(poses.data, poses.header, at), io::npy_float_at(poses.data, poses.header, at + 1),
                                              io::npy_float_at(poses.data, poses.header, at + 2));
      const int parent = mean.joint_parent[static_cast<std::size_t>(j)];
      if (parent < 0) {
        R[0] = local;
        for (int c = 0; c < 3; ++c) X[0][c] = io::npy_float_at(trans.data, trans.header, static_cast<std::size_t>(3 * f + c)) / scale;
        continue;
      }
      const Eigen::Vector3d t(mean.joint_offset[3 * j], mean.joint_offset[3 * j + 1], mean.joint_offset[3 * j + 2]);
      R[j] = R[parent] * local;
      X[j] = X[parent] + R[parent] * t;
    }
    for (int j = 0; j < 24; ++j) worst = std::max(worst, (X[j] - x[static_cast<std::size_t>(j)]).norm());
  }
  EXPECT_LT(worst, 1e-6) << "largest joint position difference, meters";
}

}  // namespace
}  // namespace declash::test
