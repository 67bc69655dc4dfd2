#include "io/robot/urdf_reader.hpp"

#include <cmath>
#include <map>
#include <memory>
#include <set>

#include "io/error.hpp"
#include "io/robot/robot_builder.hpp"
#include "io/robot/xml_source.hpp"

namespace declash::io {
namespace {

using namespace robot_math;

struct UrdfJoint {
  pugi::xml_node node;
  std::string name;
  std::string type;
  int parent = -1;  // link indices
  int child = -1;
  Pose origin;
};

class UrdfReader {
 public:
  UrdfReader(const XmlSource& src, RobotModel& model) : src_(src), model_(model) {}

  void read() {
    const pugi::xml_node robot = src_.document().child("robot");
    if (!robot) throw Error(ErrorKind::bad_data, src_.path().string() + ": expected a <robot> element (URDF)");
    model_.name = robot.attribute("name").value();
    read_links(robot);
    read_joints(robot);
    const int root = find_root(robot);
    walk(root);
    pairs();
    // primitives on a few links of a mesh-described robot (the G1 URDF's foot spheres and shoulder
    // cylinders) would leave most of it unguarded: the link tree with the rho rule covers it all
    if (!geoms_.empty() && mesh_only_links_ > primitive_links_) {
      model_.notes.push_back("warning: primitive collision geoms on " + std::to_string(primitive_links_) + " links, meshes only on " +
                             std::to_string(mesh_only_links_) + ": the primitives are not used");
      geoms_.clear();
      pairs_.clear();
    }
    if (meshes_ > 0)
      model_.notes.push_back(std::to_string(meshes_) +
                             " mesh collision geoms ignored (declash collides primitives only; mesh files are not opened)");
    build_robot_model(bodies_, geoms_, pairs_, coordinates(), model_);
  }

 private:
  Pose origin(const pugi::xml_node& parent) const {
    const pugi::xml_node o = parent.child("origin");
    if (!o) return {};
    const std::vector<double> xyz = src_.numbers_or(o, "xyz", 3, {0, 0, 0});
    const std::vector<double> rpy = src_.numbers_or(o, "rpy", 3, {0, 0, 0});
    return {{xyz[0], xyz[1], xyz[2]}, from_rpy(rpy[0], rpy[1], rpy[2])};
  }

  void read_links(const pugi::xml_node& robot) {
    for (const pugi::xml_node link : robot.children("link")) {
      const std::string name = link.attribute("name").value();
      if (name.empty()) src_.fail(link, "a link needs a name");
      if (!link_index_.emplace(name, static_cast<int>(links_.size())).second) src_.fail(link, "a second link named \"" + name + "\"");
      links_.push_back(link);
    }
    if (links_.empty()) throw Error(ErrorKind::bad_data, src_.path().string() + ": the <robot> has no <link>");
    child_joints_.assign(links_.size(), {});
    parent_joint_.assign(links_.size(), -1);
  }

  int link_of(const pugi::xml_node& joint, const char* role) const {
    const pugi::xml_node e = joint.child(role);
    if (!e || !e.attribute("link")) src_.fail(joint, std::string("needs a <") + role + " link=\"...\"> element");
    const auto it = link_index_.find(e.attribute("link").value());
    if (it == link_index_.end()) src_.fail(e, std::string("no link named \"") + e.attribute("link").value() + "\"");
    return it->second;
  }

  void read_joints(const pugi::xml_node& robot) {
    for (const pugi::xml_node node : robot.children("joint")) {
      UrdfJoint j;
      j.node = node;
      j.name = node.attribute("name").value();
      if (j.name.empty()) src_.fail(node, "a joint needs a name");
      j.type = node.attribute("type").value();
      if (j.type == "planar") src_.fail(node, "planar joints are not supported");
      if (j.type != "revolute" && j.type != "continuous" && j.type != "prismatic" && j.type != "fixed" && j.type != "floating")
        src_.fail(node, "unknown joint type \"" + j.type + "\" (expected revolute, continuous, prismatic, fixed or floating)");
      j.parent = link_of(node, "parent");
      j.child = link_of(node, "child");
      if (j.parent == j.child) src_.fail(node, "the joint's parent and child are the same link");
      if (parent_joint_[j.child] >= 0)
        src_.fail(node, "link \"" + link_name(j.child) + "\" already has a parent joint (\"" +
                            joints_[parent_joint_[j.child]].name + "\"): not a tree");
      j.origin = origin(node);
      parent_joint_[j.child] = static_cast<int>(joints_.size());
      child_joints_[j.parent].push_back(static_cast<int>(joints_.size()));
      joints_.push_back(j);
    }
  }

  std::string link_name(int l) const { return links_[l].attribute("name").value(); }

  int find_root(const pugi::xml_node& robot) {
    int root = -1;
    for (std::size_t l = 0; l < links_.size(); ++l) {
      if (parent_joint_[l] >= 0) continue;
      if (root >= 0) src_.fail(links_[l], "a second root link (besides \"" + link_name(root) + "\"): the links form no single tree");
      root = static_cast<int>(l);
    }
    if (root < 0) src_.fail(robot, "every link has a parent joint: the link tree has a cycle");
    // every link must hang from the root; the others sit on a cycle
    std::vector<int> stack{root};
    std::vector<char> seen(links_.size(), 0);
    seen[root] = 1;
    while (!stack.empty()) {
      const int l = stack.back();
      stack.pop_back();
      for (int j : child_joints_[l])
        if (!seen[joints_[j].child]) seen[joints_[j].child] = 1, stack.push_back(joints_[j].child);
    }
    for (std::size_t l = 0; l < links_.size(); ++l)
      if (!seen[l]) src_.fail(links_[l], "the link is on a cycle of joints, not under the root \"" + link_name(root) + "\"");
    // a placeholder root ("world") joined to the robot by one floating or fixed joint: the robot starts below it
    if (child_joints_[root].size() == 1 && links_[root].child("collision").empty()) {
      const UrdfJoint& j = joints_[child_joints_[root][0]];
      if (j.type == "floating" || j.type == "fixed") {
        root_pose_ = j.origin;
        model_.notes.push_back("root link \"" + link_name(root) + "\" and its " + j.type + " joint \"" + j.name +
                               "\" dropped: the robot's root is \"" + link_name(j.child) + "\"");
        return j.child;
      }
    }
    return root;
  }

  // recursive walk: link l lies in body b at body_from_link
  void walk(int root) {
    RobotBody body;
    body.joint_name = link_name(root);
    body.body_name = link_name(root);
    body.parent_from_body = root_pose_;
    body.dof.type = engine::DofType::free;
    bodies_.push_back(body);
    visit(root, 0, Pose{});
  }

  void visit(int l, int b, const Pose& body_from_link, int depth = 0) {
    // recursion depth is the tree's: bound it so that a hostile file cannot exhaust the stack
    if (depth > kMaxDepth) src_.fail(links_[l], "the link tree is deeper than " + std::to_string(kMaxDepth) + " links");
    collisions(l, b, body_from_link);
    for (int ji : child_joints_[l]) {
      const UrdfJoint& j = joints_[ji];
      if (j.type == "floating") src_.fail(j.node, "a floating joint may only join a placeholder root link to the robot");
      if (j.type == "fixed") {
        visit(j.child, b, compose(body_from_link, j.origin), depth + 1);
        continue;
      }
      RobotBody body;
      body.joint_name = j.name;
      body.body_name = link_name(j.child);
      body.parent = b;
      body.parent_from_body = compose(body_from_link, j.origin);
      body.dof = dof(j);
      joint_body_[ji] = static_cast<int>(bodies_.size());
      bodies_.push_back(body);
      visit(j.child, static_cast<int>(bodies_.size()) - 1, Pose{}, depth + 1);
    }
  }

  engine::JointDof dof(const UrdfJoint& j) {
    engine::JointDof d;
    d.type = j.type == "prismatic" ? engine::DofType::slide : engine::DofType::hinge;
    const pugi::xml_node axis = j.node.child("axis");
    const std::vector<double> a = axis ? src_.numbers_or(axis, "xyz", 3, {1, 0, 0}) : std::vector<double>{1, 0, 0};
    const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (n < 1e-9) src_.fail(axis, "the joint axis is zero");
    d.axis = {static_cast<float>(a[0] / n), static_cast<float>(a[1] / n), static_cast<float>(a[2] / n)};
    if (j.type == "continuous") return d;
    const pugi::xml_node limit = j.node.child("limit");
    if (!limit) {
      model_.notes.push_back("joint \"" + j.name + "\" (" + j.type + ") has no <limit>: taken as unlimited");
      return d;
    }
    const double lower = src_.numbers_or(limit, "lower", 1, {0.0})[0];  // URDF's defaults: 0
    const double upper = src_.numbers_or(limit, "upper", 1, {0.0})[0];
    if (lower > upper) src_.fail(limit, "lower " + std::to_string(lower) + " is above upper " + std::to_string(upper));
    d.lower = static_cast<float>(lower);
    d.upper = static_cast<float>(upper);
    return d;
  }

  double positive(const pugi::xml_node& node, const char* attr) const {
    if (!node.attribute(attr)) src_.fail(node, std::string("needs attribute ") + attr);
    const double v = src_.numbers(node, attr, node.attribute(attr).value(), 1, 1)[0];
    if (v < 0.0) src_.fail(node, std::string("attribute ") + attr + " is negative");
    return v;
  }

  void collisions(int l, int b, const Pose& body_from_link) {
    int k = 0;
    const int meshes_before = meshes_;
    const std::size_t geoms_before = geoms_.size();
    for (const pugi::xml_node c : links_[l].children("collision")) {
      const std::string index_name = link_name(l) + "_geom" + std::to_string(k++);
      const pugi::xml_node geometry = c.child("geometry");
      if (!geometry) src_.fail(c, "a <collision> needs a <geometry>");
      const pugi::xml_node shape = geometry.first_child();
      if (!shape) src_.fail(geometry, "an empty <geometry>");
      const Pose pose = compose(body_from_link, origin(c));
      const std::string type = shape.name();
      RobotGeom g;
      g.body = b;
      if (type == "mesh") {
        ++meshes_;
        continue;
      } else if (type == "sphere") {
        g.a = g.b = pose.pos;
        g.radius = positive(shape, "radius");
      } else if (type == "cylinder" || type == "capsule") {
        // a cylinder is tested as the capsule around it: the segment is the cylinder's axis (local z)
        g.radius = positive(shape, "radius");
        const double half = 0.5 * positive(shape, "length");
        g.a = pose.apply({0, 0, -half});
        g.b = pose.apply({0, 0, half});
        if (type == "cylinder") ++cylinders_;
      } else if (type == "box") {
        if (!shape.attribute("size")) src_.fail(shape, "needs attribute size");
        const std::vector<double> size = src_.numbers(shape, "size", shape.attribute("size").value(), 3, 3);
        for (double s : size)
          if (s < 0.0) src_.fail(shape, "a negative box size");
        box_capsule(pose, {0.5 * size[0], 0.5 * size[1], 0.5 * size[2]}, g);
        model_.notes.push_back("box " + index_name + " tested as its bounding capsule along its longest axis");
      } else {
        src_.fail(shape, "unknown collision geometry <" + type + "> (expected sphere, cylinder, box, capsule or mesh)");
      }
      std::string name = c.attribute("name").value();
      if (name.empty() || geom_names_.count(name) > 0) name = index_name;  // unnamed or repeated: by link and index
      if (!geom_names_.insert(name).second) src_.fail(c, "the geom name \"" + name + "\" repeats");
      g.name = name;
      geoms_.push_back(g);
    }
    if (geoms_.size() > geoms_before) ++primitive_links_;
    else if (meshes_ > meshes_before) ++mesh_only_links_;
  }

  // URDF has no pair rule of its own: every pair of geoms on bodies that are neither one nor parent and child
  void pairs() {
    for (std::size_t a = 0; a < geoms_.size(); ++a)
      for (std::size_t b = a + 1; b < geoms_.size(); ++b) {
        const int ba = geoms_[a].body, bb = geoms_[b].body;
        if (ba == bb || bodies_[ba].parent == bb || bodies_[bb].parent == ba) continue;
        pairs_.push_back({static_cast<int>(a), static_cast<int>(b), "URDF: links not adjacent"});
      }
    if (cylinders_ > 0)
      model_.notes.push_back(std::to_string(cylinders_) + " cylinders tested as capsules (the cylinder's axis, radius and length; the caps reach past its ends)");
  }

  // the moving joints in document order
  std::vector<int> coordinates() const {
    std::vector<int> out;
    for (std::size_t j = 0; j < joints_.size(); ++j)
      if (const auto it = joint_body_.find(static_cast<int>(j)); it != joint_body_.end()) out.push_back(it->second);
    return out;
  }

  static constexpr int kMaxDepth = 1000;
  const XmlSource& src_;
  RobotModel& model_;
  std::vector<pugi::xml_node> links_;
  std::map<std::string, int> link_index_;
  std::vector<UrdfJoint> joints_;
  std::vector<std::vector<int>> child_joints_;
  std::vector<int> parent_joint_;
  Pose root_pose_;
  std::map<int, int> joint_body_;
  std::vector<RobotBody> bodies_;
  std::vector<RobotGeom> geoms_;
  std::set<std::string> geom_names_;
  std::vector<RobotGeomPair> pairs_;
  int meshes_ = 0;
  int primitive_links_ = 0;  // links with a primitive collision geom
  int mesh_only_links_ = 0;  // links whose collision geometry is meshes only
  int cylinders_ = 0;
};

RobotModel read(const XmlSource& src) {
  RobotModel model;
  model.format = RobotFormat::urdf;
  model.file = src.path();
  UrdfReader(src, model).read();
  return model;
}

}  // namespace

RobotModel read_urdf(const std::filesystem::path& path) { return read(*XmlSource::load(path)); }

RobotModel read_urdf_text(std::string text, const std::filesystem::path& path) {
  return read(XmlSource(std::move(text), path));
}

}  // namespace declash::io
