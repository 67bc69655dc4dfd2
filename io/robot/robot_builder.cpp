#include "io/robot/robot_builder.hpp"

#include <cmath>
#include <set>

#include "engine/skeleton.hpp"
#include "io/error.hpp"

namespace declash::io {
namespace {

using robot_math::Vec3;

void push_offset(engine::SkeletonSpec& s, const Vec3& v) {
  for (double c : v) s.joint_offset.push_back(static_cast<float>(c));
}

std::array<float, 4> to_float(const robot_math::Quat& q) {
  const robot_math::Quat n = robot_math::normalized(q);
  return {static_cast<float>(n[0]), static_cast<float>(n[1]), static_cast<float>(n[2]), static_cast<float>(n[3])};
}

}  // namespace

void box_capsule(const robot_math::Pose& pose, const Vec3& h, RobotGeom& geom) {
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (h[k] > h[axis]) axis = k;
  const double o1 = h[(axis + 1) % 3];
  const double o2 = h[(axis + 2) % 3];
  Vec3 half{0, 0, 0};
  half[axis] = h[axis];
  geom.a = pose.apply(robot_math::scale(half, -1.0));
  geom.b = pose.apply(half);
  geom.radius = std::sqrt(o1 * o1 + o2 * o2);
}

void build_robot_model(const std::vector<RobotBody>& bodies, const std::vector<RobotGeom>& geoms,
                       const std::vector<RobotGeomPair>& pairs, const std::vector<int>& coordinate_bodies,
                       RobotModel& model) {
  const std::string file = model.file.string();
  if (bodies.empty()) throw Error(ErrorKind::bad_data, file + ": the description has no bodies");
  engine::SkeletonSpec& s = model.skeleton;
  s = engine::SkeletonSpec{};
  std::set<std::string> taken;
  for (std::size_t j = 0; j < bodies.size(); ++j) {
    const RobotBody& body = bodies[j];
    if (!taken.insert(body.joint_name).second)
      throw Error(ErrorKind::bad_data, file + ": two bodies are moved by the name \"" + body.joint_name + "\"");
    s.joint_name.push_back(body.joint_name);
    s.joint_parent.push_back(body.parent);
    push_offset(s, body.parent_from_body.pos);
    engine::JointDof dof = body.dof;
    dof.frame = to_float(body.parent_from_body.rot);
    if (j == 0) dof.type = engine::DofType::free;
    s.joint_dof.push_back(dof);
  }
  const bool shapes = !geoms.empty();
  if (shapes) {
    const std::size_t joints = bodies.size() + 2 * geoms.size();
    s.joint_radius.assign(joints, 0.0f);
    s.bone_radius.assign(joints, 0.0f);
    s.joint_collides.assign(joints, 0);
    s.bone_collides.assign(joints, 0);
    s.bone_name.assign(joints, std::string());
    for (const RobotGeom& g : geoms) {
      if (!taken.insert(g.name + ":a").second || !taken.insert(g.name).second)
        throw Error(ErrorKind::bad_data, file + ": the geom name \"" + g.name + "\" is also a joint's or another geom's");
      // "<geom>:a" at one end, under the body; "<geom>" at the other, under it: its bone is the capsule
      const int a_index = static_cast<int>(s.joint_name.size());
      s.joint_name.push_back(g.name + ":a");
      s.joint_parent.push_back(g.body);
      push_offset(s, g.a);
      s.joint_dof.push_back(engine::JointDof{engine::DofType::fixed});
      const std::size_t b_index = s.joint_name.size();
      s.joint_name.push_back(g.name);
      s.joint_parent.push_back(a_index);
      push_offset(s, robot_math::sub(g.b, g.a));
      s.joint_dof.push_back(engine::JointDof{engine::DofType::fixed});
      s.bone_radius[b_index] = static_cast<float>(g.radius);
      s.bone_collides[b_index] = 1;
      s.bone_name[b_index] = g.name;
    }
    for (const RobotGeomPair& p : pairs) s.listed_pairs.push_back({geoms[p.a].name, geoms[p.b].name, p.why});
    if (pairs.empty())
      model.notes.push_back("warning: the description's pair rule leaves no pair of its collision geoms: nothing is tested");
  } else {
    model.notes.push_back(
        "warning: the description has no primitive collision geoms (capsule, sphere, cylinder, box): each body "
        "is a joint with the rho rule's sphere and bone capsule, pairs by tree adjacency; give --shapes FILE or "
        "a description with primitive geoms (e.g. MuJoCo Menagerie's) for the robot's real shapes");
  }
  model.coordinate_joint.clear();
  model.coordinate_skeleton_joint.clear();
  for (int b : coordinate_bodies) {
    model.coordinate_joint.push_back(bodies[b].joint_name);
    model.coordinate_skeleton_joint.push_back(b);
  }
  const std::string problem = engine::validate_skeleton(s);
  if (!problem.empty()) throw Error(ErrorKind::bad_data, file + ": " + problem);
}

}  // namespace declash::io
