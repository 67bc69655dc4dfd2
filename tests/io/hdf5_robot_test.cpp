// A robot in a declash file (README, "Robots"): the skeleton's joint frames, degrees of freedom, bone
// names, collider flags and pair list, and /frames/joint_position, written and read back exactly; a
// repair keeps the coordinates of the frames it leaves alone bit for bit, rewrites those it moves so
// that /frames/local_rotation is the FK of /frames/joint_position with every angle in range, and writes
// the same bytes for any thread count.

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>

#include "engine/pipeline/memory_frames.hpp"
#include "engine/pipeline/run_pipeline.hpp"
#include "engine/pipeline/run_summary.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_writer.hpp"
#include "tests/io/hdf5_test_files.hpp"
#include "tests/io/repair_file.hpp"
#include "tests/reference/hinge_robot.hpp"

namespace declash::io {
namespace {

using testing::RawReader;
using testing::TempDir;

constexpr float kLimit = 1.2f;

// clips of the hinge robot: every other frame colliding, the rest near the zero pose
engine::MotionData robot_motion(unsigned seed, std::int64_t frames) {
  std::mt19937 rng(seed);
  engine::MotionData data;
  engine::SkeletonSpec spec = fixtures::hinge_robot(rng, kLimit);
  const std::size_t joints = spec.joint_parent.size();
  spec.bone_name.assign(joints, "");
  spec.bone_name[4] = "left_thigh";
  spec.joint_collides.assign(joints, 1);
  spec.joint_collides[6] = 0;
  const engine::Skeleton skel = engine::build_skeleton(spec, engine::Params{});
  data.header.skeleton = spec;
  data.header.clips = {{"walk", 0, frames / 2, 30.0f}, {"dance", frames / 2, frames - frames / 2, 50.0f}};
  data.header.num_frames = frames;
  int width = 0;
  const std::vector<int> offsets = engine::coordinate_offsets(spec.joint_dof, &width);
  data.frames.resize(frames, static_cast<int>(joints), width);
  std::uniform_real_distribution<double> small(-0.05, 0.05);
  for (std::int64_t f = 0; f < frames; ++f) {
    std::vector<double> angle(joints, 0.0);
    if (f % 2 == 0) angle = fixtures::colliding_angles(spec, skel, rng, kLimit);
    else
      for (std::size_t j = 1; j < joints; ++j) angle[j] = small(rng);
    const auto pose = fixtures::pose_of(spec, angle);
    for (std::size_t j = 0; j < joints; ++j) {
      const float q[4] = {float(pose[j].w()), float(pose[j].x()), float(pose[j].y()), float(pose[j].z())};
      for (int c = 0; c < 4; ++c) data.frames.local_rotation[(static_cast<std::size_t>(f) * joints + j) * 4 + c] = q[c];
      if (spec.joint_dof[j].type == engine::DofType::hinge && j > 0)
        data.frames.joint_position[static_cast<std::size_t>(f * width + offsets[j])] = angle[j];
    }
    for (int c = 0; c < 3; ++c) data.frames.root_translation[static_cast<std::size_t>(3 * f + c)] = c == 2 ? 1.0f : 0.0f;
  }
  return data;
}

void write_motion(const std::string& path, const engine::MotionData& data) {
  engine::MemorySource source(data, 16);
  WriteOptions options;
  options.command = "test";
  Hdf5Writer writer(path, data.header, options);
  engine::PipelineOptions pipeline;
  pipeline.threads = 1;
  engine::run_pipeline(source, writer, engine::Params{}, pipeline);
}

void repair(const std::string& input, const std::string& output, engine::Method method, int threads) {
  engine::Params params;
  params.method = method;
  testing::repair_file(input, output, params, threads, 16);
}

TEST(Hdf5Robot, SkeletonAndJointPositionsRoundTripExactly) {
  const engine::MotionData data = robot_motion(3, 40);
  TempDir dir;
  write_motion(dir.file("robot.h5"), data);
  Hdf5Reader reader(dir.file("robot.h5"));
  const engine::SkeletonSpec& in = data.header.skeleton;
  const engine::SkeletonSpec& out = reader.header().skeleton;
  ASSERT_EQ(out.joint_dof.size(), in.joint_dof.size());
  for (std::size_t j = 0; j < in.joint_dof.size(); ++j) {
    EXPECT_EQ(out.joint_dof[j].type, in.joint_dof[j].type) << j;
    EXPECT_EQ(out.joint_dof[j].axis, in.joint_dof[j].axis) << j;
    EXPECT_EQ(out.joint_dof[j].frame, in.joint_dof[j].frame) << j;
    EXPECT_EQ(out.joint_dof[j].lower, in.joint_dof[j].lower) << j;
    EXPECT_EQ(out.joint_dof[j].upper, in.joint_dof[j].upper) << j;
  }
  EXPECT_EQ(out.bone_name, in.bone_name);
  EXPECT_EQ(out.joint_collides, in.joint_collides);
  engine::FrameBlock block;
  reader.read(0, data.header.num_frames, block);
  ASSERT_EQ(block.joint_position.size(), data.frames.joint_position.size());
  for (std::size_t i = 0; i < block.joint_position.size(); ++i)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(block.joint_position[i]), std::bit_cast<std::uint64_t>(data.frames.joint_position[i])) << i;
}

TEST(Hdf5Robot, ListedPairsRoundTripAndAreExactlyThePairsTested) {
  engine::MotionData data = robot_motion(4, 8);
  data.header.skeleton.listed_pairs = {{"left_knee", "right_knee", "model"}, {"left_thigh", "right_hip_pitch-right_knee", "model"}};
  TempDir dir;
  write_motion(dir.file("robot.h5"), data);
  Hdf5Reader reader(dir.file("robot.h5"));
  const engine::SkeletonSpec& out = reader.header().skeleton;
  ASSERT_EQ(out.listed_pairs.size(), 2u);
  const engine::Skeleton skel = engine::build_skeleton(out, engine::Params{});
  ASSERT_EQ(skel.num_pairs(), 2);
  EXPECT_EQ(engine::pair_name(skel, 0), "left_knee ~ right_knee");
  EXPECT_EQ(engine::pair_name(skel, 1), "left_thigh ~ right_hip_pitch-right_knee");
}

TEST(Hdf5Robot, RepairRewritesOnlyMovedFramesCoordinatesConsistentWithTheirRotations) {
  const engine::MotionData data = robot_motion(5, 64);
  const auto& dofs = data.header.skeleton.joint_dof;
  const std::size_t joints = dofs.size();
  int width = 0;
  const std::vector<int> offsets = engine::coordinate_offsets(dofs, &width);
  const testing::ScopedEpoch epoch("1700000000");
  for (const engine::Method method : {engine::Method::seed, engine::Method::separate}) {
    SCOPED_TRACE(engine::method_name(method));
    TempDir dir;
    write_motion(dir.file("robot.h5"), data);
    repair(dir.file("robot.h5"), dir.file("one.h5"), method, 1);
    repair(dir.file("robot.h5"), dir.file("two.h5"), method, 2);
    EXPECT_EQ(testing::file_bytes(dir.file("one.h5")), testing::file_bytes(dir.file("two.h5")));

    const RawReader out(dir.file("one.h5"));
    const std::vector<double> position = out.numbers("/frames/joint_position");
    const std::vector<double> rotation = out.numbers("/frames/local_rotation");  // xyzw, the writer's default
    const std::vector<double> status = out.numbers("/stats/frames/status");
    int moved = 0;
    for (std::size_t f = 0; f < status.size(); ++f) {
      const auto s = static_cast<engine::FrameStatus>(status[f]);
      const bool changed = s == engine::FrameStatus::repaired || s == engine::FrameStatus::reduced ||
                           s == engine::FrameStatus::smoothed;
      moved += changed ? 1 : 0;
      for (std::size_t j = 1; j < joints; ++j) {
        if (dofs[j].type != engine::DofType::hinge) continue;
        const std::size_t k = f * static_cast<std::size_t>(width) + static_cast<std::size_t>(offsets[j]);
        if (!changed) {
          EXPECT_EQ(std::bit_cast<std::uint64_t>(position[k]), std::bit_cast<std::uint64_t>(data.frames.joint_position[k]))
              << "frame " << f << " joint " << j;
          continue;
        }
        EXPECT_GE(position[k], double(-kLimit) - 1e-6) << "frame " << f << " joint " << j;
        EXPECT_LE(position[k], double(kLimit) + 1e-6) << "frame " << f << " joint " << j;
        const std::array<double, 4> q = engine::joint_local_rotation(dofs[j], &position[k]);
        const double* r = &rotation[(f * joints + j) * 4];
        const double stored[4] = {r[3], r[0], r[1], r[2]};
        const double sign = q[0] * stored[0] + q[1] * stored[1] + q[2] * stored[2] + q[3] * stored[3] < 0 ? -1.0 : 1.0;
        for (int c = 0; c < 4; ++c) EXPECT_NEAR(sign * q[static_cast<std::size_t>(c)], stored[c], 2e-6) << "frame " << f << " joint " << j;
      }
    }
    EXPECT_GT(moved, 8);
  }
}

}  // namespace
}  // namespace declash::io
