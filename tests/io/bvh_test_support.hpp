#pragma once
// The BVH tests' independent twin: global joint positions straight from a BVH text (4x4 matrices from
// the file's numbers, rotations as matrix products in the listed channel order), sharing no code with
// io/bvh_reader, and the FK positions of a converted clip to compare with them.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "engine/scalar_reference.hpp"
#include "io/bvh_reader.hpp"

namespace declash::io::bvh_test {

// direct evaluator: global 4x4 transforms of every joint and End Site straight from the text,
// with rotations as matrix products in the listed channel order; no code shared with the reader
using Positions = std::map<std::string, std::vector<Eigen::Vector3d>>;  // name -> [frame], meters

inline Eigen::Matrix3d axis_matrix(char axis, double degrees) {
  const double a = degrees * 3.14159265358979323846 / 180.0, c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  if (axis == 'X') m << 1, 0, 0, 0, c, -s, 0, s, c;
  else if (axis == 'Y') m << c, 0, s, 0, 1, 0, -s, 0, c;
  else m << c, -s, 0, s, c, 0, 0, 0, 1;
  return m;
}

inline Positions direct_positions(const std::string& text, double meters_per_unit) {
  struct Node { std::string name; int parent; Eigen::Vector3d offset; std::vector<std::string> channels; };
  std::istringstream in(text);
  std::vector<Node> nodes;
  std::vector<int> open;
  std::string tok;
  while (in >> tok && tok != "MOTION") {
    if (tok == "ROOT" || tok == "JOINT") {
      Node n{"", open.empty() ? -1 : open.back(), Eigen::Vector3d::Zero(), {}};
      in >> n.name;
      nodes.push_back(n);
    } else if (tok == "End") {
      in >> tok;  // Site
      nodes.push_back(Node{nodes[open.back()].name + "_end", open.back(), Eigen::Vector3d::Zero(), {}});
    } else if (tok == "{") {
      open.push_back(static_cast<int>(nodes.size()) - 1);
    } else if (tok == "}") {
      open.pop_back();
    } else if (tok == "OFFSET") {
      in >> nodes[open.back()].offset[0] >> nodes[open.back()].offset[1] >> nodes[open.back()].offset[2];
    } else if (tok == "CHANNELS") {
      int n = 0;
      in >> n;
      for (int k = 0; k < n; ++k) {
        in >> tok;
        nodes[open.back()].channels.push_back(tok);
      }
    }
  }
  int frames = 0;
  in >> tok >> frames >> tok >> tok >> tok;  // Frames: N Frame Time: t
  Positions out;
  for (int f = 0; f < frames; ++f) {
    std::vector<Eigen::Matrix4d> world(nodes.size());
    for (std::size_t j = 0; j < nodes.size(); ++j) {
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      Eigen::Vector3d t = nodes[j].offset;
      bool has_position = false;
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (const std::string& c : nodes[j].channels) {
        double v = 0.0;
        in >> v;
        if (c.substr(1) == "position") {
          has_position = true;
          p[c[0] - 'X'] = v;
        } else {
          r = r * axis_matrix(c[0], v);
        }
      }
      if (has_position) t = p;
      Eigen::Matrix4d local = Eigen::Matrix4d::Identity();
      local.topLeftCorner<3, 3>() = r;
      local.topRightCorner<3, 1>() = t;
      world[j] = nodes[j].parent < 0 ? local : Eigen::Matrix4d(world[nodes[j].parent] * local);
      out[nodes[j].name].push_back(world[j].topRightCorner<3, 1>() * meters_per_unit);
    }
  }
  return out;
}

// global positions of a converted clip through the engine's scalar FK
inline Positions clip_positions(const BvhClip& clip) {
  engine::Skeleton skel;
  skel.num_joints = static_cast<int>(clip.skeleton.joint_parent.size());
  skel.joint_parent = clip.skeleton.joint_parent;
  skel.joint_offset = clip.skeleton.joint_offset;
  const std::size_t n = static_cast<std::size_t>(skel.num_joints);
  Positions out;
  std::vector<engine::scalar::Quat<double>> q(n), world_q(n);
  std::vector<engine::scalar::Vec3<double>> x(n);
  for (std::int64_t f = 0; f < clip.num_frames; ++f) {
    for (std::size_t j = 0; j < n; ++j) {
      const float* v = &clip.local_rotation[(static_cast<std::size_t>(f) * n + j) * 4];
      q[j] = engine::scalar::Quat<double>(v[0], v[1], v[2], v[3]);
    }
    const float* t = &clip.root_translation[static_cast<std::size_t>(f) * 3];
    engine::scalar::forward_kinematics<double>(skel, q.data(), {t[0], t[1], t[2]}, x.data(), world_q.data());
    for (std::size_t j = 0; j < n; ++j) out[clip.skeleton.joint_name[j]].push_back(x[j]);
  }
  return out;
}

// largest distance between the same joint in the same frame; every clip joint must be in the reference
inline double max_position_error(const Positions& reference, const Positions& got) {
  double worst = 0.0;
  for (const auto& [name, frames] : got) {
    const auto it = reference.find(name);
    if (it == reference.end() || it->second.size() != frames.size()) return 1e30;
    for (std::size_t f = 0; f < frames.size(); ++f) worst = std::max(worst, (frames[f] - it->second[f]).norm());
  }
  return worst;
}

}  // namespace declash::io::bvh_test
