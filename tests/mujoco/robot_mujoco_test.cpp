// declash's robot FK against MuJoCo's own (libmujoco, Debian libmujoco-dev 2.2.2): the same MJCF loaded
// with mj_loadXML and read with io::read_mjcf, random qpos within the ranges (hinges and slides),
// mj_kinematics; every joint anchor (xanchor, also by the engine's own FK with slides on their charts),
// every body origin (xpos) and both ends of every collision capsule (from geom_xpos / geom_xmat) agree
// to 1e-5 m. MuJoCo 2.2.2 predates some attributes of today's files
// (actuatorfrcrange, <option ls_iterations>, <flag eulerdamp>, inheritrange; autolimits is off by default
// in 2.2.2 and on today) and the mesh files are not in the data set: MuJoCo loads a copy without them,
// without meshes and actuators, with autolimits="true" (none of which changes kinematics); declash reads
// the original.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>

#include "engine/joint_dof.hpp"
#include "engine/scalar_reference.hpp"
#include "io/robot/mjcf_reader.hpp"
#include "tests/io/robot_fk.hpp"
#include "tests/support/mujoco_222.hpp"
#include "tests/support/temp_path.hpp"

namespace declash {
namespace {

namespace fs = std::filesystem;
using test::Vec3d;

constexpr double kPi = 3.14159265358979323846;

const char* kForms = R"(<mujoco model="forms">
  <compiler %COMPILER% autolimits="true"/>
  <default>
    <joint axis="0 1 0" range="-120 120"/>
    <default class="arm"><joint axis="1 0 0"/><geom type="capsule" size="0.03 0.1"/></default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="base" pos="0.1 0.2 1">
      <freejoint/>
      <geom name="base_box" type="box" size="0.1 0.2 0.05" euler="10 20 30"/>
      <body name="a" pos="0 0.2 0" quat="0.9 0.1 0.3 -0.2" childclass="arm">
        <joint name="a1"/>
        <geom name="a_cap" fromto="0 0 0 0.3 0.1 -0.2"/>
        <body name="b" pos="0.3 0.1 -0.2" axisangle="1 1 0 40">
          <joint name="b1" pos="0 0 0.05"/>
          <joint name="b2" axis="0 0 1" pos="0.02 0 0"/>
          <geom name="b_cap" pos="0.1 0 0" zaxis="1 0 1"/>
          <body name="c" pos="0.2 0 0" xyaxes="0 1 0 -1 0 1">
            <joint name="c1" class="arm" axis="0.3 0.4 0.5" limited="false"/>
            <geom name="c_sph" type="sphere" size="0.04" pos="0.05 0 0"/>
            <geom name="c_cyl" type="cylinder" size="0.02 0.05" euler="30 0 60"/>
            <body name="e" pos="0.1 0 0.05" euler="0 30 0">
              <joint name="e1" type="slide" axis="0.2 1 0.3" pos="0.01 0.02 0" range="-0.2 0.1"/>
              <geom name="e_cap" type="capsule" fromto="0 0 0 0.1 0 0" size="0.02"/>
              <body name="f" pos="0.1 0 0">
                <joint name="f1" axis="0 0 1"/>
                <geom name="f_sph" type="sphere" size="0.03"/>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="d" pos="0 -0.2 0" euler="90 0 45">
        <joint name="d1" axis="0 0 1"/>
        <joint name="d2" type="slide" axis="0.3 1 -0.2" pos="0.01 0 0.02" range="-0.1 0.15"/>
        <geom name="d_box" type="box" size="0.02 0.08 0.03" pos="0 0 0.1" axisangle="0 1 0 30"/>
        <geom name="d_zbox" type="box" size="0.02 0.03" fromto="0 0 0 0 0.1 -0.1"/>
      </body>
    </body>
  </worldbody>
</mujoco>
)";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Loaded {
  mjModel* m = nullptr;
  std::string error;
};

Loaded load(const fs::path& p) {
  char error[1000] = "";
  Loaded l;
  l.m = mj_loadXML(p.string().c_str(), nullptr, error, sizeof error);
  l.error = error;
  return l;
}

// world joint positions by the engine's double-precision FK (engine/scalar_reference.hpp): each hinge's
// rotation and each slide's chart quaternion from its coordinate (`angle` by joint name), the root at
// root_pos turned by the quaternion (w, x, y, z)
std::vector<Vec3d> engine_fk(const engine::SkeletonSpec& s, const std::map<std::string, double>& angle, const Vec3d& root_pos,
                             double w, double x, double y, double z) {
  const engine::Skeleton skel = engine::build_skeleton(s, engine::Params{});
  std::vector<engine::scalar::Quat<double>> pose(s.joint_name.size(), engine::scalar::Quat<double>::Identity());
  pose[0] = engine::scalar::Quat<double>(w, x, y, z).normalized();
  for (std::size_t j = 1; j < pose.size(); ++j) {
    const engine::JointDof& d = s.joint_dof[j];
    const auto it = angle.find(s.joint_name[j]);
    const double q = it == angle.end() ? 0.0 : it->second;
    const std::array<double, 4> r = d.type == engine::DofType::slide ? engine::slide_chart_rotation(d, q) : engine::joint_local_rotation(d, &q);
    pose[j] = engine::scalar::Quat<double>(r[0], r[1], r[2], r[3]);
  }
  std::vector<engine::scalar::Vec3<double>> pos(pose.size());
  std::vector<engine::scalar::Quat<double>> world(pose.size());
  engine::scalar::forward_kinematics<double>(skel, pose.data(), {root_pos[0], root_pos[1], root_pos[2]}, pos.data(), world.data());
  std::vector<Vec3d> out;
  for (const auto& p : pos) out.push_back({p.x(), p.y(), p.z()});
  return out;
}

// compares MuJoCo and declash on `trials` random configurations; returns the largest difference
double compare(const mjModel* m, const io::RobotModel& robot, int trials, unsigned seed) {
  const engine::SkeletonSpec& s = robot.skeleton;
  mjData* d = mj_makeData(m);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    mju_copy(d->qpos, m->qpos0, m->nq);
    std::map<std::string, double> angle;
    Vec3d root{0, 0, 0};
    test::Mat3 root_rot = test::mat_identity();
    double root_q[4] = {1.0, 0.0, 0.0, 0.0};
    for (int j = 0; j < m->njnt; ++j) {
      const int a = m->jnt_qposadr[j];
      if (m->jnt_type[j] == mjJNT_FREE) {
        for (int k = 0; k < 3; ++k) d->qpos[a + k] = root[k] = unit(rng);
        double q[4] = {unit(rng), unit(rng), unit(rng), unit(rng)};
        mju_normalize4(q);
        for (int k = 0; k < 4; ++k) d->qpos[a + 3 + k] = q[k];
        root_rot = test::mat_from_quat(q[0], q[1], q[2], q[3]);
        std::copy_n(q, 4, root_q);
      } else if (m->jnt_type[j] == mjJNT_HINGE || m->jnt_type[j] == mjJNT_SLIDE) {
        const bool limited = m->jnt_limited[j] != 0;
        const double reach = m->jnt_type[j] == mjJNT_HINGE ? kPi : 0.3;
        const double lo = limited ? m->jnt_range[2 * j] : -reach, hi = limited ? m->jnt_range[2 * j + 1] : reach;
        d->qpos[a] = lo + (hi - lo) * 0.5 * (unit(rng) + 1.0);
        angle[mj_id2name(m, mjOBJ_JOINT, j)] = d->qpos[a];
      }
    }
    mj_kinematics(m, d);
    const test::WorldPose w = test::robot_fk(s, angle, root, root_rot);
    auto check = [&](const Vec3d& ours, const mjtNum* theirs, const std::string& what) {
      const double diff = test::distance(ours, {theirs[0], theirs[1], theirs[2]});
      worst = std::max(worst, diff);
      EXPECT_LT(diff, 1e-5) << what << " trial " << trial;
    };
    // the engine's own FK (the double reference, slides on their charts) from the same coordinates
    const std::vector<Vec3d> engine_pos = engine_fk(s, angle, root, root_q[0], root_q[1], root_q[2], root_q[3]);
    // joint anchors: the skeleton joint of each hinge and slide
    for (int j = 0; j < m->njnt; ++j) {
      if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) continue;
      const int ours = test::joint_index(s, mj_id2name(m, mjOBJ_JOINT, j));
      EXPECT_GE(ours, 0) << mj_id2name(m, mjOBJ_JOINT, j);
      if (ours < 0) continue;
      // MuJoCo places a slide's anchor before its own travel; declash's joint node moves with it
      mjtNum anchor[3];
      const mjtNum travel = m->jnt_type[j] == mjJNT_SLIDE ? d->qpos[m->jnt_qposadr[j]] - m->qpos0[m->jnt_qposadr[j]] : 0.0;
      for (int k = 0; k < 3; ++k) anchor[k] = d->xanchor[3 * j + k] + travel * d->xaxis[3 * j + k];
      check(w.pos[ours], anchor, std::string("anchor of ") + mj_id2name(m, mjOBJ_JOINT, j));
      check(engine_pos[static_cast<std::size_t>(ours)], anchor, std::string("engine FK, anchor of ") + mj_id2name(m, mjOBJ_JOINT, j));
    }
    // body origins: the root's, or the last joint's node moved back by the joint's anchor
    for (int b = 1; b < m->nbody; ++b) {
      const char* name = mj_id2name(m, mjOBJ_BODY, b);
      if (m->body_jntnum[b] == 0) continue;  // welded to its parent: no skeleton joint of its own
      const int last = m->body_jntadr[b] + m->body_jntnum[b] - 1;
      const int node = m->jnt_type[last] == mjJNT_FREE ? 0 : test::joint_index(s, mj_id2name(m, mjOBJ_JOINT, last));
      EXPECT_GE(node, 0) << name;
      if (node < 0) continue;
      Vec3d origin = w.pos[node];
      if (node != 0) {
        const Vec3d back = test::mat_apply(w.rot[node], {-m->jnt_pos[3 * last], -m->jnt_pos[3 * last + 1], -m->jnt_pos[3 * last + 2]});
        origin = {origin[0] + back[0], origin[1] + back[1], origin[2] + back[2]};
      }
      check(origin, d->xpos + 3 * b, std::string("body ") + name);
    }
    // geoms: the capsule's two ends along the geom's z (capsule, cylinder) or longest axis (box)
    for (int g = 0; g < m->ngeom; ++g) {
      const char* gname = mj_id2name(m, mjOBJ_GEOM, g);
      if (gname == nullptr) continue;
      const int ours = test::joint_index(s, gname);
      if (ours < 0) continue;  // not a collider of declash's (mesh, plane, world)
      const int type = m->geom_type[g];
      int axis = 2;
      double half = 0.0;
      if (type == mjGEOM_CAPSULE || type == mjGEOM_CYLINDER) half = m->geom_size[3 * g + 1];
      if (type == mjGEOM_BOX) {
        axis = 0;
        for (int k = 1; k < 3; ++k)
          if (m->geom_size[3 * g + k] > m->geom_size[3 * g + axis]) axis = k;
        half = m->geom_size[3 * g + axis];
      }
      const mjtNum* x = d->geom_xpos + 3 * g;
      const mjtNum* r = d->geom_xmat + 9 * g;
      const mjtNum a[3] = {x[0] - r[axis] * half, x[1] - r[3 + axis] * half, x[2] - r[6 + axis] * half};
      const mjtNum b[3] = {x[0] + r[axis] * half, x[1] + r[3 + axis] * half, x[2] + r[6 + axis] * half};
      // the ends in either order: MuJoCo's fromto z runs from `to` to `from`, declash's :a is `from`
      const Vec3d ea{a[0], a[1], a[2]};
      const bool swapped = test::distance(w.pos[ours - 1], ea) > test::distance(w.pos[ours], ea);
      check(w.pos[swapped ? ours : ours - 1], a, std::string("geom ") + gname + " end a");
      check(w.pos[swapped ? ours - 1 : ours], b, std::string("geom ") + gname + " end b");
    }
  }
  mj_deleteData(d);
  return worst;
}

TEST(RobotMujoco, HandMadeFormsAgreeWithMjKinematics) {
  for (const std::string compiler : {R"(angle="degree" eulerseq="zyx")", R"(angle="degree" eulerseq="XyZ")", R"(eulerseq="xyz")"}) {
    std::string text = kForms;
    text.replace(text.find("%COMPILER%"), 10, compiler);
    const fs::path file = test_support::unique_temp_path("declash_mujoco_forms", ".xml");
    std::ofstream(file) << text;
    const Loaded l = load(file);
    ASSERT_NE(l.m, nullptr) << l.error;
    const io::RobotModel robot = io::read_mjcf(file);
    const double worst = compare(l.m, robot, 50, 11);
    std::cout << compiler << ": largest difference " << worst << " m\n";
    mj_deleteModel(l.m);
    fs::remove(file);
  }
}

// a real MJCF (and the files it includes) copied for MuJoCo 2.2.2
void real_file(const fs::path& file, const std::vector<std::string>& includes) {
  if (!fs::exists(file)) GTEST_SKIP() << "no " << file << " (the real data folder DECLASH_SHARED_DATA is absent)";
  const fs::path dir = test_support::unique_temp_path("declash_mujoco_" + file.stem().string());
  fs::create_directories(dir);
  std::ofstream(dir / file.filename()) << test::for_mujoco_222(read_text(file));
  for (const std::string& inc : includes) std::ofstream(dir / inc) << test::for_mujoco_222(read_text(file.parent_path() / inc));
  const Loaded l = load(dir / file.filename());
  fs::remove_all(dir);
  if (l.m == nullptr) GTEST_SKIP() << "libmujoco " << mj_versionString() << " cannot load (a copy of) " << file << ": " << l.error;
  const io::RobotModel robot = io::read_mjcf(file);
  const double worst = compare(l.m, robot, 50, 5);
  std::cout << file.filename() << ": " << l.m->njnt << " joints, " << l.m->nbody << " bodies, largest difference " << worst << " m\n";
  mj_deleteModel(l.m);
}

fs::path robots() { return fs::path(DECLASH_SHARED_DATA) / "robots"; }

TEST(RobotMujoco, UnitreeG1AgreesWithMjKinematics) { real_file(robots() / "g1" / "g1_29dof_rev_1_0.xml", {}); }
TEST(RobotMujoco, UnitreeH1AgreesWithMjKinematics) { real_file(robots() / "h1" / "h1.xml", {}); }
TEST(RobotMujoco, MenagerieG1AgreesWithMjKinematics) {
  real_file(robots() / "g1_menagerie" / "scene_mjx.xml", {"g1_mjx.xml"});
}


// closest distance between segments [p1, q1] and [p2, q2] (Ericson, Real-Time Collision Detection 5.1.9)
double segment_distance(const Vec3d& p1, const Vec3d& q1, const Vec3d& p2, const Vec3d& q2) {
  auto sub = [](const Vec3d& a, const Vec3d& b) { return Vec3d{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
  auto dot = [](const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
  const Vec3d d1 = sub(q1, p1), d2 = sub(q2, p2), r = sub(p1, p2);
  const double a = dot(d1, d1), e = dot(d2, d2), f = dot(d2, r);
  double s = 0.0, t = 0.0;
  if (a <= 1e-15 && e <= 1e-15) {
    s = t = 0.0;
  } else if (a <= 1e-15) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = dot(d1, r);
    if (e <= 1e-15) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = dot(d1, d2), denom = a * e - b * b;
      s = denom > 1e-15 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) t = 0.0, s = std::clamp(-c / a, 0.0, 1.0);
      else if (t > 1.0) t = 1.0, s = std::clamp((b - c) / a, 0.0, 1.0);
    }
  }
  const Vec3d c1{p1[0] + d1[0] * s, p1[1] + d1[1] * s, p1[2] + d1[2] * s};
  const Vec3d c2{p2[0] + d2[0] * t, p2[1] + d2[1] * t, p2[2] + d2[2] * t};
  return test::distance(c1, c2);
}

// MuJoCo's mj_collision on the Menagerie G1's robot-robot <pair>s against declash's capsules on random
// configurations: capsule and sphere pairs are flagged alike and MuJoCo's contact distance equals the
// capsule distance; a pair with a box (declash: its bounding capsule) is flagged whenever MuJoCo flags it.
TEST(RobotMujoco, MenagerieG1PairsAgreeWithMjCollision) {
  const fs::path file = robots() / "g1_menagerie" / "scene_mjx.xml";
  if (!fs::exists(file)) GTEST_SKIP() << "no " << file << " (the real data folder DECLASH_SHARED_DATA is absent)";
  const fs::path dir = test_support::unique_temp_path("declash_mujoco_pairs");
  fs::create_directories(dir);
  std::ofstream(dir / "scene_mjx.xml") << test::for_mujoco_222(read_text(file));
  std::ofstream(dir / "g1_mjx.xml") << test::for_mujoco_222(read_text(file.parent_path() / "g1_mjx.xml"));
  const Loaded l = load(dir / "scene_mjx.xml");
  fs::remove_all(dir);
  ASSERT_NE(l.m, nullptr) << l.error;
  const mjModel* m = l.m;
  const io::RobotModel robot = io::read_mjcf(file);
  const engine::SkeletonSpec& s = robot.skeleton;
  mjData* d = mj_makeData(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int flagged = 0, agreed = 0, box_pairs = 0, tested = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    mju_copy(d->qpos, m->qpos0, m->nq);
    std::map<std::string, double> angle;
    for (int j = 0; j < m->njnt; ++j)
      if (m->jnt_type[j] == mjJNT_HINGE) {
        const double lo = m->jnt_range[2 * j], hi = m->jnt_range[2 * j + 1];
        d->qpos[m->jnt_qposadr[j]] = angle[mj_id2name(m, mjOBJ_JOINT, j)] = lo + (hi - lo) * unit(rng);
      }
    const Vec3d root{d->qpos[0], d->qpos[1], d->qpos[2]};
    mj_kinematics(m, d);
    mj_collision(m, d);
    const test::WorldPose w = test::robot_fk(s, angle, root, test::mat_from_quat(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]));
    for (const auto& pair : s.listed_pairs) {
      const int g1 = mj_name2id(m, mjOBJ_GEOM, pair.a.c_str()), g2 = mj_name2id(m, mjOBJ_GEOM, pair.b.c_str());
      ASSERT_GE(g1, 0);
      ASSERT_GE(g2, 0);
      double mujoco = 1e9;  // the deepest contact MuJoCo found for the pair
      for (int c = 0; c < d->ncon; ++c)
        if ((d->contact[c].geom1 == g1 && d->contact[c].geom2 == g2) || (d->contact[c].geom1 == g2 && d->contact[c].geom2 == g1))
          mujoco = std::min(mujoco, d->contact[c].dist);
      const int a = test::joint_index(s, pair.a), b = test::joint_index(s, pair.b);
      const double ours = segment_distance(w.pos[a - 1], w.pos[a], w.pos[b - 1], w.pos[b]) - double(s.bone_radius[a]) - double(s.bone_radius[b]);
      const bool box = m->geom_type[g1] == mjGEOM_BOX || m->geom_type[g2] == mjGEOM_BOX;
      const bool mujoco_flags = mujoco < 0.0;
      ++tested;
      if (box) {
        ++box_pairs;
        if (mujoco_flags) {
          EXPECT_LT(ours, 0.0) << pair.a << " ~ " << pair.b << " trial " << trial << ": MuJoCo " << mujoco;
        }
        continue;
      }
      flagged += mujoco_flags ? 1 : 0;
      // no contact within 1e-9 of touching either way is a tie, not a disagreement
      if (std::abs(ours) > 1e-9) {
        EXPECT_EQ(ours < 0.0, mujoco_flags) << pair.a << " ~ " << pair.b << " trial " << trial << ": ours " << ours << ", MuJoCo " << mujoco;
        agreed += (ours < 0.0) == mujoco_flags ? 1 : 0;
      }
      if (mujoco_flags) {
        worst = std::max(worst, std::abs(ours - mujoco));
        EXPECT_NEAR(ours, mujoco, 1e-6) << pair.a << " ~ " << pair.b << " trial " << trial;
      }
    }
  }
  std::cout << "mj_collision on " << s.listed_pairs.size() << " pairs x 300 configurations: " << tested << " tests, " << flagged
            << " capsule/sphere collisions flagged by MuJoCo, " << agreed << " agree, largest distance difference " << worst
            << " m; " << box_pairs << " box pair tests (conservative)\n";
  EXPECT_GT(flagged, 10);
  mj_deleteData(d);
  mj_deleteModel(l.m);
}
}  // namespace
}  // namespace declash
