// declash pairs --model FILE: a robot description's shapes and pairs, without motion (cli/cmd_pairs.cpp),
// and its errors' exit codes.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/declash_run.hpp"
#include "tests/support/temp_path.hpp"

namespace declash {
namespace {

namespace fs = std::filesystem;

TEST(RobotPairsCli, ListsTheShapesAndTheDescriptionsPairs) {
  const fs::path file = test_support::unique_temp_path("declash_pairs_model", ".urdf");
  std::ofstream(file) << R"(<robot name="arm">
    <link name="base"><collision><geometry><sphere radius="0.05"/></geometry></collision></link>
    <link name="l1"><collision name="upper"><geometry><cylinder radius="0.03" length="0.4"/></geometry></collision></link>
    <link name="l2"><collision name="lower"><origin xyz="0 0 0.2"/><geometry><capsule radius="0.02" length="0.3"/></geometry></collision></link>
    <joint name="shoulder" type="revolute"><origin xyz="0 0 0.1"/><parent link="base"/><child link="l1"/><limit lower="-1" upper="1"/></joint>
    <joint name="elbow" type="revolute"><origin xyz="0 0 0.4"/><parent link="l1"/><child link="l2"/><limit lower="0" upper="2"/></joint>
  </robot>)";
  const test::ProcessResult r = test::run_declash_binary({"pairs", "--model", file.string()});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_NE(r.out.find("URDF \"arm\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("shoulder (hinge [-1, 1] rad)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("upper"), std::string::npos) << r.out;
  // base and l2 are neither one body nor parent and child: their geoms are the one pair
  EXPECT_NE(r.out.find("1 pairs tested (the description's pair rule):\n    base_geom0 ~ lower"), std::string::npos) << r.out;
  fs::remove(file);
}

TEST(RobotPairsCli, BadDescriptionsExit65AndMissingOnes66) {
  const fs::path file = test_support::unique_temp_path("declash_pairs_bad", ".xml");
  std::ofstream(file) << "<mujoco>\n<worldbody>\n<body name=\"b\"><joint name=\"j\" type=\"screw\"/></body>\n</worldbody>\n</mujoco>\n";
  test::ProcessResult r = test::run_declash_binary({"pairs", "--model", file.string()});
  EXPECT_EQ(r.exit_code, 65) << r.describe();
  EXPECT_NE(r.err.find(":3: <joint name=\"j\">: unknown joint type \"screw\""), std::string::npos) << r.err;
  fs::remove(file);
  r = test::run_declash_binary({"pairs", "--model", file.string()});
  EXPECT_EQ(r.exit_code, 66) << r.describe();
}

}  // namespace
}  // namespace declash
