#include "io/stats_reader.hpp"

#include <hdf5.h>

#include <array>

#include "io/direct_rotations.hpp"
#include "io/hdf5_handle.hpp"
#include "io/hdf5_reader.hpp"
#include "io/hdf5_strings.hpp"
#include "io/input_guard.hpp"

namespace declash::io {

namespace {

using h5::Handle;

// one file's datasets, each checked for class and length before it is read
class StatsFile {
 public:
  explicit StatsFile(const std::string& path) : path_(path) {
    file_ = h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::bad_data, path,
                             "cannot open the HDF5 file (truncated or corrupt)");
  }

  bool exists(const std::string& object) const {
    std::size_t slash = 0;
    while ((slash = object.find('/', slash + 1)) != std::string::npos)
      if (H5Lexists(file_.get(), object.substr(0, slash).c_str(), H5P_DEFAULT) <= 0) return false;
    return H5Lexists(file_.get(), object.c_str(), H5P_DEFAULT) > 0;
  }

  // the length of a one-dimensional dataset (or -1 when it is absent)
  std::int64_t length(const std::string& object) const {
    if (!exists(object)) return -1;
    const Handle dataset = open(object);
    return extent(dataset.get(), object);
  }

  template <class T>
  std::vector<T> column(const std::string& object, hid_t memory_type, H5T_class_t value_class, std::int64_t expected) const {
    const Handle dataset = checked(object, value_class, expected);
    std::vector<T> values(static_cast<std::size_t>(extent(dataset.get(), object)));
    if (!values.empty())
      h5::check(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), ErrorKind::bad_data,
                where(object), "cannot read");
    return values;
  }

  // a per-frame column's class and length, and (walk_index) its chunk index, but not its data
  void frame_column_shape(const std::string& object, H5T_class_t value_class, std::int64_t expected, bool walk_index) const {
    const Handle dataset = checked(object, value_class, expected);
    if (!walk_index) return;
    // H5Dget_num_chunks parses every index node; a clean libhdf5 failure here is left for the reading
    // run to report, with its own message (as io/hdf5_metadata_walk.hpp does): only what libhdf5 does
    // to the process matters in the preflight
    hsize_t chunks = 0;
    const Handle space(H5Dget_space(dataset.get())), plist(H5Dget_create_plist(dataset.get()));
    if (space.valid() && plist.valid() && H5Pget_layout(plist.get()) == H5D_CHUNKED &&
        H5Dget_num_chunks(dataset.get(), space.get(), &chunks) < 0)
      (void)h5::error_stack();
  }

  std::vector<std::string> strings(const std::string& object, std::int64_t expected) const {
    if (!exists(object)) fail(object, "missing");
    const Handle dataset = open(object);
    const Handle type = h5::check_handle(H5Dget_type(dataset.get()), ErrorKind::bad_data, where(object), "no datatype");
    if (!h5::is_string_type(type.get())) fail(object, "expected a string dataset");
    const std::int64_t n = extent(dataset.get(), object);
    if (expected >= 0 && n != expected)
      fail(object, "expected " + std::to_string(expected) + " elements, got " + std::to_string(n));
    return h5::read_string_dataset(dataset.get(), ErrorKind::bad_data, where(object));
  }

  std::int64_t integer_attribute(const std::string& object, const char* name) const {
    if (!exists(object) || H5Aexists_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT) <= 0) return 0;
    const Handle attribute = h5::check_handle(H5Aopen_by_name(file_.get(), object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT),
                                              ErrorKind::bad_data, where(object) + "@" + name, "cannot open");
    long long value = 0;
    h5::check(H5Aread(attribute.get(), H5T_NATIVE_LLONG, &value), ErrorKind::bad_data, where(object) + "@" + name,
              "cannot read");
    return value;
  }

  // the open dataset, checked for its class and (unless expected < 0) its length
  Handle checked(const std::string& object, H5T_class_t value_class, std::int64_t expected) const {
    if (!exists(object)) fail(object, "missing (a check --frames-out or repair output has it)");
    Handle dataset = open(object);
    const Handle type = h5::check_handle(H5Dget_type(dataset.get()), ErrorKind::bad_data, where(object), "no datatype");
    const std::int64_t n = extent(dataset.get(), object);
    if (H5Tget_class(type.get()) != value_class)
      fail(object, std::string("expected ") + (value_class == H5T_FLOAT ? "a float" : "an integer") + " dataset");
    if (expected >= 0 && n != expected)
      fail(object, "expected " + std::to_string(expected) + " elements, got " + std::to_string(n));
    return dataset;
  }

  // elements [begin, begin + count) of a one-dimensional dataset, as memory_type, into out
  void read_range(hid_t dataset, const std::string& object, hid_t memory_type, std::int64_t begin, std::int64_t count,
                  void* out) const {
    const Handle file_space = h5::check_handle(H5Dget_space(dataset), ErrorKind::bad_data, where(object), "no dataspace");
    const hsize_t start[1] = {static_cast<hsize_t>(begin)}, extent[1] = {static_cast<hsize_t>(count)};
    const Handle memory_space = h5::check_handle(H5Screate_simple(1, extent, nullptr), ErrorKind::bad_data, where(object),
                                                 "cannot create a dataspace");
    h5::check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, extent, nullptr), ErrorKind::bad_data,
              where(object), "cannot select frames");
    h5::check(H5Dread(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, out), ErrorKind::bad_data,
              where(object), "cannot read");
  }

  [[noreturn]] void fail(const std::string& object, const std::string& what) const {
    throw Error(ErrorKind::bad_data, where(object) + ": " + what);
  }

 private:
  std::string where(const std::string& object) const { return path_ + ":" + object; }
  Handle open(const std::string& object) const {
    return h5::check_handle(H5Dopen2(file_.get(), object.c_str(), H5P_DEFAULT), ErrorKind::bad_data, where(object),
                            "cannot open the dataset");
  }
  std::int64_t extent(hid_t dataset, const std::string& object) const {
    const Handle space = h5::check_handle(H5Dget_space(dataset), ErrorKind::bad_data, where(object), "no dataspace");
    if (H5Sget_simple_extent_ndims(space.get()) != 1) fail(object, "expected a one-dimensional dataset");
    hsize_t n = 0;
    H5Sget_simple_extent_dims(space.get(), &n, nullptr);
    return static_cast<std::int64_t>(n);
  }

  std::string path_;
  Handle file_;
};

}  // namespace

// A float column: read with pread (and libdeflate) by io::DirectRotations when it is stored so that this
// gives what H5Dread gives (it proves so on the first and last frame), else through libhdf5.
struct FloatColumn {
  const char* name = nullptr;
  Handle dataset;
  std::unique_ptr<DirectRotations> direct;
};

struct FrameStatsReader::Impl {
  explicit Impl(const std::string& p) : path(p), file(p) {}
  std::string path;
  StatsFile file;
  std::int64_t frames = 0;
  std::array<FloatColumn, 5> floats;  // energy before, after; penetration before, after; rotation change
  Handle status;
};

FrameStatsReader::FrameStatsReader(const std::string& path, std::int64_t frames) {
  const h5::LibraryScope library;
  const ParsingInput parsing(path, true);
  impl_ = std::make_unique<Impl>(path);
  Impl& m = *impl_;
  m.frames = frames;
  const char* names[] = {"/stats/frames/energy_before", "/stats/frames/energy_after", "/stats/frames/penetration_before",
                         "/stats/frames/penetration_after", "/stats/frames/rotation_change"};
  for (std::size_t c = 0; c < m.floats.size(); ++c) {
    FloatColumn& column = m.floats[c];
    column.name = names[c];
    column.dataset = m.file.checked(column.name, H5T_FLOAT, frames);
    column.direct = DirectRotations::try_open(path, column.dataset.get(), column.name, frames, 1);
  }
  m.status = m.file.checked("/stats/frames/status", H5T_INTEGER, frames);
}

FrameStatsReader::~FrameStatsReader() {
  const h5::LibraryScope library;  // the handles close inside libhdf5
  impl_.reset();
}

void FrameStatsReader::read(std::int64_t begin, std::int64_t count, FrameStatsBlock& out) {
  const h5::LibraryScope library;
  const ParsingInput parsing(impl_->path, false);
  const Impl& m = *impl_;
  const auto n = static_cast<std::size_t>(count);
  out.begin = begin;
  out.count = count;
  for (std::vector<float>* v : {&out.energy_before, &out.energy_after, &out.penetration_before, &out.penetration_after,
                                &out.rotation_change})
    v->resize(n);
  out.status.resize(n);
  if (count <= 0) return;
  std::vector<float>* out_floats[] = {&out.energy_before, &out.energy_after, &out.penetration_before,
                                      &out.penetration_after, &out.rotation_change};
  for (std::size_t c = 0; c < m.floats.size(); ++c) {
    const FloatColumn& column = m.floats[c];
    if (column.direct) column.direct->read(begin, count, out_floats[c]->data());
    else m.file.read_range(column.dataset.get(), column.name, H5T_NATIVE_FLOAT, begin, count, out_floats[c]->data());
  }
  m.file.read_range(m.status.get(), "/stats/frames/status", H5T_NATIVE_UINT8, begin, count, out.status.data());
  for (std::size_t i = 0; i < n; ++i)
    if (out.status[i] >= engine::kFrameStatusCount)
      m.file.fail("/stats/frames/status", "frame " + std::to_string(begin + static_cast<std::int64_t>(i)) + ": status " +
                                              std::to_string(out.status[i]) + " is not one of the " +
                                              std::to_string(engine::kFrameStatusCount) + " statuses");
}

StoredStats read_stored_stats(const std::string& path, FrameColumns frame_columns) {
  StoredStats s;
  std::int64_t frames = 0;
  {
    const h5::LibraryScope library;
    const ParsingInput parsing(path, true);  // a libhdf5 crash here is the input's fault (exit 65)
    const StatsFile f(path);
    s.has_frames = f.exists("/frames/local_rotation");
    const std::int64_t n = f.length("/stats/frames/status");
    if (n < 0) f.fail("/stats/frames/status", "missing: not a check --frames-out or repair output (run one of them first)");
    frames = n;
    auto floats = [&](const char* name, std::int64_t count) {
      return f.column<float>(name, H5T_NATIVE_FLOAT, H5T_FLOAT, count);
    };
    // the per-frame columns: their shapes here, their data block by block (FrameStatsReader)
    const bool walk = frame_columns == FrameColumns::chunk_index;
    for (const char* name : {"/stats/frames/energy_before", "/stats/frames/energy_after", "/stats/frames/penetration_before",
                             "/stats/frames/penetration_after", "/stats/frames/rotation_change"})
      f.frame_column_shape(name, H5T_FLOAT, n, walk);
    f.frame_column_shape("/stats/frames/status", H5T_INTEGER, n, walk);

    const std::int64_t k = f.length("/clips/name");
    auto ints = [&](const std::string& name, std::int64_t count) {
      return f.column<std::int64_t>(name, H5T_NATIVE_INT64, H5T_INTEGER, count);
    };
    s.clips.frames = ints("/stats/clips/frames", k);
    s.clips.colliding_before = ints("/stats/clips/colliding_before", k);
    s.clips.colliding_after = ints("/stats/clips/colliding_after", k);
    for (int st = 0; st < engine::kFrameStatusCount; ++st)
      s.clips.status_count[static_cast<std::size_t>(st)] =
          ints(std::string("/stats/clips/") + engine::status_name(static_cast<engine::FrameStatus>(st)), k);
    s.clips.energy_before = f.column<double>("/stats/clips/energy_before", H5T_NATIVE_DOUBLE, H5T_FLOAT, k);
    s.clips.energy_after = f.column<double>("/stats/clips/energy_after", H5T_NATIVE_DOUBLE, H5T_FLOAT, k);
    s.clips.max_penetration_before = floats("/stats/clips/max_penetration_before", k);
    s.clips.max_penetration_after = floats("/stats/clips/max_penetration_after", k);

    s.pairs.name = f.strings("/stats/pairs/name", -1);
    const auto p = static_cast<std::int64_t>(s.pairs.name.size());
    const std::vector<std::string> kinds = f.strings("/stats/pairs/kind", p);
    for (std::size_t i = 0; i < kinds.size(); ++i) {
      if (kinds[i] != "sphere" && kinds[i] != "capsule")
        f.fail("/stats/pairs/kind", "pair " + std::to_string(i) + ": expected \"sphere\" or \"capsule\", got \"" + kinds[i] + "\"");
      s.pairs.capsule.push_back(kinds[i] == "capsule" ? 1 : 0);
    }
    s.pairs.a = f.column<std::int32_t>("/stats/pairs/a", H5T_NATIVE_INT32, H5T_INTEGER, p);
    s.pairs.b = f.column<std::int32_t>("/stats/pairs/b", H5T_NATIVE_INT32, H5T_INTEGER, p);
    s.pairs.frames_before = ints("/stats/pairs/frames_before", p);
    s.pairs.frames_after = ints("/stats/pairs/frames_after", p);
    if (f.exists("/stats/pairs/rest_excluded")) s.pairs.rest_excluded = f.strings("/stats/pairs/rest_excluded", -1);
    s.pairs.broadphase_tested = f.integer_attribute("/stats/pairs", "broadphase_tested");
    s.pairs.broadphase_culled = f.integer_attribute("/stats/pairs", "broadphase_culled");
    const char* masks[] = {"/masks/clean", "/masks/repaired", "/masks/unresolved"};
    for (std::size_t m = 0; m < 3; ++m)
      if (f.exists(masks[m])) s.masks[m] = f.strings(masks[m], -1);
  }
  // the skeleton and clip table, validated as every command validates them
  s.header = read_header_without_frames(path, frames);
  const auto joints = static_cast<std::int32_t>(s.header.num_joints());
  for (std::size_t i = 0; i < s.pairs.a.size(); ++i)
    if (s.pairs.a[i] < 0 || s.pairs.a[i] >= joints || s.pairs.b[i] < 0 || s.pairs.b[i] >= joints)
      throw Error(ErrorKind::bad_data, path + ":/stats/pairs/a: pair " + std::to_string(i) + " (" + s.pairs.name[i] +
                                           ") names a joint outside [0, " + std::to_string(joints) + ")");
  return s;
}

void use_stored_pairs(engine::Skeleton& skel, const PairStatsColumns& pairs, const std::string& path) {
  skel.sphere_pairs.clear();
  skel.capsule_pairs.clear();
  for (std::size_t k = 0; k < pairs.name.size(); ++k) {
    const std::int32_t a = pairs.a[k], b = pairs.b[k];
    const std::string pair = "pair " + std::to_string(k) + " (" + pairs.name[k] + ")";
    if (pairs.capsule[k] == 0) {
      if (!skel.capsule_pairs.empty())
        throw Error(ErrorKind::bad_data, path + ":/stats/pairs/kind: " + pair + " is a sphere pair after a capsule pair");
      skel.sphere_pairs.push_back({a, b});
      continue;
    }
    if (skel.joint_parent[static_cast<std::size_t>(a)] < 0 || skel.joint_parent[static_cast<std::size_t>(b)] < 0)
      throw Error(ErrorKind::bad_data, path + ":/stats/pairs/a: " + pair + " is a capsule of the root, which has no bone");
    skel.capsule_pairs.push_back({a, b});
  }
}

}  // namespace declash::io
