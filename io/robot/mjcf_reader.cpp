#include "io/robot/mjcf_reader.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <set>

#include "io/error.hpp"
#include "io/robot/mjcf_orientation.hpp"
#include "io/robot/robot_builder.hpp"
#include "io/robot/xml_source.hpp"

namespace declash::io {
namespace {

using namespace robot_math;

constexpr double kPi = 3.14159265358979323846;
constexpr int kMaxDepth = 1000;        // body nesting
constexpr int kMaxIncludeDepth = 16;   // includes within includes (a cycle stops here)

// one <default> class: its parent and its per-element defaults (<joint>, <geom>, ...)
struct DefaultClass {
  std::string parent;  // empty for "main"
  std::map<std::string, std::vector<pugi::xml_node>> element;
};

// a value and the element it came from (the element itself or a default class's)
struct Value {
  const char* text = nullptr;
  pugi::xml_node node;
  explicit operator bool() const { return text != nullptr; }
};

struct GeomInfo {
  int geom = -1;         // index into geoms_, or -1 when not a robot collider (world, mesh, ...)
  bool world = false;    // a world geom (worldbody, or a body outside the robot)
  std::string skipped;   // why it is no collider ("mesh", ...)
};

struct MjBody {
  std::string name;
  int weld = 0;          // MuJoCo's weld body: the body itself when it has joints, else its parent's (0: world)
  int parent = 0;        // MuJoCo body index (0: world)
};

class MjcfReader {
 public:
  MjcfReader(std::unique_ptr<XmlSource> main, RobotModel& model) : model_(model) {
    sources_.push_back(std::move(main));
  }

  void read() {
    const XmlSource& main = *sources_[0];
    const pugi::xml_node root = main.document().child("mujoco");
    if (!root) throw Error(ErrorKind::bad_data, main.path().string() + ": expected a <mujoco> element (MJCF)");
    model_.name = root.attribute("model").value();
    std::vector<pugi::xml_node> worldbodies, contacts, defaults;
    for_children(root, 0, [&](const pugi::xml_node& n) {
      const std::string tag = n.name();
      if (tag == "compiler") compiler(n);
      else if (tag == "default") defaults.push_back(n);
      else if (tag == "worldbody") worldbodies.push_back(n);
      else if (tag == "contact") contacts.push_back(n);
    });
    classes_["main"] = DefaultClass{};
    for (const pugi::xml_node& d : defaults) read_default(d, "", true);
    for (const pugi::xml_node& c : contacts) collect_pair_names(c);
    bodies_mj_.push_back({"world", 0, -1});
    for (const pugi::xml_node& w : worldbodies) worldbody(w);
    if (bodies_.empty()) throw Error(ErrorKind::bad_data, main.path().string() + ": the <worldbody> has no <body>");
    for (const pugi::xml_node& c : contacts) contact(c);
    dynamic_pairs();
    // primitives on a few bodies of a mesh-described robot would leave most of it unguarded: the body
    // tree with the rho rule covers it all
    std::size_t mesh_only = 0;
    for (int b : mesh_bodies_) mesh_only += primitive_bodies_.count(b) == 0 ? 1 : 0;
    if (!geoms_.empty() && mesh_only > primitive_bodies_.size()) {
      model_.notes.push_back("warning: primitive collision geoms on " + std::to_string(primitive_bodies_.size()) +
                             " bodies, colliding meshes only on " + std::to_string(mesh_only) + ": the primitives are not used");
      geoms_.clear();
      pairs_.clear();
    }
    notes();
    std::vector<int> coords;
    for (std::size_t b = 1; b < bodies_.size(); ++b)
      if (engine::coordinate_count(bodies_[b].dof.type) > 0) coords.push_back(static_cast<int>(b));
    build_robot_model(bodies_, geoms_, pairs_, coords, model_);
  }

 private:
  // ---- files and includes ----

  const XmlSource& src(const pugi::xml_node& node) const {
    const pugi::xml_node doc = node.root();
    for (const auto& s : sources_)
      if (s->document() == doc) return *s;
    return *sources_[0];
  }

  // the children of `parent`, with each <include file> replaced by the children of the included <mujoco>
  void for_children(const pugi::xml_node& parent, int depth, const std::function<void(const pugi::xml_node&)>& fn) {
    for (const pugi::xml_node n : parent.children()) {
      if (n.type() != pugi::node_element) continue;
      if (std::string(n.name()) != "include") {
        fn(n);
        continue;
      }
      const XmlSource& from = src(n);
      if (depth >= kMaxIncludeDepth) from.fail(n, "includes nest deeper than " + std::to_string(kMaxIncludeDepth) + " (an include cycle?)");
      const std::string file = n.attribute("file").value();
      if (file.empty()) from.fail(n, "an <include> needs a file attribute");
      const std::filesystem::path path = from.path().parent_path() / file;
      try {
        sources_.push_back(XmlSource::load(path));
      } catch (const Error& e) {
        if (e.kind() != ErrorKind::missing_input) throw;
        from.fail(n, "cannot read the included file " + path.string());
      }
      const XmlSource& included = *sources_.back();
      const pugi::xml_node root = included.document().child("mujoco");
      if (!root) throw Error(ErrorKind::bad_data, path.string() + ": an included file needs a <mujoco> root element");
      for_children(root, depth + 1, fn);
    }
  }

  // ---- compiler and defaults ----

  void compiler(const pugi::xml_node& n) {
    const XmlSource& s = src(n);
    if (const pugi::xml_attribute a = n.attribute("angle")) {
      const std::string v = a.value();
      if (v == "degree") angle_scale_ = kPi / 180.0;
      else if (v == "radian") angle_scale_ = 1.0;
      else s.fail(n, "angle=\"" + v + "\": expected degree or radian");
    }
    if (const pugi::xml_attribute a = n.attribute("eulerseq")) {
      const std::string v = a.value();
      if (v.size() != 3 || v.find_first_not_of("xyzXYZ") != std::string::npos)
        s.fail(n, "eulerseq=\"" + v + "\": expected 3 of x, y, z (rotating axes) or X, Y, Z (fixed axes)");
      eulerseq_ = v;
    }
    if (const pugi::xml_attribute a = n.attribute("coordinate"); a && std::string(a.value()) != "local")
      s.fail(n, "coordinate=\"" + std::string(a.value()) + "\": only local coordinates are supported");
  }

  void read_default(const pugi::xml_node& d, const std::string& parent, bool top, int depth = 0) {
    if (depth > kMaxDepth) src(d).fail(d, "default classes nest deeper than " + std::to_string(kMaxDepth));
    std::string name = d.attribute("class").value();
    if (name.empty()) {
      if (!top) src(d).fail(d, "a nested <default> needs a class attribute");
      name = "main";
    }
    DefaultClass& c = classes_[name];
    if (name != "main") {
      if (defined_.count(name) > 0) src(d).fail(d, "a second default class \"" + name + "\"");
      c.parent = parent.empty() ? "main" : parent;
    }
    defined_.insert(name);
    for_children(d, 0, [&](const pugi::xml_node& n) {
      if (std::string(n.name()) == "default") read_default(n, name, false, depth + 1);
      else classes_[name].element[n.name()].push_back(n);
    });
  }

  // attribute `attr` of element `node` (a <tag>) in default class `cls`: its own, else the class chain's
  Value get(const pugi::xml_node& node, const std::string& cls, const char* attr) const {
    if (const pugi::xml_attribute a = node.attribute(attr)) return {a.value(), node};
    std::string c = cls;
    for (int guard = 0; !c.empty() && guard < 10000; ++guard) {
      const auto it = classes_.find(c);
      if (it == classes_.end()) break;
      if (const auto e = it->second.element.find(node.name()); e != it->second.element.end())
        for (const pugi::xml_node& d : e->second)
          if (const pugi::xml_attribute a = d.attribute(attr)) return {a.value(), d};
      c = it->second.parent;
    }
    return {};
  }

  // geom sizes as MuJoCo reads them: each class, then the element, overwrites the leading values it
  // gives (size="0.04" in a class below one with "0.05 0.2" is 0.04 0.2)
  std::vector<double> sizes(const pugi::xml_node& node, const std::string& cls, Value& last) const {
    std::vector<Value> chain;
    if (const pugi::xml_attribute a = node.attribute("size")) chain.push_back({a.value(), node});
    std::string c = cls;
    for (int guard = 0; !c.empty() && guard < 10000; ++guard) {
      const auto it = classes_.find(c);
      if (it == classes_.end()) break;
      if (const auto e = it->second.element.find(node.name()); e != it->second.element.end())
        for (const pugi::xml_node& d : e->second)
          if (const pugi::xml_attribute a = d.attribute("size")) {
            chain.push_back({a.value(), d});
            break;
          }
      c = it->second.parent;
    }
    std::vector<double> out;
    for (auto v = chain.rbegin(); v != chain.rend(); ++v) {
      const std::vector<double> x = numbers(*v, "size", 1, 3);
      for (double e : x)
        if (e < 0) src(v->node).fail(v->node, "size: a negative size");
      if (out.size() < x.size()) out.resize(x.size());
      std::copy(x.begin(), x.end(), out.begin());
      last = *v;
    }
    return out;
  }

  std::string class_of(const pugi::xml_node& node, const std::string& childclass) const {
    if (const pugi::xml_attribute a = node.attribute("class")) {
      if (classes_.count(a.value()) == 0) src(node).fail(node, "unknown default class \"" + std::string(a.value()) + "\"");
      return a.value();
    }
    return childclass.empty() ? "main" : childclass;
  }

  std::vector<double> numbers(const Value& v, const char* attr, std::size_t lo, std::size_t hi) const {
    return src(v.node).numbers(v.node, attr, v.text, lo, hi);
  }

  // ---- orientation ----

  // the element's orientation: its own forms first, else its default class's; more than one is an error
  Quat orientation(const pugi::xml_node& node, const std::string& cls, bool with_defaults) const {
    static const char* forms[] = {"quat", "axisangle", "euler", "xyaxes", "zaxis"};
    const char* found = nullptr;
    for (const char* f : forms)
      if (node.attribute(f)) {
        if (found != nullptr) src(node).fail(node, std::string("both ") + found + " and " + f + " give the orientation");
        found = f;
      }
    if (found != nullptr) return orientation_from(Value{node.attribute(found).value(), node}, found);
    if (!with_defaults) return {1, 0, 0, 0};
    for (const char* f : forms)
      if (const Value v = get(node, cls, f)) return orientation_from(v, f);
    return {1, 0, 0, 0};
  }

  Quat orientation_from(const Value& v, const std::string& form) const {
    const std::size_t n = mjcf_orientation_values(form);
    return mjcf_orientation(form, numbers(v, form.c_str(), n, n), angle_scale_, eulerseq_,
                            [&](const std::string& message) { src(v.node).fail(v.node, message); });
  }

  Vec3 vec3(const Value& v, const char* attr) const {
    if (!v) return {0, 0, 0};
    const std::vector<double> p = numbers(v, attr, 3, 3);
    return {p[0], p[1], p[2]};
  }

  // ---- the body tree ----

  void worldbody(const pugi::xml_node& w) {
    int k = 0;
    for_children(w, 0, [&](const pugi::xml_node& n) {
      const std::string tag = n.name();
      if (tag == "geom") {
        world_geom(n, "world", k++);
      } else if (tag == "body") {
        if (!bodies_.empty()) {
          // a second tree (a prop in a scene): its geoms are world geoms for the robot's pairs
          ++other_trees_;
          outside(n, 0);
          return;
        }
        body(n, -1, Pose{}, 0, "", 0);
      } else if (tag == "frame") {
        src(n).fail(n, "<frame> elements are not supported");
      }
    });
  }

  // a geom that is not the robot's: recorded so that pairs naming it are skipped, not refused
  void world_geom(const pugi::xml_node& g, const std::string& body_name, int k) {
    std::string name = g.attribute("name").value();
    if (name.empty()) name = body_name + "_geom" + std::to_string(k);
    geom_info_[name] = GeomInfo{-1, true, "world"};
  }

  void outside(const pugi::xml_node& b, int depth) {
    if (depth > kMaxDepth) src(b).fail(b, "bodies nest deeper than " + std::to_string(kMaxDepth));
    int k = 0;
    const std::string name = b.attribute("name").value();
    for_children(b, 0, [&](const pugi::xml_node& n) {
      if (std::string(n.name()) == "geom") world_geom(n, name, k++);
      else if (std::string(n.name()) == "body") outside(n, depth + 1);
    });
  }

  // body `b` under skeleton node `node` (-1: the root) at node_from_parent (the parent body's frame in
  // that node's: the weld), MuJoCo parent body `mj_parent`
  void body(const pugi::xml_node& b, int node, const Pose& node_from_parent, int mj_parent, std::string childclass, int depth) {
    const XmlSource& s = src(b);
    if (depth > kMaxDepth) s.fail(b, "bodies nest deeper than " + std::to_string(kMaxDepth));
    if (const pugi::xml_attribute a = b.attribute("childclass")) {
      if (classes_.count(a.value()) == 0) s.fail(b, "unknown default class \"" + std::string(a.value()) + "\"");
      childclass = a.value();
    }
    std::string name = b.attribute("name").value();
    if (name.empty()) name = "body" + std::to_string(bodies_mj_.size());
    const Pose parent_from_body{vec3(Value{b.attribute("pos") ? b.attribute("pos").value() : nullptr, b}, "pos"),
                                orientation(b, "", false)};
    const Pose node_from_body = compose(node_from_parent, parent_from_body);
    std::vector<pugi::xml_node> joints, geoms, children;
    for_children(b, 0, [&](const pugi::xml_node& n) {
      const std::string tag = n.name();
      if (tag == "joint" || tag == "freejoint") joints.push_back(n);
      else if (tag == "geom") geoms.push_back(n);
      else if (tag == "body") children.push_back(n);
      else if (tag == "frame") s.fail(n, "<frame> elements are not supported");
    });
    const int mj_index = static_cast<int>(bodies_mj_.size());
    bodies_mj_.push_back({name, joints.empty() ? bodies_mj_[mj_parent].weld : mj_index, mj_parent});
    if (!body_index_.emplace(name, mj_index).second) s.fail(b, "a second body named \"" + name + "\"");

    // the skeleton node the body's contents hang from, and the body's frame in it
    int last = node;
    Pose last_from_body = node_from_body;
    if (node < 0) {
      // the robot's root: the body's own frame, moved by a free joint or fixed in the world
      RobotBody root;
      root.joint_name = name;
      root.body_name = name;
      root.parent_from_body = node_from_body;
      root.dof.type = engine::DofType::free;
      bodies_.push_back(root);
      last = 0;
      last_from_body = Pose{};
    }
    Vec3 previous{0, 0, 0};  // the previous joint's anchor in the body frame
    bool first = true;
    int index = 0;
    for (const pugi::xml_node& j : joints) {
      const std::string cls = class_of(j, childclass);
      std::string type = std::string(j.name()) == "freejoint" ? "free" : "hinge";
      if (const Value t = get(j, cls, "type"); t && std::string(j.name()) == "joint") type = t.text;
      std::string jname = j.attribute("name").value();
      if (jname.empty()) jname = name + "_joint" + std::to_string(index);
      ++index;
      if (type == "free") {
        if (node >= 0 || !first) src(j).fail(j, "a free joint may only move the top-level body, as its only joint");
        first = false;  // the root is named after its body, as a URDF's after its link
        continue;
      }
      if (type != "hinge" && type != "slide" && type != "ball")
        src(j).fail(j, "unknown joint type \"" + type + "\" (expected hinge, slide, ball or free)");
      // a joint's anchor is its pos in the body frame; MuJoCo rotates the body about it
      const Vec3 anchor = std::string(j.name()) == "joint" ? vec3(get(j, cls, "pos"), "pos") : Vec3{0, 0, 0};
      RobotBody n;
      n.joint_name = jname;
      n.body_name = name;
      n.dof = dof(j, cls, type);
      if (first && node >= 0) {
        n.parent = node;
        n.parent_from_body = Pose{node_from_body.apply(anchor), node_from_body.rot};
      } else {
        n.parent = last;
        n.parent_from_body = first ? Pose{anchor, {1, 0, 0, 0}} : Pose{sub(anchor, previous), {1, 0, 0, 0}};
      }
      first = false;
      previous = anchor;
      bodies_.push_back(n);
      last = static_cast<int>(bodies_.size()) - 1;
      last_from_body = Pose{scale(anchor, -1.0), {1, 0, 0, 0}};
    }
    int k = 0;
    for (const pugi::xml_node& g : geoms) geom(g, class_of(g, childclass), name, k++, mj_index, last, last_from_body);
    for (const pugi::xml_node& c : children) body(c, last, last_from_body, mj_index, childclass, depth + 1);
  }

  engine::JointDof dof(const pugi::xml_node& j, const std::string& cls, const std::string& type) {
    engine::JointDof d;
    d.type = type == "hinge" ? engine::DofType::hinge : type == "slide" ? engine::DofType::slide : engine::DofType::ball;
    if (type != "ball") {
      const Value av = get(j, cls, "axis");
      Vec3 a = av ? vec3(av, "axis") : Vec3{0, 0, 1};
      const double n = norm(a);
      if (n < 1e-12) src(av.node).fail(av.node, "the joint axis is zero");
      a = scale(a, 1.0 / n);
      d.axis = {static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(a[2])};
    }
    const Value range = get(j, cls, "range");
    const Value limited = get(j, cls, "limited");
    bool is_limited = static_cast<bool>(range);  // "auto": limited when a range is given
    if (limited) {
      const std::string l = limited.text;
      if (l == "true") is_limited = true;
      else if (l == "false") is_limited = false;
      else if (l != "auto") src(limited.node).fail(limited.node, "limited=\"" + l + "\": expected true, false or auto");
    }
    if (!is_limited) return d;
    if (!range) src(j).fail(j, "limited but no range");
    const std::vector<double> r = numbers(range, "range", 2, 2);
    if (r[0] > r[1]) src(range.node).fail(range.node, "range: lower " + std::to_string(r[0]) + " is above upper " + std::to_string(r[1]));
    if (type == "ball") {
      // MuJoCo limits a ball's angle of rotation whatever its axis: only range's second value counts
      if (!(r[1] > 0.0)) src(range.node).fail(range.node, "range: a ball joint's largest angle must be positive");
      d.lower = 0.0f;
      d.upper = static_cast<float>(r[1] * angle_scale_);
      return d;
    }
    const double scale_by = type == "hinge" ? angle_scale_ : 1.0;
    d.lower = static_cast<float>(r[0] * scale_by);
    d.upper = static_cast<float>(r[1] * scale_by);
    return d;
  }

  int integer(const Value& v, const char* attr) const {
    if (!v) return 1;
    const std::vector<double> x = numbers(v, attr, 1, 1);
    if (x[0] != std::floor(x[0]) || x[0] < 0 || x[0] > 2147483647.0) src(v.node).fail(v.node, std::string(attr) + ": expected a non-negative integer");
    return static_cast<int>(x[0]);
  }

  void geom(const pugi::xml_node& g, const std::string& cls, const std::string& body_name, int k, int mj_body, int node,
            const Pose& node_from_body) {
    std::string name = g.attribute("name").value();
    if (name.empty()) name = body_name + "_geom" + std::to_string(k);
    if (geom_info_.count(name) > 0) src(g).fail(g, "a second geom named \"" + name + "\"");
    const Value tv = get(g, cls, "type");
    const std::string type = tv ? tv.text : "sphere";
    GeomInfo info;
    if (type == "mesh" || type == "plane" || type == "ellipsoid" || type == "hfield" || type == "sdf") {
      info.skipped = type;
      ++ignored_[type];
      // a mesh that collides (not a visual): its body is described by meshes
      if (integer(get(g, cls, "contype"), "contype") != 0 || integer(get(g, cls, "conaffinity"), "conaffinity") != 0 ||
          pair_names_.count(name) > 0)
        mesh_bodies_.insert(mj_body);
      geom_info_[name] = info;
      return;
    }
    if (type != "sphere" && type != "capsule" && type != "cylinder" && type != "box")
      src(tv.node).fail(tv.node, "unknown geom type \"" + type + "\"");
    const int contype = integer(get(g, cls, "contype"), "contype");
    const int conaffinity = integer(get(g, cls, "conaffinity"), "conaffinity");
    if (contype == 0 && conaffinity == 0 && pair_names_.count(name) == 0) {
      // collides with nothing (a visual primitive): no shape
      info.skipped = "contype = conaffinity = 0 and in no <pair>";
      ++no_contact_;
      geom_info_[name] = info;
      return;
    }
    Value sv;
    const std::vector<double> size = sizes(g, cls, sv);
    const Value fromto = get(g, cls, "fromto");
    auto need = [&](std::size_t n) {
      if (size.size() < n) src(g).fail(g, "a " + type + " needs " + std::to_string(n) + " size values, got " + std::to_string(size.size()));
    };
    RobotGeom out;
    out.name = name;
    out.body = node;
    if (fromto && type != "sphere") {
      const std::vector<double> f = numbers(fromto, "fromto", 6, 6);
      const Vec3 a{f[0], f[1], f[2]}, b{f[3], f[4], f[5]};
      if (type == "box") {
        need(2);
        const Vec3 d = sub(b, a);
        const double len = norm(d);
        const Pose pose{scale(add(a, b), 0.5), len > 1e-12 ? between({0, 0, 1}, scale(d, 1.0 / len)) : Quat{1, 0, 0, 0}};
        box_capsule(compose(node_from_body, pose), {size[0], size[1], 0.5 * len}, out);
        ++boxes_;
      } else {
        need(1);
        out.a = node_from_body.apply(a);
        out.b = node_from_body.apply(b);
        out.radius = size[0];
      }
    } else {
      const Pose pose = compose(node_from_body, Pose{vec3(get(g, cls, "pos"), "pos"), orientation(g, cls, true)});
      if (type == "sphere") {
        need(1);
        out.a = out.b = pose.pos;
        out.radius = size[0];
      } else if (type == "box") {
        need(3);
        box_capsule(pose, {size[0], size[1], size[2]}, out);
        ++boxes_;
      } else {
        need(2);
        out.a = pose.apply({0, 0, -size[1]});
        out.b = pose.apply({0, 0, size[1]});
        out.radius = size[0];
      }
    }
    if (type == "cylinder") ++cylinders_;
    primitive_bodies_.insert(mj_body);
    info.geom = static_cast<int>(geoms_.size());
    geom_info_[name] = info;
    geoms_.push_back(out);
    geom_mj_body_.push_back(mj_body);
    geom_contype_.push_back(contype);
    geom_conaffinity_.push_back(conaffinity);
  }

  // ---- pairs ----

  void collect_pair_names(const pugi::xml_node& c) {
    for_children(c, 0, [&](const pugi::xml_node& n) {
      if (std::string(n.name()) != "pair") return;
      pair_names_.insert(n.attribute("geom1").value());
      pair_names_.insert(n.attribute("geom2").value());
    });
  }

  void contact(const pugi::xml_node& c) {
    for_children(c, 0, [&](const pugi::xml_node& n) {
      const XmlSource& s = src(n);
      const std::string tag = n.name();
      if (tag == "exclude") {
        int ids[2];
        const char* attrs[2] = {"body1", "body2"};
        for (int i = 0; i < 2; ++i) {
          const auto it = body_index_.find(n.attribute(attrs[i]).value());
          if (it == body_index_.end() && std::string(n.attribute(attrs[i]).value()) != "world")
            s.fail(n, std::string(attrs[i]) + ": no body named \"" + n.attribute(attrs[i]).value() + "\"");
          ids[i] = it == body_index_.end() ? 0 : it->second;
        }
        excluded_.insert({std::min(ids[0], ids[1]), std::max(ids[0], ids[1])});
      } else if (tag == "pair") {
        int ids[2];
        const char* attrs[2] = {"geom1", "geom2"};
        bool robot = true;
        for (int i = 0; i < 2; ++i) {
          const auto it = geom_info_.find(n.attribute(attrs[i]).value());
          if (it == geom_info_.end()) s.fail(n, std::string(attrs[i]) + ": no geom named \"" + n.attribute(attrs[i]).value() + "\"");
          if (it->second.world) {
            robot = false;
          } else if (it->second.geom < 0) {
            robot = false;
            model_.notes.push_back("<pair> " + std::string(n.attribute("geom1").value()) + " ~ " + n.attribute("geom2").value() +
                                   " skipped: " + it->first + " is a " + it->second.skipped + " geom");
          }
          ids[i] = it->second.geom;
        }
        if (!robot) return;
        if (ids[0] == ids[1]) s.fail(n, "a pair of a geom with itself");
        if (listed_.insert({std::min(ids[0], ids[1]), std::max(ids[0], ids[1])}).second)
          pairs_.push_back({ids[0], ids[1], "MJCF <pair>"});
      }
    });
  }

  // MuJoCo's dynamic pairs: different weld bodies, not parent and child (unless one is the world),
  // a contype/conaffinity match, no <exclude>
  void dynamic_pairs() {
    for (std::size_t a = 0; a < geoms_.size(); ++a)
      for (std::size_t b = a + 1; b < geoms_.size(); ++b) {
        const MjBody& ba = bodies_mj_[geom_mj_body_[a]];
        const MjBody& bb = bodies_mj_[geom_mj_body_[b]];
        const int wa = ba.weld, wb = bb.weld;
        if (wa == wb) continue;
        const int pa = bodies_mj_[bodies_mj_[wa].parent < 0 ? 0 : bodies_mj_[wa].parent].weld;
        const int pb = bodies_mj_[bodies_mj_[wb].parent < 0 ? 0 : bodies_mj_[wb].parent].weld;
        if (wa != 0 && wb != 0 && (wa == pb || wb == pa)) continue;
        if ((geom_contype_[a] & geom_conaffinity_[b]) == 0 && (geom_contype_[b] & geom_conaffinity_[a]) == 0) continue;
        const int x = geom_mj_body_[a], y = geom_mj_body_[b];
        if (excluded_.count({std::min(x, y), std::max(x, y)}) > 0) continue;
        if (listed_.insert({static_cast<int>(a), static_cast<int>(b)}).second)
          pairs_.push_back({static_cast<int>(a), static_cast<int>(b), "MJCF contype/conaffinity"});
      }
  }

  void notes() {
    for (const auto& [type, count] : ignored_)
      model_.notes.push_back(std::to_string(count) + " " + type + " geoms ignored (declash collides capsules, spheres, cylinders and boxes; mesh files are not opened)");
    if (no_contact_ > 0)
      model_.notes.push_back(std::to_string(no_contact_) + " primitive geoms with contype = conaffinity = 0 and in no <pair> left out (they collide with nothing)");
    if (cylinders_ > 0) model_.notes.push_back(std::to_string(cylinders_) + " cylinders tested as capsules (the caps reach past the cylinder's ends)");
    if (boxes_ > 0) model_.notes.push_back(std::to_string(boxes_) + " boxes tested as their bounding capsules along their longest axes");
    if (other_trees_ > 0) model_.notes.push_back(std::to_string(other_trees_) + " other top-level bodies are not the robot: their geoms count as the world's");
  }

  RobotModel& model_;
  std::vector<std::unique_ptr<XmlSource>> sources_;
  double angle_scale_ = kPi / 180.0;  // MuJoCo's default: degrees
  std::string eulerseq_ = "xyz";
  std::map<std::string, DefaultClass> classes_;
  std::set<std::string> defined_;
  std::vector<RobotBody> bodies_;
  std::vector<MjBody> bodies_mj_;
  std::map<std::string, int> body_index_;
  std::vector<RobotGeom> geoms_;
  std::vector<int> geom_mj_body_, geom_contype_, geom_conaffinity_;
  std::map<std::string, GeomInfo> geom_info_;
  std::set<std::string> pair_names_;
  std::set<std::pair<int, int>> excluded_;
  std::set<std::pair<int, int>> listed_;
  std::vector<RobotGeomPair> pairs_;
  std::map<std::string, int> ignored_;
  std::set<int> mesh_bodies_, primitive_bodies_;  // MuJoCo bodies with colliding meshes, with primitives
  int no_contact_ = 0, cylinders_ = 0, boxes_ = 0, other_trees_ = 0;
};

RobotModel read(std::unique_ptr<XmlSource> src) {
  RobotModel model;
  model.format = RobotFormat::mjcf;
  model.file = src->path();
  MjcfReader(std::move(src), model).read();
  return model;
}

}  // namespace

RobotModel read_mjcf(const std::filesystem::path& path) { return read(XmlSource::load(path)); }

RobotModel read_mjcf_text(std::string text, const std::filesystem::path& path) {
  return read(std::make_unique<XmlSource>(std::move(text), path));
}

}  // namespace declash::io
