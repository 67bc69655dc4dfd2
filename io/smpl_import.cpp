#include "io/smpl_import.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>

#include "io/error.hpp"
#include "io/npy_values.hpp"

namespace declash::io {
namespace {

[[noreturn]] void bad(const std::string& where, const std::string& what) { throw Error(ErrorKind::bad_data, where + ": " + what); }

bool is_npz(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".npz";
}

std::vector<std::string> keys_of(const NpzReader& npz) {
  std::vector<std::string> keys;
  for (const NpzMember& m : npz.members()) keys.push_back(m.key);
  return keys;
}

std::string key_list(const NpzReader& npz) {
  std::string list;
  for (const NpzMember& m : npz.members()) list += (list.empty() ? "" : ", ") + m.key;
  return list.empty() ? "none" : list;
}

int require(const NpzReader& npz, const char* key, SmplLayout layout) {
  const int m = npz.find(key);
  if (m < 0)
    bad(npz.name(), std::string("key '") + key + "' missing for layout " + smpl_layout_name(layout) + " (keys: " + key_list(npz) + ")");
  return m;
}

// a scalar-like numeric array (shape () or [1]) as a double
double scalar_of(const NpzReader& npz, int member) {
  const NpyArray a = npz.read(member);
  const std::string where = npz.name() + ":" + npz.members()[static_cast<std::size_t>(member)].key;
  if (a.header.elements() != 1 || (a.header.kind != 'f' && a.header.kind != 'i' && a.header.kind != 'u'))
    bad(where, "expected one number, got " + a.header.descr + " " + a.header.shape_text());
  return npy_number_at(a.data, a.header, 0);
}

// a float [frames, width] array's header, checked
NpyHeader float_matrix(const NpzReader& npz, int member, int width, std::int64_t* frames) {
  const NpyHeader h = npz.header(member);
  const std::string where = npz.name() + ":" + npz.members()[static_cast<std::size_t>(member)].key;
  if (h.kind != 'f' || (h.item_size != 4 && h.item_size != 8) || h.shape.size() != 2 || h.shape[1] != width)
    bad(where, "expected float32 or float64 [F, " + std::to_string(width) + "], got " + h.descr + " " + h.shape_text());
  if (*frames >= 0 && h.shape[0] != *frames)
    bad(where, "has " + std::to_string(h.shape[0]) + " frames, the pose has " + std::to_string(*frames));
  *frames = h.shape[0];
  return h;
}

// element i of a C-order float array as a double; the common case (float64 in the host's order) loads
// directly, the others go through npy_float_at (the same value either way)
struct FloatColumn {
  const std::string* bytes;
  const NpyHeader* header;
  bool native_f8;
  FloatColumn(const std::string& c_order, const NpyHeader& h)
      : bytes(&c_order), header(&h),
        native_f8(h.item_size == 8 && h.big_endian == (std::endian::native == std::endian::big)) {}
  double operator[](std::size_t i) const {
    if (native_f8) {
      double v;
      std::memcpy(&v, bytes->data() + 8 * i, 8);
      return v;
    }
    return npy_float_at(*bytes, *header, i);
  }
};

}  // namespace

std::vector<SmplSource> collect_smpl_sources(const std::vector<std::filesystem::path>& inputs,
                                             std::vector<std::string>* shape_files) {
  std::vector<SmplSource> sources;
  std::map<std::string, std::string> seen;
  for (const std::filesystem::path& input : inputs) {
    std::error_code error;
    if (std::filesystem::is_directory(input, error)) {
      std::vector<SmplSource> found;
      for (auto it = std::filesystem::recursive_directory_iterator(input, std::filesystem::directory_options::follow_directory_symlink, error);
           !error && it != std::filesystem::recursive_directory_iterator(); it.increment(error)) {
        if (!it->is_regular_file(error) || !is_npz(it->path())) continue;
        if (it->path().filename() == "shape.npz") {
          if (shape_files != nullptr) shape_files->push_back(it->path().string());
          continue;
        }
        std::filesystem::path relative = it->path().lexically_relative(input);
        relative.replace_extension();
        found.push_back({it->path(), relative.generic_string()});
      }
      if (error) throw Error(ErrorKind::missing_input, input.string() + ": cannot list the folder: " + error.message());
      if (found.empty()) throw Error(ErrorKind::missing_input, input.string() + ": no .npz files in the folder");
      std::sort(found.begin(), found.end(), [](const SmplSource& a, const SmplSource& b) { return a.clip_name < b.clip_name; });
      sources.insert(sources.end(), found.begin(), found.end());
    } else if (std::filesystem::exists(input, error)) {
      sources.push_back({input, input.stem().string()});
    } else {
      throw Error(ErrorKind::missing_input, input.string() + ": no such file or folder");
    }
  }
  for (const SmplSource& s : sources) {
    const auto [it, inserted] = seen.emplace(s.clip_name, s.file.string());
    if (!inserted) throw Error(ErrorKind::bad_data, s.file.string() + ": clip name '" + s.clip_name + "' is also that of " + it->second);
  }
  return sources;
}

SmplClipInfo scan_smpl_file(const NpzReader& npz, const SmplImportOptions& options) {
  SmplClipInfo info;
  const std::optional<SmplLayout> layout = options.layout ? options.layout : detect_smpl_layout(keys_of(npz));
  if (!layout)
    bad(npz.name(), "not an SMPL-family clip: found keys " + key_list(npz) +
                        "; expected poses + trans (AMASS SMPL+H), root_orient + pose_body + trans (AMASS SMPL-X) or "
                        "smpl_poses + smpl_trans (AIST++); --layout overrides");
  info.layout = *layout;
  std::int64_t frames = -1;
  for (const PoseKey& p : smpl_pose_keys(info.layout)) float_matrix(npz, require(npz, p.key, info.layout), p.width, &frames);
  float_matrix(npz, require(npz, smpl_translation_key(info.layout), info.layout), 3, &frames);
  if (frames == 0) bad(npz.name() + ":" + smpl_pose_keys(info.layout)[0].key, "has no frames");
  info.frames = frames;

  double fps = 60.0;
  if (const char* key = smpl_framerate_key(info.layout)) {
    const int m = npz.find(key);
    if (m >= 0) fps = scalar_of(npz, m);
    else if (options.fps <= 0.0) bad(npz.name(), std::string("key '") + key + "' missing (the frame rate; --fps gives one)");
    if (m >= 0 && !(std::isfinite(fps) && fps > 0.0 && fps < 1e6))
      bad(npz.name() + ":" + key, "frame rate must be a positive number, got " + std::to_string(fps));
  } else {
    const double scaling = scalar_of(npz, require(npz, "smpl_scaling", info.layout));
    if (!(std::isfinite(scaling) && scaling > 0.0)) bad(npz.name() + ":smpl_scaling", "must be a positive number, got " + std::to_string(scaling));
  }
  if (options.fps > 0.0) fps = options.fps;
  info.fps = static_cast<float>(fps);

  if (options.body_model != nullptr) {
    std::vector<double> betas;
    if (const int m = npz.find("betas"); m >= 0) {
      const NpyArray a = npz.read(m);
      if (a.header.kind != 'f') bad(npz.name() + ":betas", "expected floats, got " + a.header.descr);
      const std::size_t count = a.header.shape.empty() ? 1 : static_cast<std::size_t>(a.header.shape.back());
      const std::string c = npy_to_c_order(a.data, a.header);
      for (std::size_t b = 0; b < count && b < static_cast<std::size_t>(a.header.elements()); ++b) {
        betas.push_back(npy_float_at(c, a.header, b));  // per-frame betas: the first frame's
        if (!std::isfinite(betas.back())) bad(npz.name() + ":betas", "element " + std::to_string(b) + " is not finite");
      }
    }
    info.offsets = smpl_offsets(*options.body_model, betas);
  }
  return info;
}

void smpl_poses_to_quats(const std::vector<const NpzEntry*>& pose_arrays, SmplLayout layout, std::int64_t frames,
                         std::vector<float>& local_rotation) {
  const std::vector<PoseKey> keys = smpl_pose_keys(layout);
  const std::array<PoseSlot, kSmplJoints> slots = smpl_pose_slots(layout);
  local_rotation.resize(static_cast<std::size_t>(frames) * kSmplJoints * 4);  // every element is written below
  std::vector<std::string> scratch(pose_arrays.size());
  std::vector<FloatColumn> columns;
  for (std::size_t k = 0; k < pose_arrays.size(); ++k)
    columns.emplace_back(npy_c_order_view(pose_arrays[k]->data, pose_arrays[k]->header, scratch[k]), pose_arrays[k]->header);
  for (std::int64_t f = 0; f < frames; ++f)
    for (int j = 0; j < kSmplJoints; ++j) {
      float* q = local_rotation.data() + (static_cast<std::size_t>(f) * kSmplJoints + static_cast<std::size_t>(j)) * 4;
      const PoseSlot s = slots[static_cast<std::size_t>(j)];
      if (s.key < 0) {
        q[0] = 1.0f;
        q[1] = q[2] = q[3] = 0.0f;
        continue;
      }
      const FloatColumn& d = columns[static_cast<std::size_t>(s.key)];
      const std::size_t at = static_cast<std::size_t>(f) * static_cast<std::size_t>(keys[static_cast<std::size_t>(s.key)].width) +
                             static_cast<std::size_t>(s.column);
      const std::array<float, 4> r = axis_angle_to_quat(d[at], d[at + 1], d[at + 2]);
      std::copy(r.begin(), r.end(), q);
    }
}

SmplClipData read_smpl_file(const NpzReader& npz, const SmplClipInfo& info, const SmplImportOptions& options) {
  SmplClipData out;
  read_smpl_file(npz, info, options, out);
  return out;
}

void read_smpl_file(const NpzReader& npz, const SmplClipInfo& info, const SmplImportOptions& options, SmplClipData& out) {
  // the recycled entries keep their data buffers: a member reads into the largest free one
  std::vector<std::string> spare;
  for (NpzEntry& e : out.arrays) spare.push_back(std::move(e.data));
  std::sort(spare.begin(), spare.end(), [](const std::string& a, const std::string& b) { return a.capacity() < b.capacity(); });
  out.arrays.resize(npz.members().size());
  std::vector<std::size_t> order(npz.members().size());  // members from the largest, so each takes a buffer that fits
  for (std::size_t m = 0; m < order.size(); ++m) order[m] = m;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return npz.members()[a].size > npz.members()[b].size; });
  for (const std::size_t m : order) {
    NpzEntry& e = out.arrays[m];
    if (!spare.empty()) {
      e.data = std::move(spare.back());
      spare.pop_back();
    } else {
      e.data.clear();
    }
    e.key = npz.members()[m].key;
    e.compressed = npz.members()[m].compressed;
    e.header = npz.read_into(static_cast<int>(m), e.data);
  }
  const auto entry = [&](const char* key) -> const NpzEntry& {
    for (const NpzEntry& e : out.arrays)
      if (e.key == key) return e;
    bad(npz.name(), std::string("key '") + key + "' missing");
  };
  const auto check_finite = [&](const NpzEntry& e, int width) {
    // the scan saw this shape; a file rewritten since then must not be read past its end
    if (e.header.kind != 'f' || (e.header.item_size != 4 && e.header.item_size != 8) || e.header.shape.size() != 2 ||
        e.header.shape[0] != info.frames || e.header.shape[1] != width)
      bad(npz.name() + ":" + e.key, "is " + e.header.descr + " " + e.header.shape_text() + " now, but was scanned as float [" +
                                        std::to_string(info.frames) + ", " + std::to_string(width) + "] (the file changed?)");
    std::string scratch;
    const std::string& c = npy_c_order_view(e.data, e.header, scratch);
    const FloatColumn column(c, e.header);
    const auto n = static_cast<std::size_t>(e.header.elements());
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(column[i]))
        bad(npz.name() + ":" + e.key, "frame " + std::to_string(i / static_cast<std::size_t>(width)) + ", column " +
                                          std::to_string(i % static_cast<std::size_t>(width)) + " is " +
                                          (std::isnan(npy_float_at(c, e.header, i)) ? "NaN" : "infinite"));
  };
  std::vector<const NpzEntry*> poses;
  for (const PoseKey& p : smpl_pose_keys(info.layout)) {
    poses.push_back(&entry(p.key));
    check_finite(*poses.back(), p.width);
  }
  smpl_poses_to_quats(poses, info.layout, info.frames, out.local_rotation);

  const NpzEntry& trans = entry(smpl_translation_key(info.layout));
  check_finite(trans, 3);
  double scale = 1.0;
  if (info.layout == SmplLayout::aist) {
    const NpzEntry& s = entry("smpl_scaling");
    scale = npy_number_at(s.data, s.header, 0);
  }
  std::string scratch;
  const FloatColumn t(npy_c_order_view(trans.data, trans.header, scratch), trans.header);
  out.root_translation.resize(static_cast<std::size_t>(info.frames) * 3);
  for (std::size_t i = 0; i < out.root_translation.size(); ++i) {
    const double root = options.body_model != nullptr ? static_cast<double>(info.offsets[i % 3]) : 0.0;  // the pelvis' rest place
    out.root_translation[i] = static_cast<float>(t[i] / scale + root);
  }
}

}  // namespace declash::io
