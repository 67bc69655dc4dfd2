// io/robot/urdf_reader: hand-made URDFs against hand-computed transforms (matrices, not the reader's
// quaternions), the skeleton layout of io/robot/robot_model.hpp, and bad input.

#include "io/robot/urdf_reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <filesystem>
#include <fstream>

#include "io/error.hpp"
#include "io/robot/robot_reader.hpp"
#include "tests/io/robot_fk.hpp"
#include "tests/support/temp_path.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;
using test::Mat3;
using test::Vec3d;

constexpr double kPi = 3.14159265358979323846;

// base -(j1 revolute)- l1 -(jf fixed)- l2 -(j3 continuous)- l3
const char* kArm = R"(<?xml version="1.0"?>
<robot name="arm">
  <link name="base">
    <collision><origin xyz="0 0 0.1"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="l1">
    <visual><geometry><mesh filename="package://nowhere/l1.stl"/></geometry></visual>
    <collision name="c1"><origin xyz="0 0 0.2"/><geometry><cylinder radius="0.03" length="0.4"/></geometry></collision>
    <collision><geometry><mesh filename="meshes/missing.stl"/></geometry></collision>
  </link>
  <link name="l2"/>
  <link name="l3">
    <collision><origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/><geometry><box size="0.1 0.2 0.6"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <origin xyz="0 0 0.3" rpy="0.1 0.2 0.3"/>
    <parent link="base"/><child link="l1"/>
    <axis xyz="0 2 0"/>
    <limit lower="-1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="jf" type="fixed">
    <origin xyz="0 0 0.4" rpy="0 0 1.5707963267948966"/>
    <parent link="l1"/><child link="l2"/>
  </joint>
  <joint name="j3" type="continuous">
    <origin xyz="0.1 0 0"/>
    <parent link="l2"/><child link="l3"/>
    <axis xyz="1 0 0"/>
  </joint>
</robot>
)";

Mat3 rpy(double r, double p, double y) { return test::mat_mul(test::rot_z(y), test::mat_mul(test::rot_y(p), test::rot_x(r))); }

Vec3d add(const Vec3d& a, const Vec3d& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }

void expect_near(const Vec3d& got, const Vec3d& want, double tol, const std::string& what) {
  EXPECT_LT(test::distance(got, want), tol) << what << ": got (" << got[0] << ", " << got[1] << ", " << got[2]
                                            << "), want (" << want[0] << ", " << want[1] << ", " << want[2] << ")";
}

TEST(RobotUrdf, LayoutOfBodiesGeomsAndPairs) {
  const RobotModel m = read_urdf_text(kArm, "arm.urdf");
  const engine::SkeletonSpec& s = m.skeleton;
  EXPECT_EQ(m.name, "arm");
  // bodies first (l2 folded into l1's body), then two helper joints per primitive geom
  const std::vector<std::string> names{"base", "j1", "j3", "base_geom0:a", "base_geom0", "c1:a", "c1", "l3_geom0:a", "l3_geom0"};
  EXPECT_EQ(s.joint_name, names);
  EXPECT_EQ(s.joint_parent, (std::vector<std::int32_t>{-1, 0, 1, 0, 3, 1, 5, 2, 7}));
  EXPECT_EQ(m.coordinate_joint, (std::vector<std::string>{"j1", "j3"}));
  EXPECT_EQ(m.coordinate_skeleton_joint, (std::vector<std::int32_t>{1, 2}));
  EXPECT_EQ(s.joint_dof[0].type, engine::DofType::free);
  EXPECT_EQ(s.joint_dof[1].type, engine::DofType::hinge);
  EXPECT_FLOAT_EQ(s.joint_dof[1].axis[1], 1.0f);  // normalised
  EXPECT_FLOAT_EQ(s.joint_dof[1].lower, -1.0f);
  EXPECT_FLOAT_EQ(s.joint_dof[1].upper, 1.5f);
  EXPECT_FALSE(s.joint_dof[2].limited());  // continuous
  for (int j = 3; j < 9; ++j) EXPECT_EQ(s.joint_dof[j].type, engine::DofType::fixed);
  // only geoms collide, each as the bone into "<geom>"
  EXPECT_EQ(s.bone_collides, (std::vector<std::uint8_t>{0, 0, 0, 0, 1, 0, 1, 0, 1}));
  EXPECT_EQ(s.joint_collides, std::vector<std::uint8_t>(9, 0));
  EXPECT_FLOAT_EQ(s.bone_radius[4], 0.05f);
  EXPECT_FLOAT_EQ(s.bone_radius[6], 0.03f);
  EXPECT_NEAR(s.bone_radius[8], std::sqrt(0.05 * 0.05 + 0.1 * 0.1), 1e-7);
  EXPECT_EQ(s.bone_name[6], "c1");
  // base vs l3 only: base-c1 and c1-l3 are parent and child
  ASSERT_EQ(s.listed_pairs.size(), 1u);
  EXPECT_EQ(s.listed_pairs[0].a, "base_geom0");
  EXPECT_EQ(s.listed_pairs[0].b, "l3_geom0");
  // the meshes are noted, not opened
  EXPECT_TRUE(std::any_of(m.notes.begin(), m.notes.end(), [](const std::string& n) { return n.find("mesh") != std::string::npos; }));
  EXPECT_TRUE(std::any_of(m.notes.begin(), m.notes.end(), [](const std::string& n) { return n.find("box l3_geom0") != std::string::npos; }));
}

TEST(RobotUrdf, ForwardKinematicsMatchesHandComputedTransforms) {
  const RobotModel m = read_urdf_text(kArm, "arm.urdf");
  const engine::SkeletonSpec& s = m.skeleton;
  for (const auto& [q1, q3] : std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.7, -1.9}, {-0.4, 2.5}}) {
    const test::WorldPose w = test::robot_fk(s, {{"j1", q1}, {"j3", q3}});
    // by hand: each joint is Trans(xyz) Rz Ry Rx, then its motion about the axis
    const Vec3d p1{0, 0, 0.3};
    const Mat3 r1 = test::mat_mul(rpy(0.1, 0.2, 0.3), test::rot_y(q1));
    const Vec3d p2 = add(p1, test::mat_apply(r1, {0, 0, 0.4}));
    const Mat3 r2 = test::mat_mul(r1, test::rot_z(kPi / 2));
    const Vec3d p3 = add(p2, test::mat_apply(r2, {0.1, 0, 0}));
    const Mat3 r3 = test::mat_mul(r2, test::rot_x(q3));
    const double tol = 1e-6;
    expect_near(w.pos[1], p1, tol, "j1");
    expect_near(w.pos[2], p3, tol, "j3");
    expect_near(w.pos[3], {0, 0, 0.1}, tol, "sphere");
    expect_near(w.pos[4], {0, 0, 0.1}, tol, "sphere");
    expect_near(w.pos[5], add(p1, test::mat_apply(r1, {0, 0, 0.0})), tol, "c1:a");
    expect_near(w.pos[6], add(p1, test::mat_apply(r1, {0, 0, 0.4})), tol, "c1");
    // the box's longest side (z, 0.6) turned onto the link's x by the collision origin's pitch
    const Mat3 rb = test::mat_mul(r3, test::rot_y(kPi / 2));
    expect_near(w.pos[7], add(add(p3, test::mat_apply(r3, {0.05, 0, 0})), test::mat_apply(rb, {0, 0, -0.3})), tol, "box a");
    expect_near(w.pos[8], add(add(p3, test::mat_apply(r3, {0.05, 0, 0})), test::mat_apply(rb, {0, 0, 0.3})), tol, "box b");
  }
}

TEST(RobotUrdf, RpyIsFixedAxisRollPitchYaw) {
  const char* text = R"(<robot name="r"><link name="a"/><link name="b"/>
    <joint name="j" type="revolute"><origin rpy="0.3 -0.5 1.1"/><parent link="a"/><child link="b"/><limit lower="0" upper="1"/></joint></robot>)";
  const RobotModel m = read_urdf_text(text, "r.urdf");
  const auto& f = m.skeleton.joint_dof[1].frame;
  const Mat3 got = test::mat_from_quat(f[0], f[1], f[2], f[3]);
  const Mat3 want = rpy(0.3, -0.5, 1.1);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[i][k], want[i][k], 1e-6) << i << "," << k;
}

TEST(RobotUrdf, PlaceholderWorldRootIsDropped) {
  const char* text = R"(<robot name="r"><link name="world"/><link name="pelvis"/><link name="leg"/>
    <joint name="float" type="floating"><origin xyz="0 0 1"/><parent link="world"/><child link="pelvis"/></joint>
    <joint name="hip" type="revolute"><parent link="pelvis"/><child link="leg"/><limit lower="-1" upper="1"/></joint></robot>)";
  const RobotModel m = read_urdf_text(text, "r.urdf");
  EXPECT_EQ(m.skeleton.joint_name, (std::vector<std::string>{"pelvis", "hip"}));
  EXPECT_FLOAT_EQ(m.skeleton.joint_offset[2], 1.0f);
  EXPECT_EQ(m.coordinate_joint, (std::vector<std::string>{"hip"}));
}

TEST(RobotUrdf, MeshOnlyFallsBackToTheLinkTreeWithAWarning) {
  const char* text = R"(<robot name="r"><link name="a"><collision><geometry><mesh filename="a.stl"/></geometry></collision></link>
    <link name="b"/><joint name="j" type="revolute"><origin xyz="0 0 0.5"/><parent link="a"/><child link="b"/><limit lower="-1" upper="1"/></joint></robot>)";
  const RobotModel m = read_urdf_text(text, "r.urdf");
  EXPECT_EQ(m.skeleton.joint_name.size(), 2u);
  EXPECT_TRUE(m.skeleton.joint_radius.empty());
  EXPECT_TRUE(m.skeleton.joint_collides.empty());
  EXPECT_TRUE(m.skeleton.listed_pairs.empty());
  EXPECT_TRUE(std::any_of(m.notes.begin(), m.notes.end(), [](const std::string& n) { return n.rfind("warning", 0) == 0; }));
}

TEST(RobotUrdf, PrimitivesOnAFewLinksOfAMeshRobotAreNotUsed) {
  // as the G1 URDF: primitives on one link, meshes only on two
  const char* text = R"(<robot name="r">
    <link name="a"><collision><geometry><mesh filename="a.stl"/></geometry></collision></link>
    <link name="b"><collision><geometry><mesh filename="b.stl"/></geometry></collision></link>
    <link name="c"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
    <joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1"/></joint>
    <joint name="k" type="revolute"><parent link="b"/><child link="c"/><limit lower="-1" upper="1"/></joint></robot>)";
  const RobotModel m = read_urdf_text(text, "r.urdf");
  EXPECT_EQ(m.skeleton.joint_name.size(), 3u);
  EXPECT_TRUE(m.skeleton.listed_pairs.empty());
  EXPECT_TRUE(m.skeleton.bone_collides.empty());
  EXPECT_TRUE(std::any_of(m.notes.begin(), m.notes.end(), [](const std::string& n) {
    return n.find("primitive collision geoms on 1 links, meshes only on 2") != std::string::npos;
  }));
}

TEST(RobotUrdf, ReadRobotTellsTheFormatsApartByTheirRoot) {
  const fs::path file = test_support::unique_temp_path("declash_robot_dispatch", ".xml");
  std::ofstream(file) << kArm;
  EXPECT_EQ(read_robot(file).format, RobotFormat::urdf);  // a URDF, whatever its extension
  std::ofstream(file) << "<mujoco><worldbody><body name=\"b\"/></worldbody></mujoco>";
  EXPECT_EQ(read_robot(file).format, RobotFormat::mjcf);
  std::ofstream(file) << "<sdf/>";
  EXPECT_THROW((void)read_robot(file), Error);
  fs::remove(file);
}

// the message of the io::Error `text` raises, or "" when it loads
std::string error_of(const std::string& text) {
  try {
    (void)read_urdf_text(text, "bad.urdf");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    return e.what();
  }
  return "";
}

std::string two_links(const std::string& joint) {
  return "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n" + joint + "\n</robot>";
}

TEST(RobotUrdf, BadInputNamesFileLineAndElement) {
  std::string e = error_of(two_links(R"(<joint name="j" type="screw"><parent link="a"/><child link="b"/></joint>)"));
  EXPECT_NE(e.find("bad.urdf:4: <joint name=\"j\">"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown joint type \"screw\""), std::string::npos) << e;
  e = error_of(two_links(R"(<joint name="j" type="fixed"><parent link="a"/><child link="c"/></joint>)"));
  EXPECT_NE(e.find("no link named \"c\""), std::string::npos) << e;
  e = error_of(two_links(R"(<joint name="j" type="fixed"><parent link="a"/></joint>)"));
  EXPECT_NE(e.find("<child link"), std::string::npos) << e;
  e = error_of(two_links(R"(<joint name="j" type="fixed"><origin xyz="0 nan 0"/><parent link="a"/><child link="b"/></joint>)"));
  EXPECT_NE(e.find("<origin>: attribute xyz=\"0 nan 0\""), std::string::npos) << e;
  e = error_of(two_links(R"(<joint name="j" type="fixed"><origin xyz="0 0"/><parent link="a"/><child link="b"/></joint>)"));
  EXPECT_NE(e.find("expected 3 numbers, got 2"), std::string::npos) << e;
  e = error_of(two_links(R"(<joint name="j" type="fixed"><origin xyz="0 0 1x"/><parent link="a"/><child link="b"/></joint>)"));
  EXPECT_NE(e.find("finite numbers"), std::string::npos) << e;
  e = error_of(two_links(R"(<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 0"/></joint>)"));
  EXPECT_NE(e.find("axis is zero"), std::string::npos) << e;
  e = error_of(two_links(R"(<joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit lower="1" upper="0"/></joint>)"));
  EXPECT_NE(e.find("above upper"), std::string::npos) << e;
  // a cycle: a -> b -> a
  e = error_of(two_links(R"(<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
                           <joint name="k" type="fixed"><parent link="b"/><child link="a"/></joint>)"));
  EXPECT_NE(e.find("cycle"), std::string::npos) << e;
  // a cycle beside the root: c -> d -> c with a the root
  e = error_of(R"(<robot name="r"><link name="a"/><link name="c"/><link name="d"/>
    <joint name="j" type="fixed"><parent link="c"/><child link="d"/></joint>
    <joint name="k" type="fixed"><parent link="d"/><child link="c"/></joint></robot>)");
  EXPECT_NE(e.find("cycle"), std::string::npos) << e;
  e = error_of(two_links(R"(<joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
                           <joint name="k" type="fixed"><parent link="a"/><child link="b"/></joint>)"));
  EXPECT_NE(e.find("already has a parent joint"), std::string::npos) << e;
  e = error_of("<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/></robot>");
  EXPECT_NE(e.find("second root"), std::string::npos) << e;
  e = error_of("<robot name=\"r\"><link name=\"a\"><collision><geometry><sphere radius=\"-1\"/></geometry></collision></link></robot>");
  EXPECT_NE(e.find("negative"), std::string::npos) << e;
  e = error_of("<robot name=\"r\"><link name=\"a\"><collision><geometry><cone radius=\"1\"/></geometry></collision></link></robot>");
  EXPECT_NE(e.find("unknown collision geometry <cone>"), std::string::npos) << e;
  e = error_of("<robot name=\"r\">\n<link name=\"a\">\n</robot>");
  EXPECT_NE(e.find("bad.urdf:3: not valid XML"), std::string::npos) << e;
  e = error_of("<sdf/>");
  EXPECT_NE(e.find("expected a <robot>"), std::string::npos) << e;
}

TEST(RobotUrdf, MissingFileIsMissingInput) {
  try {
    (void)read_urdf("/nonexistent/robot.urdf");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::missing_input);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
}

}  // namespace
}  // namespace declash::io
