#include "io/smpl_body_model.hpp"

#include <algorithm>
#include <cmath>

#include "io/error.hpp"
#include "io/npy_values.hpp"
#include "io/npz_reader.hpp"
#include "io/smpl_layout.hpp"

namespace declash::io {
namespace {

struct Dense {
  std::vector<std::int64_t> shape;
  std::vector<double> values;  // C order
};

Dense read_dense(const NpzReader& npz, const char* key, std::size_t rank) {
  const int m = npz.find(key);
  const std::string where = npz.name() + ":" + key;
  if (m < 0) throw Error(ErrorKind::bad_data, where + ": missing (a body model needs v_template, shapedirs, J_regressor, kintree_table)");
  const NpyArray a = npz.read(m);
  if (a.header.shape.size() != rank || (a.header.kind != 'f' && a.header.kind != 'i' && a.header.kind != 'u'))
    throw Error(ErrorKind::bad_data, where + ": expected a " + std::to_string(rank) + "-d numeric array, got " + a.header.descr +
                                         " " + a.header.shape_text());
  const std::string c = npy_to_c_order(a.data, a.header);
  Dense d;
  d.shape = a.header.shape;
  d.values.resize(static_cast<std::size_t>(a.header.elements()));
  for (std::size_t i = 0; i < d.values.size(); ++i) {
    d.values[i] = npy_number_at(c, a.header, i);
    if (!std::isfinite(d.values[i])) throw Error(ErrorKind::bad_data, where + ": element " + std::to_string(i) + " is not finite");
  }
  return d;
}

}  // namespace

SmplBodyModel load_smpl_body_model(const std::string& path) {
  const NpzReader npz = NpzReader::open_file(path);
  const Dense v = read_dense(npz, "v_template", 2), dirs = read_dense(npz, "shapedirs", 3),
              reg = read_dense(npz, "J_regressor", 2), tree = read_dense(npz, "kintree_table", 2);
  const std::int64_t vertices = v.shape[0], joints = reg.shape[0];
  const auto bad = [&](const std::string& key, const std::string& what) { throw Error(ErrorKind::bad_data, path + ":" + key + ": " + what); };
  if (v.shape[1] != 3) bad("v_template", "expected [V, 3]");
  if (dirs.shape[0] != vertices || dirs.shape[1] != 3) bad("shapedirs", "expected [" + std::to_string(vertices) + ", 3, B]");
  if (reg.shape[1] != vertices) bad("J_regressor", "expected [J, " + std::to_string(vertices) + "]");
  if (joints < 22) bad("J_regressor", "has " + std::to_string(joints) + " joints; SMPL's body needs at least 22");
  if (tree.shape[0] != 2 || tree.shape[1] != joints) bad("kintree_table", "expected [2, " + std::to_string(joints) + "]");
  const engine::SkeletonSpec smpl = smpl24_mean_skeleton();
  SmplBodyModel model;
  model.path = path;
  model.hands_from_model = joints >= 24;
  for (int j = 1; j < kSmplJoints; ++j) {
    if (j >= joints) break;
    const auto parent = static_cast<std::int64_t>(tree.values[static_cast<std::size_t>(j)]);
    if (parent == smpl.joint_parent[static_cast<std::size_t>(j)]) continue;
    if (j >= 22) {
      model.hands_from_model = false;  // SMPL+H / SMPL-X: joint 22 on is a finger
      continue;
    }
    bad("kintree_table", "joint " + std::to_string(j) + " has parent " + std::to_string(parent) + ", SMPL's body has " +
                             std::to_string(smpl.joint_parent[static_cast<std::size_t>(j)]));
  }
  const auto B = static_cast<std::size_t>(dirs.shape[2]);
  model.shape_count = static_cast<int>(B);
  model.joints.assign(kSmplJoints * 3, 0.0);
  model.joint_dirs.assign(kSmplJoints * 3 * B, 0.0);
  const int rows = model.hands_from_model ? kSmplJoints : 22;
  const auto V = static_cast<std::size_t>(vertices);
  for (int j = 0; j < rows; ++j)
    for (std::size_t i = 0; i < V; ++i) {
      const double w = reg.values[static_cast<std::size_t>(j) * V + i];
      if (w == 0.0) continue;  // J_regressor is sparse in practice
      for (int c = 0; c < 3; ++c) {
        model.joints[static_cast<std::size_t>(3 * j + c)] += w * v.values[3 * i + static_cast<std::size_t>(c)];
        for (std::size_t b = 0; b < B; ++b)
          model.joint_dirs[(static_cast<std::size_t>(3 * j + c)) * B + b] += w * dirs.values[(3 * i + static_cast<std::size_t>(c)) * B + b];
      }
    }
  return model;
}

std::vector<float> smpl_offsets(const SmplBodyModel& model, const std::vector<double>& betas) {
  const auto B = static_cast<std::size_t>(model.shape_count);
  const std::size_t used = std::min(B, betas.size());
  std::vector<double> joint(kSmplJoints * 3);
  for (std::size_t k = 0; k < joint.size(); ++k) {
    double value = model.joints[k];
    for (std::size_t b = 0; b < used; ++b) value += model.joint_dirs[k * B + b] * betas[b];
    joint[k] = value;
  }
  const engine::SkeletonSpec mean = smpl24_mean_skeleton();
  std::vector<float> offsets(kSmplJoints * 3);
  for (int j = 0; j < kSmplJoints; ++j) {
    const int parent = mean.joint_parent[static_cast<std::size_t>(j)];
    for (int c = 0; c < 3; ++c) {
      const auto k = static_cast<std::size_t>(3 * j + c);
      if (j >= 22 && !model.hands_from_model) offsets[k] = mean.joint_offset[k];
      else offsets[k] = static_cast<float>(parent < 0 ? joint[k] : joint[k] - joint[static_cast<std::size_t>(3 * parent + c)]);
    }
  }
  return offsets;
}

}  // namespace declash::io
