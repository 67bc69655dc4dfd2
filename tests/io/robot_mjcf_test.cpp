// io/robot/mjcf_reader: hand-made MJCF models against hand-computed transforms (matrices, not the
// reader's quaternions): every orientation form, <compiler angle eulerseq>, default classes and
// childclass, includes, several joints in a body, the pair rule, bad input. On the real files of
// DECLASH_SHARED_DATA: URDF and MJCF of one robot give the same tree and FK; the Menagerie G1's pairs are
// exactly its robot-robot <pair>s.

#include "io/robot/mjcf_reader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "io/error.hpp"
#include "io/robot/urdf_reader.hpp"
#include "tests/io/robot_fk.hpp"
#include "tests/support/temp_path.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;
using test::Mat3;
using test::Vec3d;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Vec3d add(const Vec3d& a, const Vec3d& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }

void expect_near(const Vec3d& got, const Vec3d& want, double tol, const std::string& what) {
  EXPECT_LT(test::distance(got, want), tol) << what << ": got (" << got[0] << ", " << got[1] << ", " << got[2]
                                            << "), want (" << want[0] << ", " << want[1] << ", " << want[2] << ")";
}

void expect_rotation(const std::array<float, 4>& q, const Mat3& want, const std::string& what) {
  const Mat3 got = test::mat_from_quat(q[0], q[1], q[2], q[3]);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[i][k], want[i][k], 1e-6) << what << " [" << i << "][" << k << "]";
}

const char* kLeg = R"(<mujoco model="leg">
  <default>
    <joint axis="0 1 0" range="-90 90"/>
    <geom contype="1" conaffinity="1"/>
    <default class="leg">
      <joint axis="1 0 0"/>
      <geom type="capsule" size="0.05 0.2"/>
      <default class="shin"><geom size="0.04"/></default>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="torso" pos="0 0 1">
      <freejoint name="root"/>
      <geom name="torso_g" type="box" size="0.1 0.15 0.3"/>
      <geom name="eye" type="sphere" size="0.02" pos="0 0 0.4" contype="0" conaffinity="0"/>
      <geom name="head" type="mesh" mesh="head"/>
      <body name="thigh" pos="0 0.1 -0.3" euler="0 0 90" childclass="leg">
        <joint name="hip"/>
        <geom name="thigh_g" fromto="0 0 0 0 0 -0.4"/>
        <body name="shin" pos="0 0 -0.4">
          <joint name="knee" range="0 150"/>
          <geom name="shin_g" class="shin" pos="0 0 -0.2"/>
        </body>
      </body>
    </body>
  </worldbody>
  %CONTACT%
</mujoco>
)";

std::string leg(const std::string& contact) {
  std::string text = kLeg;
  text.replace(text.find("%CONTACT%"), 9, contact);
  return text;
}

TEST(RobotMjcf, LegLayoutDefaultsAndDegrees) {
  const RobotModel m = read_mjcf_text(leg(""), "leg.xml");
  const engine::SkeletonSpec& s = m.skeleton;
  EXPECT_EQ(m.name, "leg");
  EXPECT_EQ(s.joint_name, (std::vector<std::string>{"torso", "hip", "knee", "torso_g:a", "torso_g", "thigh_g:a", "thigh_g",
                                                    "shin_g:a", "shin_g"}));
  EXPECT_EQ(s.joint_parent, (std::vector<std::int32_t>{-1, 0, 1, 0, 3, 1, 5, 2, 7}));
  EXPECT_EQ(m.coordinate_joint, (std::vector<std::string>{"hip", "knee"}));
  // the class leg's axis over main's; main's range in degrees (the default unit); knee's own range
  EXPECT_FLOAT_EQ(s.joint_dof[1].axis[0], 1.0f);
  EXPECT_NEAR(s.joint_dof[1].lower, -kPi / 2, 1e-6);
  EXPECT_NEAR(s.joint_dof[1].upper, kPi / 2, 1e-6);
  EXPECT_NEAR(s.joint_dof[2].lower, 0.0, 1e-7);
  EXPECT_NEAR(s.joint_dof[2].upper, 150 * kDeg, 1e-6);
  // sizes: box -> bounding capsule; thigh from leg; shin's class overrides the radius only
  EXPECT_NEAR(s.bone_radius[4], std::sqrt(0.1 * 0.1 + 0.15 * 0.15), 1e-7);
  EXPECT_FLOAT_EQ(s.bone_radius[6], 0.05f);
  EXPECT_FLOAT_EQ(s.bone_radius[8], 0.04f);
  // MuJoCo's rule: torso~thigh and thigh~shin are parent and child; the floor is the world's
  ASSERT_EQ(s.listed_pairs.size(), 1u);
  EXPECT_EQ(s.listed_pairs[0].a, "torso_g");
  EXPECT_EQ(s.listed_pairs[0].b, "shin_g");
  EXPECT_TRUE(std::any_of(m.notes.begin(), m.notes.end(), [](const std::string& n) { return n.find("mesh") != std::string::npos; }));
}

// a ball joint's range is a cone: MuJoCo uses its second value, the largest angle, in the compiler's unit
TEST(RobotMjcf, BallJointRangeIsItsConeInRadians) {
  auto with_knee = [](const std::string& joint) {
    const std::string knee = "<joint name=\"knee\" range=\"0 150\"/>";
    std::string text = leg("");
    text.replace(text.find(knee), knee.size(), joint);
    return read_mjcf_text(text, "leg.xml");
  };
  const RobotModel m = with_knee("<joint name=\"knee\" type=\"ball\" range=\"0 40\"/>");
  const engine::JointDof& knee = m.skeleton.joint_dof[2];
  ASSERT_EQ(knee.type, engine::DofType::ball);
  EXPECT_EQ(knee.lower, 0.0f);
  EXPECT_NEAR(knee.upper, 40 * kDeg, 1e-6);
  EXPECT_TRUE(engine::ball_has_cone(knee));
  EXPECT_EQ(engine::joint_motion(knee), engine::kMotionCone);
  EXPECT_FALSE(std::any_of(m.notes.begin(), m.notes.end(), [](const std::string& n) { return n.find("cone") != std::string::npos; }));
  // without a range it turns freely
  const RobotModel free_ball = with_knee("<joint name=\"knee\" type=\"ball\" limited=\"false\"/>");
  EXPECT_EQ(engine::joint_motion(free_ball.skeleton.joint_dof[2]), engine::kMotionFree);
}

TEST(RobotMjcf, LegForwardKinematicsMatchesHandComputedTransforms) {
  const RobotModel m = read_mjcf_text(leg(""), "leg.xml");
  for (const auto& [hip, knee] : std::vector<std::pair<double, double>>{{0, 0}, {0.5, 1.2}, {-1.3, 2.4}}) {
    const Vec3d root{0.3, -0.2, 1.1};
    const Mat3 root_rot = test::rot_z(0.4);
    const test::WorldPose w = test::robot_fk(m.skeleton, {{"hip", hip}, {"knee", knee}}, root, root_rot);
    const Vec3d thigh = add(root, test::mat_apply(root_rot, {0, 0.1, -0.3}));
    const Mat3 r_thigh = test::mat_mul(root_rot, test::mat_mul(test::rot_z(kPi / 2), test::rot_x(hip)));
    const Vec3d shin = add(thigh, test::mat_apply(r_thigh, {0, 0, -0.4}));
    const Mat3 r_shin = test::mat_mul(r_thigh, test::rot_x(knee));
    expect_near(w.pos[1], thigh, 1e-6, "hip");
    expect_near(w.pos[2], shin, 1e-6, "knee");
    expect_near(w.pos[3], add(root, test::mat_apply(root_rot, {0, 0, -0.3})), 1e-6, "torso_g:a");
    expect_near(w.pos[4], add(root, test::mat_apply(root_rot, {0, 0, 0.3})), 1e-6, "torso_g");
    expect_near(w.pos[6], add(thigh, test::mat_apply(r_thigh, {0, 0, -0.4})), 1e-6, "thigh_g");
    // a capsule without fromto runs from -half to +half along its z
    expect_near(w.pos[7], add(shin, test::mat_apply(r_shin, {0, 0, -0.4})), 1e-6, "shin_g:a");
    expect_near(w.pos[8], shin, 1e-6, "shin_g");
  }
}

TEST(RobotMjcf, PairsExcludesAndExplicitPairs) {
  RobotModel m = read_mjcf_text(leg(R"(<contact><exclude body1="shin" body2="torso"/></contact>)"), "leg.xml");
  EXPECT_TRUE(m.skeleton.listed_pairs.empty());
  EXPECT_TRUE(std::any_of(m.notes.begin(), m.notes.end(), [](const std::string& n) { return n.rfind("warning", 0) == 0; }));
  // explicit pairs come first; pairs with the floor are no robot pairs; the contype pair stays (MuJoCo tests both)
  m = read_mjcf_text(leg(R"(<contact><pair geom1="thigh_g" geom2="floor"/><pair geom1="thigh_g" geom2="torso_g"/>
                             <pair geom1="eye" geom2="shin_g"/></contact>)"), "leg.xml");
  std::vector<std::pair<std::string, std::string>> got;
  for (const auto& p : m.skeleton.listed_pairs) got.emplace_back(p.a, p.b);
  EXPECT_EQ(got, (std::vector<std::pair<std::string, std::string>>{{"thigh_g", "torso_g"}, {"eye", "shin_g"}, {"torso_g", "shin_g"}}));
}

// one body under a fixed root, oriented by `attrs`, with a hinge: its frame
std::array<float, 4> frame_of(const std::string& compiler, const std::string& attrs) {
  const std::string text = "<mujoco>" + compiler + "<worldbody><body name=\"base\"><body name=\"b\" " + attrs +
                           "><joint name=\"j\"/></body></body></worldbody></mujoco>";
  const RobotModel m = read_mjcf_text(text, "o.xml");
  return m.skeleton.joint_dof.at(1).frame;
}

TEST(RobotMjcf, EveryOrientationForm) {
  expect_rotation(frame_of("", R"(quat="0 2 0 0")"), test::rot_x(kPi), "quat (normalised)");
  expect_rotation(frame_of("", R"(axisangle="0 0 2 90")"), test::rot_z(kPi / 2), "axisangle, degrees");
  expect_rotation(frame_of(R"(<compiler angle="radian"/>)", R"(axisangle="0 0 1 0.5")"), test::rot_z(0.5), "axisangle, radians");
  const Mat3 x = test::rot_x(10 * kDeg), y = test::rot_y(20 * kDeg), z = test::rot_z(30 * kDeg);
  // lower case: rotating axes, R = R1 R2 R3; upper case: fixed axes, R = R3 R2 R1
  expect_rotation(frame_of("", R"(euler="10 20 30")"), test::mat_mul(x, test::mat_mul(y, z)), "euler xyz");
  expect_rotation(frame_of(R"(<compiler eulerseq="XYZ"/>)", R"(euler="10 20 30")"), test::mat_mul(z, test::mat_mul(y, x)), "euler XYZ");
  expect_rotation(frame_of(R"(<compiler eulerseq="zyx"/>)", R"(euler="30 20 10")"), test::mat_mul(z, test::mat_mul(y, x)), "euler zyx");
  expect_rotation(frame_of(R"(<compiler eulerseq="zXy"/>)", R"(euler="30 10 20")"),
                  test::mat_mul(x, test::mat_mul(z, y)), "euler zXy");
  expect_rotation(frame_of(R"(<compiler angle="radian"/>)", R"(euler="0.1 0.2 0.3")"),
                  test::mat_mul(test::rot_x(0.1), test::mat_mul(test::rot_y(0.2), test::rot_z(0.3))), "euler radians");
  expect_rotation(frame_of("", R"(xyaxes="0 1 0 -1 0.5 0")"), test::rot_z(kPi / 2), "xyaxes (y orthogonalised)");
  expect_rotation(frame_of("", R"(zaxis="2 0 0")"), test::rot_y(kPi / 2), "zaxis");
  expect_rotation(frame_of("", R"(zaxis="0 0 -1")"), test::rot_x(kPi), "zaxis opposite");  // MuJoCo's choice: half a turn about x
}

TEST(RobotMjcf, ZaxisOppositeTurnsZOntoMinusZ) {
  const std::array<float, 4> q = frame_of("", R"(zaxis="0 0 -1")");
  const Vec3d z = test::mat_apply(test::mat_from_quat(q[0], q[1], q[2], q[3]), {0, 0, 1});
  expect_near(z, {0, 0, -1}, 1e-6, "z");
}

TEST(RobotMjcf, SeveralJointsInOneBodyAndJointAnchors) {
  const char* text = R"(<mujoco><compiler angle="radian"/><worldbody><body name="base">
      <body name="b" pos="0 0 1">
        <joint name="j1" axis="1 0 0"/>
        <joint name="j2" axis="0 1 0" pos="0 0 0.5"/>
        <geom name="g" type="sphere" size="0.1" pos="0.2 0 0"/>
      </body></body></worldbody></mujoco>)";
  const RobotModel m = read_mjcf_text(text, "multi.xml");
  EXPECT_EQ(m.coordinate_joint, (std::vector<std::string>{"j1", "j2"}));
  const double q1 = 0.7, q2 = -0.4;
  const test::WorldPose w = test::robot_fk(m.skeleton, {{"j1", q1}, {"j2", q2}});
  // MuJoCo: rotate by j1 about the body origin, then by j2 about its anchor (0, 0, 0.5) in the body frame
  const Mat3 r1 = test::rot_x(q1);
  const Vec3d anchor2 = add({0, 0, 1}, test::mat_apply(r1, {0, 0, 0.5}));
  const Mat3 r2 = test::mat_mul(r1, test::rot_y(q2));
  const Vec3d origin = add(anchor2, test::mat_apply(r2, {0, 0, -0.5}));
  const int g = test::joint_index(m.skeleton, "g");
  expect_near(w.pos[g], add(origin, test::mat_apply(r2, {0.2, 0, 0})), 1e-6, "geom");
}

TEST(RobotMjcf, IncludesRelativeToTheIncludingFile) {
  const fs::path dir = test_support::unique_temp_path("declash_mjcf_include");
  fs::create_directories(dir / "parts");
  std::ofstream(dir / "main.xml") << "<mujoco model=\"inc\">\n  <include file=\"parts/robot.xml\"/>\n</mujoco>\n";
  std::ofstream(dir / "parts" / "robot.xml")
      << "<mujoco><compiler angle=\"radian\"/><worldbody><body name=\"base\"><include file=\"arm.xml\"/></body></worldbody></mujoco>";
  std::ofstream(dir / "parts" / "arm.xml")
      << "<mujoco><body name=\"arm\" pos=\"0 0 1\"><joint name=\"shoulder\" range=\"-1 1\"/><geom name=\"a\" size=\"0.1\"/></body></mujoco>";
  const RobotModel m = read_mjcf(dir / "main.xml");
  EXPECT_EQ(m.coordinate_joint, (std::vector<std::string>{"shoulder"}));
  EXPECT_NEAR(m.skeleton.joint_dof[1].upper, 1.0, 1e-7);  // the included compiler's radians
  std::ofstream(dir / "main.xml") << "<mujoco model=\"inc\">\n  <include file=\"parts/nothere.xml\"/>\n</mujoco>\n";
  try {
    (void)read_mjcf(dir / "main.xml");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    EXPECT_NE(std::string(e.what()).find("main.xml:2: <include>"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nothere.xml"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

std::string error_of(const std::string& body, const std::string& head = "") {
  try {
    (void)read_mjcf_text("<mujoco>" + head + "\n<worldbody>\n<body name=\"base\">\n" + body + "\n</body>\n</worldbody>\n</mujoco>", "bad.xml");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_data);
    return e.what();
  }
  return "";
}

TEST(RobotMjcf, BadInputNamesFileLineAndElement) {
  std::string e = error_of(R"(<body name="b"><joint name="j" type="screw"/></body>)");
  EXPECT_NE(e.find("bad.xml:4: <joint name=\"j\">: unknown joint type \"screw\""), std::string::npos) << e;
  e = error_of(R"(<body name="b"><joint name="j" class="nope"/></body>)");
  EXPECT_NE(e.find("unknown default class \"nope\""), std::string::npos) << e;
  e = error_of(R"(<body name="b" childclass="nope"/>)");
  EXPECT_NE(e.find("unknown default class \"nope\""), std::string::npos) << e;
  e = error_of(R"(<body name="b" pos="0 NaN 0"/>)");
  EXPECT_NE(e.find("<body name=\"b\">: attribute pos=\"0 NaN 0\""), std::string::npos) << e;
  e = error_of(R"(<body name="b" quat="1 0 0"/>)");
  EXPECT_NE(e.find("expected 4 numbers, got 3"), std::string::npos) << e;
  e = error_of(R"(<body name="b" quat="1 0 0 0" euler="0 0 0"/>)");
  EXPECT_NE(e.find("both quat and euler"), std::string::npos) << e;
  e = error_of(R"(<body name="b"><freejoint/></body>)");
  EXPECT_NE(e.find("free joint may only move the top-level body"), std::string::npos) << e;
  e = error_of(R"(<geom name="g" type="box" size="0.1 0.2"/>)");
  EXPECT_NE(e.find("needs 3 size values"), std::string::npos) << e;
  e = error_of(R"(<geom name="g" type="cone" size="0.1"/>)");
  EXPECT_NE(e.find("unknown geom type \"cone\""), std::string::npos) << e;
  e = error_of(R"(<body name="b"><joint name="j" type="ball" range="0 0"/></body>)");
  EXPECT_NE(e.find("a ball joint's largest angle must be positive"), std::string::npos) << e;
  e = error_of(R"(<body name="b"><joint name="j" range="1 0"/></body>)");
  EXPECT_NE(e.find("above upper"), std::string::npos) << e;
  e = error_of(R"(<geom name="g" size="0.1"/>)", R"(<contact><pair geom1="g" geom2="h"/></contact>)");
  EXPECT_NE(e.find("bad.xml:1: <pair>: geom2: no geom named \"h\""), std::string::npos) << e;
  e = error_of("", R"(<contact><exclude body1="base" body2="x"/></contact>)");
  EXPECT_NE(e.find("no body named \"x\""), std::string::npos) << e;
  e = error_of("", R"(<compiler angle="grad"/>)");
  EXPECT_NE(e.find("expected degree or radian"), std::string::npos) << e;
  e = error_of("", R"(<compiler eulerseq="xyw"/>)");
  EXPECT_NE(e.find("eulerseq"), std::string::npos) << e;
  e = error_of("", R"(<include file="/nonexistent/x.xml"/>)");
  EXPECT_NE(e.find("cannot read the included file"), std::string::npos) << e;
  e = error_of(R"(<body name="b"><joint name="j" axis="0 0 0"/></body>)");
  EXPECT_NE(e.find("axis is zero"), std::string::npos) << e;
  e = error_of(R"(<geom name="g" size="0.1" contype="1.5"/>)");
  EXPECT_NE(e.find("contype: expected a non-negative integer"), std::string::npos) << e;
  try {
    (void)read_mjcf_text("<mujoco><worldbody></worldbody>", "trunc.xml");
    ADD_FAILURE() << "no error";
  } catch (const Error& err) {
    EXPECT_NE(std::string(err.what()).find("trunc.xml:1: not valid XML"), std::string::npos) << err.what();
  }
}

// ---- the real files ----

fs::path robots_dir() { return fs::path(DECLASH_SHARED_DATA) / "robots"; }

#define REQUIRE_ROBOT_FILE(path) \
  if (!fs::exists(path)) GTEST_SKIP() << "no " << (path) << " (the real data folder DECLASH_SHARED_DATA is absent)"

// URDF and MJCF of one robot: the same bodies and moving joints in the same order with the same
// parents, and the same FK of every body on random angles within the ranges
void expect_same_robot(const fs::path& urdf, const fs::path& mjcf) {
  const RobotModel u = read_urdf(urdf);
  const RobotModel x = read_mjcf(mjcf);
  ASSERT_EQ(u.coordinate_joint, x.coordinate_joint);
  ASSERT_FALSE(u.coordinate_joint.empty());
  auto bodies = [](const RobotModel& m) {
    std::vector<std::string> out{m.skeleton.joint_name[0]};
    for (const std::string& c : m.coordinate_joint) out.push_back(c);
    return out;
  };
  ASSERT_EQ(bodies(u), bodies(x));
  for (std::size_t c = 0; c < u.coordinate_joint.size(); ++c) {
    const int ju = u.coordinate_skeleton_joint[c], jx = x.coordinate_skeleton_joint[c];
    EXPECT_EQ(u.skeleton.joint_name[u.skeleton.joint_parent[ju]], x.skeleton.joint_name[x.skeleton.joint_parent[jx]])
        << u.coordinate_joint[c];
    // the files round limits differently (G1 wrist roll: 1.972222 in the URDF, 1.97222 in the MJCF)
    EXPECT_NEAR(u.skeleton.joint_dof[ju].lower, x.skeleton.joint_dof[jx].lower, 1e-5) << u.coordinate_joint[c];
    EXPECT_NEAR(u.skeleton.joint_dof[ju].upper, x.skeleton.joint_dof[jx].upper, 1e-5) << u.coordinate_joint[c];
  }
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    std::map<std::string, double> angle;
    for (std::size_t c = 0; c < u.coordinate_joint.size(); ++c) {
      const engine::JointDof& d = u.skeleton.joint_dof[u.coordinate_skeleton_joint[c]];
      const double lo = d.limited() ? double(d.lower) : -kPi, hi = d.limited() ? double(d.upper) : kPi;
      angle[u.coordinate_joint[c]] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    const test::WorldPose wu = test::robot_fk(u.skeleton, angle);
    const test::WorldPose wx = test::robot_fk(x.skeleton, angle);
    for (const std::string& name : bodies(u)) {
      const double d = test::distance(wu.pos[test::joint_index(u.skeleton, name)], wx.pos[test::joint_index(x.skeleton, name)]);
      worst = std::max(worst, d);
      EXPECT_LT(d, 1e-6) << name << " trial " << trial;
    }
  }
  std::cout << urdf.filename() << " vs " << mjcf.filename() << ": " << u.coordinate_joint.size()
            << " joints, largest FK difference " << worst << " m\n";
}

TEST(RobotRealFiles, G1UrdfAndMjcfAgree) {
  const fs::path dir = robots_dir() / "g1";
  REQUIRE_ROBOT_FILE(dir / "g1_29dof_rev_1_0.urdf");
  expect_same_robot(dir / "g1_29dof_rev_1_0.urdf", dir / "g1_29dof_rev_1_0.xml");
}

TEST(RobotRealFiles, H1UrdfAndMjcfAgree) {
  const fs::path dir = robots_dir() / "h1";
  REQUIRE_ROBOT_FILE(dir / "h1.urdf");
  expect_same_robot(dir / "h1.urdf", dir / "h1.xml");
}

TEST(RobotRealFiles, MenagerieG1PairsAreExactlyTheRobotPairs) {
  const fs::path scene = robots_dir() / "g1_menagerie" / "scene_mjx.xml";
  REQUIRE_ROBOT_FILE(scene);
  const RobotModel m = read_mjcf(scene);
  // the <pair> lines of the scene by plain text search, less those with the floor
  std::ifstream in(scene);
  std::stringstream text;
  text << in.rdbuf();
  const std::string t = text.str();
  std::set<std::pair<std::string, std::string>> want;
  for (std::size_t at = t.find("<pair "); at != std::string::npos; at = t.find("<pair ", at + 1)) {
    auto attr = [&](const std::string& key) {
      const std::size_t k = t.find(key + "=\"", at);
      return t.substr(k + key.size() + 2, t.find('"', k + key.size() + 2) - k - key.size() - 2);
    };
    const std::string a = attr("geom1"), b = attr("geom2");
    if (a != "floor" && b != "floor") want.insert({std::min(a, b), std::max(a, b)});
  }
  std::set<std::pair<std::string, std::string>> got;
  for (const auto& p : m.skeleton.listed_pairs) got.insert({std::min(p.a, p.b), std::max(p.a, p.b)});
  EXPECT_EQ(got.size(), m.skeleton.listed_pairs.size()) << "a pair listed twice";
  EXPECT_EQ(got, want);
  EXPECT_GT(want.size(), 20u);
  // the collision geoms are there, each of the two helper joints under its body
  EXPECT_GE(test::joint_index(m.skeleton, "torso_collision"), 0);
  EXPECT_EQ(m.coordinate_joint.size(), 29u);
}

}  // namespace
}  // namespace declash::io
