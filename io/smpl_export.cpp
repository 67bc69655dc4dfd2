#include "io/smpl_export.hpp"

#include <hdf5.h>

#include <cstring>

#include "io/error.hpp"
#include "io/hdf5_handle.hpp"
#include "io/npy_values.hpp"
#include "io/npz_source.hpp"
#include "io/smpl_import.hpp"

namespace declash::io {

SmplExporter::SmplExporter(const std::string& path) : path_(path) {
  const h5::LibraryScope library;
  file_ = h5::check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::missing_input, path, "cannot open");
}

SmplExporter::~SmplExporter() {
  const h5::LibraryScope library;
  if (file_ >= 0) H5Fclose(file_);
}

bool SmplExporter::has_clip(const std::string& clip) const { return has_npz_source(file_, clip); }

std::vector<NpzEntry> SmplExporter::clip_arrays(const std::string& clip, const engine::FrameBlock& frames,
                                                std::int64_t* changed) const {
  std::string layout_name;
  std::vector<NpzEntry> arrays = read_npz_source(file_, clip, &layout_name, path_);
  const std::optional<SmplLayout> layout = parse_smpl_layout(layout_name);
  const std::string where = path_ + ":/source/npz/" + clip;
  if (!layout) throw Error(ErrorKind::bad_data, where + ": unknown layout '" + layout_name + "'");
  const std::vector<PoseKey> keys = smpl_pose_keys(*layout);
  std::vector<NpzEntry*> poses;
  for (const PoseKey& p : keys) {
    NpzEntry* found = nullptr;
    for (NpzEntry& e : arrays)
      if (e.key == p.key) found = &e;
    if (found == nullptr || found->header.kind != 'f' || found->header.shape.size() != 2 || found->header.shape[0] != frames.count ||
        found->header.shape[1] != p.width)
      throw Error(ErrorKind::bad_data, where + "/" + p.key + ": missing, or not float [" + std::to_string(frames.count) + ", " +
                                           std::to_string(p.width) + "]");
    poses.push_back(found);
  }
  if (frames.local_rotation.size() != static_cast<std::size_t>(frames.count) * kSmplJoints * 4)
    throw Error(ErrorKind::bad_data, path_ + ": clip " + clip + " does not have SMPL's 24 joints");
  std::vector<float> source;
  smpl_poses_to_quats(std::vector<const NpzEntry*>(poses.begin(), poses.end()), *layout, frames.count, source);
  const std::array<PoseSlot, kSmplJoints> slots = smpl_pose_slots(*layout);
  std::vector<std::string> c_order(poses.size());
  std::vector<bool> touched(poses.size(), false);
  std::int64_t count = 0;
  for (std::int64_t f = 0; f < frames.count; ++f)
    for (int j = 0; j < kSmplJoints; ++j) {
      const PoseSlot s = slots[static_cast<std::size_t>(j)];
      if (s.key < 0) continue;
      const std::size_t q = (static_cast<std::size_t>(f) * kSmplJoints + static_cast<std::size_t>(j)) * 4;
      if (std::memcmp(source.data() + q, frames.local_rotation.data() + q, 4 * sizeof(float)) == 0) continue;
      const auto k = static_cast<std::size_t>(s.key);
      if (!touched[k]) {
        c_order[k] = npy_to_c_order(poses[k]->data, poses[k]->header);
        touched[k] = true;
      }
      std::array<float, 4> reference;
      std::memcpy(reference.data(), source.data() + q, sizeof reference);
      const std::array<double, 3> r = quat_to_axis_angle(frames.local_rotation.data() + q, reference);
      const std::size_t at = static_cast<std::size_t>(f) * static_cast<std::size_t>(keys[k].width) + static_cast<std::size_t>(s.column);
      for (int c = 0; c < 3; ++c) npy_set_float(c_order[k], poses[k]->header, at + static_cast<std::size_t>(c), r[static_cast<std::size_t>(c)]);
      ++count;
    }
  for (std::size_t k = 0; k < poses.size(); ++k)
    if (touched[k]) poses[k]->data = npy_from_c_order(c_order[k], poses[k]->header);
  if (changed != nullptr) *changed = count;
  return arrays;
}

}  // namespace declash::io
