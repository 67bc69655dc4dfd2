#include "io/robot/qpos_npz.hpp"

#include <cmath>

#include "io/error.hpp"
#include "io/npy_values.hpp"

namespace declash::io {
namespace {

[[noreturn]] void bad(const std::string& where, const std::string& what) { throw Error(ErrorKind::bad_data, where + ": " + what); }

}  // namespace

std::vector<double> qpos_values(const NpzEntry& qpos, int width, const std::string& where) {
  const NpyHeader& h = qpos.header;
  if (h.kind != 'f' || (h.item_size != 4 && h.item_size != 8) || h.shape.size() != 2)
    bad(where, "expected float32 or float64 [T, " + std::to_string(width) + "], got " + h.descr + " " + h.shape_text());
  if (h.shape[1] != width)
    bad(where, std::to_string(h.shape[1]) + " columns, expected 7 + " + std::to_string(width - 7) + " = " + std::to_string(width) +
                   " (root position 3, root quaternion w x y z 4, the model's joint coordinates: " + std::to_string(width - 7) + ")");
  if (h.shape[0] == 0) bad(where, "no frames");
  std::string scratch;
  const std::string& c = npy_c_order_view(qpos.data, h, scratch);
  std::vector<double> v(static_cast<std::size_t>(h.elements()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    v[i] = npy_float_at(c, h, i);
    if (!std::isfinite(v[i]))
      bad(where, "frame " + std::to_string(i / static_cast<std::size_t>(width)) + ", column " +
                     std::to_string(i % static_cast<std::size_t>(width)) + " is " + (std::isnan(v[i]) ? "nan" : "infinite"));
  }
  return v;
}

QposClip read_qpos_npz(const NpzReader& npz, int width) {
  QposClip clip;
  clip.width = width;
  const int q = npz.find("qpos");
  if (q < 0) {
    std::string keys;
    for (const NpzMember& m : npz.members()) keys += (keys.empty() ? "" : ", ") + m.key;
    bad(npz.name(), "no 'qpos' array (keys: " + (keys.empty() ? std::string("none") : keys) + ")");
  }
  for (std::size_t m = 0; m < npz.members().size(); ++m) {
    NpyArray a = npz.read(static_cast<int>(m));
    NpzEntry e;
    e.key = npz.members()[m].key;
    e.header = a.header;
    e.data = std::move(a.data);
    e.compressed = npz.members()[m].compressed;
    clip.arrays.push_back(std::move(e));
  }
  const NpzEntry& qpos = clip.arrays[static_cast<std::size_t>(q)];
  clip.values = qpos_values(qpos, width, npz.name() + ":qpos");
  clip.frames = qpos.header.shape[0];
  const int f = npz.find("fps");
  if (f >= 0) {
    const NpzEntry& e = clip.arrays[static_cast<std::size_t>(f)];
    const std::string where = npz.name() + ":fps";
    if (e.header.elements() != 1 || (e.header.kind != 'f' && e.header.kind != 'i' && e.header.kind != 'u'))
      bad(where, "expected one number, got " + e.header.descr + " " + e.header.shape_text());
    clip.fps = npy_number_at(e.data, e.header, 0);
    if (!(clip.fps > 0.0) || !std::isfinite(clip.fps)) bad(where, "expected a positive frame rate");
  }
  return clip;
}

NpzEntry* find_qpos(std::vector<NpzEntry>& arrays) {
  for (NpzEntry& e : arrays)
    if (e.key == "qpos") return &e;
  return nullptr;
}

void set_qpos_values(NpzEntry& qpos, const std::vector<double>& values, const std::vector<std::uint8_t>& changed) {
  std::string c = npy_to_c_order(qpos.data, qpos.header);
  bool any = false;
  for (std::size_t i = 0; i < values.size() && i < changed.size(); ++i)
    if (changed[i] != 0) npy_set_float(c, qpos.header, i, values[i]), any = true;
  if (any) qpos.data = npy_from_c_order(c, qpos.header);
}

}  // namespace declash::io
