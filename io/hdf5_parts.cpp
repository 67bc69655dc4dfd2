#include "io/hdf5_parts.hpp"

#include <hdf5.h>

#include <array>
#include <charconv>
#include <cstdio>

#include "engine/assert.hpp"
#include "engine/pipeline/input_checksum.hpp"
#include "io/hdf5_handle.hpp"
#include "io/hdf5_strings.hpp"

namespace declash::io {
namespace {

using h5::Handle;

constexpr int kFingerprintSamples = 16;
constexpr hsize_t kHashChunk = 65536;
constexpr const char* kHashDataset = "/stats/part/input_frame_hash";

std::string hex16(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(value));
  return text;
}

std::string range_text(std::int64_t begin, std::int64_t end) { return std::to_string(begin) + ":" + std::to_string(end); }

// rows [begin, begin + count) of a one-dimensional dataset into out, as memory_type
void read_rows(hid_t dataset, hid_t memory_type, std::int64_t begin, std::int64_t count, void* out,
               const std::string& where) {
  if (count == 0) return;
  const hsize_t start = static_cast<hsize_t>(begin), extent = static_cast<hsize_t>(count);
  const Handle file_space = h5::check_handle(H5Dget_space(dataset), ErrorKind::bad_data, where, "no dataspace");
  hsize_t n = 0;
  if (H5Sget_simple_extent_ndims(file_space.get()) != 1 || (H5Sget_simple_extent_dims(file_space.get(), &n, nullptr), n) <
                                                                 start + extent)
    throw Error(ErrorKind::bad_data, where + ": expected at least " + std::to_string(begin + count) + " rows");
  h5::check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &extent, nullptr), ErrorKind::bad_data,
            where, "cannot select rows");
  const Handle memory_space = h5::check_handle(H5Screate_simple(1, &extent, nullptr), ErrorKind::bad_data, where,
                                               "cannot create a dataspace");
  h5::check(H5Dread(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, out), ErrorKind::bad_data,
            where, ("cannot read rows [" + std::to_string(begin) + ", " + std::to_string(begin + count) + ")").c_str());
}

Handle open_dataset(hid_t file, const std::string& path, const std::string& object) {
  if (H5Lexists(file, object.c_str(), H5P_DEFAULT) <= 0)
    throw Error(ErrorKind::bad_data, path + ":" + object + ": missing (a part file has it)");
  return h5::check_handle(H5Dopen2(file, object.c_str(), H5P_DEFAULT), ErrorKind::bad_data, path + ":" + object,
                          "cannot open the dataset");
}

std::int64_t whole(const std::string& path, const std::string& name, const std::string& text) {
  long long value = 0;
  const auto [at, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || at != text.data() + text.size() || value < 0)
    throw Error(ErrorKind::bad_data, path + ":/provenance attribute " + name + ": expected a whole number, got \"" + text + "\"");
  return value;
}

std::pair<std::int64_t, std::int64_t> range(const std::string& path, const std::string& name, const std::string& text) {
  const std::size_t colon = text.find(':');
  if (colon == std::string::npos)
    throw Error(ErrorKind::bad_data, path + ":/provenance attribute " + name + ": expected begin:end, got \"" + text + "\"");
  const auto r = std::make_pair(whole(path, name, text.substr(0, colon)), whole(path, name, text.substr(colon + 1)));
  if (r.second < r.first)
    throw Error(ErrorKind::bad_data, path + ":/provenance attribute " + name + ": the range " + text + " ends before it begins");
  return r;
}

// the stat columns in the order the writer makes them (io/hdf5_writer.cpp)
constexpr std::array<const char*, 11> kStatNames = {
    "energy_before", "energy_after", "sphere_before", "capsule_before", "sphere_after",
    "capsule_after", "penetration_before", "penetration_after", "rotation_change", "steps", "status"};

}  // namespace

std::uint64_t input_fingerprint(engine::FrameSource& source) {
  const engine::MotionHeader& header = source.header();
  engine::StreamHash h;
  engine::InputChecksum skeleton;
  skeleton.add_skeleton(header);
  const std::uint64_t counts[3] = {skeleton.skeleton_hash(), static_cast<std::uint64_t>(header.num_frames),
                                   static_cast<std::uint64_t>(header.clips.size())};
  h.add_bytes(counts, sizeof counts);
  for (const engine::ClipInfo& clip : header.clips) {
    const std::int64_t range[2] = {clip.start, clip.length};
    h.add_bytes(range, sizeof range);
    h.add_bytes(&clip.fps, sizeof clip.fps);
    h.add_bytes(clip.name.data(), clip.name.size());
    h.add_bytes("", 1);
  }
  engine::FrameBlock block;
  for (int i = 0; i < kFingerprintSamples && header.num_frames > 0; ++i) {
    const std::int64_t frame = header.num_frames * i / kFingerprintSamples;
    source.read(frame, 1, block);
    block.begin = frame;
    std::uint64_t frame_hash = 0;
    engine::InputChecksum::hash_frames(block, header.num_joints(), frame, 1, &frame_hash);
    h.add_bytes(&frame_hash, sizeof frame_hash);
  }
  return h.value();
}

std::vector<std::pair<std::string, std::string>> part_provenance(const engine::PartRange& part,
                                                                 const engine::MotionHeader& header,
                                                                 std::uint64_t fingerprint, std::uint64_t skeleton_hash) {
  return {{"part_index", std::to_string(part.index + 1)},
          {"part_count", std::to_string(part.count)},
          {"part_clips", range_text(part.clip_begin, part.clip_end)},
          {"part_frames", range_text(part.frame_begin, part.frame_end)},
          {"part_input_frames", std::to_string(header.num_frames)},
          {"part_input_clips", std::to_string(header.clips.size())},
          {"part_input_fingerprint", hex16(fingerprint)},
          {"part_skeleton_hash", hex16(skeleton_hash)}};
}

struct PartSink::Impl {
  std::unique_ptr<Hdf5Writer> writer;
  std::string path;
  std::int64_t frame_begin = 0;
  std::int64_t frames = 0;
  Handle hashes;
};

PartSink::PartSink(std::unique_ptr<Hdf5Writer> writer, const std::string& path, std::int64_t frame_begin,
                   std::int64_t frames)
    : impl_(std::make_unique<Impl>()) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  impl.writer = std::move(writer);
  impl.path = path;
  impl.frame_begin = frame_begin;
  impl.frames = frames;
  const hid_t file = impl.writer->file_id();
  const std::string where = path + ":/stats/part";
  const Handle gcpl = h5::check_handle(H5Pcreate(H5P_GROUP_CREATE), ErrorKind::write_failed, where, "cannot create a plist");
  h5::check(H5Pset_obj_track_times(gcpl.get(), 0), ErrorKind::write_failed, where, "cannot disable time stamps");
  const Handle group = h5::check_handle(H5Gcreate2(file, "/stats/part", H5P_DEFAULT, gcpl.get(), H5P_DEFAULT),
                                        ErrorKind::write_failed, where, "cannot create the group");
  const hsize_t dims = static_cast<hsize_t>(frames), max_dims = H5S_UNLIMITED;
  const Handle space = h5::check_handle(H5Screate_simple(1, &dims, &max_dims), ErrorKind::write_failed, where,
                                        "cannot create a dataspace");
  const Handle dcpl = h5::check_handle(H5Pcreate(H5P_DATASET_CREATE), ErrorKind::write_failed, where, "cannot create a plist");
  h5::check(H5Pset_obj_track_times(dcpl.get(), 0), ErrorKind::write_failed, where, "cannot disable time stamps");
  h5::check(H5Pset_chunk(dcpl.get(), 1, &kHashChunk), ErrorKind::write_failed, where, "cannot set the chunk shape");
  impl.hashes = h5::check_handle(H5Dcreate2(group.get(), "input_frame_hash", H5T_STD_U64LE, space.get(), H5P_DEFAULT,
                                            dcpl.get(), H5P_DEFAULT),
                                 ErrorKind::write_failed, path + ":" + kHashDataset, "cannot create the dataset");
}

PartSink::~PartSink() {
  const h5::LibraryScope library;
  impl_->hashes.reset();  // before the writer abandons its file
}

void PartSink::prepare(const engine::FrameBlock& block) const { impl_->writer->prepare(block); }

void PartSink::write(const engine::FrameBlock& block, std::span<const engine::FrameStats> stats) {
  impl_->writer->write(block, stats);
}

void PartSink::input_hashes(std::int64_t begin, std::span<const std::uint64_t> hashes) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  if (hashes.empty()) return;
  const std::string where = impl.path + ":" + kHashDataset;
  const hsize_t start = static_cast<hsize_t>(begin - impl.frame_begin), extent = hashes.size();
  DECLASH_ASSERT(begin >= impl.frame_begin && static_cast<std::int64_t>(start + extent) <= impl.frames);
  const Handle file_space = h5::check_handle(H5Dget_space(impl.hashes.get()), ErrorKind::write_failed, where, "no dataspace");
  h5::check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &extent, nullptr),
            ErrorKind::write_failed, where, "cannot select rows");
  const Handle memory_space = h5::check_handle(H5Screate_simple(1, &extent, nullptr), ErrorKind::write_failed, where,
                                               "cannot create a dataspace");
  h5::check(H5Dwrite(impl.hashes.get(), H5T_NATIVE_UINT64, memory_space.get(), file_space.get(), H5P_DEFAULT,
                     hashes.data()),
            ErrorKind::write_failed, where, "cannot write");
}

void PartSink::finish(const engine::RunSummary& summary) {
  {
    const h5::LibraryScope library;
    impl_->hashes.reset();
  }
  impl_->writer->finish(summary);
}

PartInfo read_part_info(const std::string& path) {
  PartInfo p;
  p.path = path;
  p.provenance = read_provenance(path);
  auto text = [&](const char* name) -> std::string {
    const ProvenanceAttribute* a = p.provenance.find(name);
    if (a == nullptr)
      throw Error(ErrorKind::bad_data, path + ":/provenance: no attribute " + name +
                                           " (not a part file: make parts with check --frames-out or repair and --part K/N)");
    return a->text;
  };
  p.index = static_cast<int>(whole(path, "part_index", text("part_index"))) - 1;
  p.count = static_cast<int>(whole(path, "part_count", text("part_count")));
  if (p.count < 1 || p.index < 0 || p.index >= p.count)
    throw Error(ErrorKind::bad_data, path + ":/provenance: part " + text("part_index") + " of " + text("part_count") +
                                         " is not a part of a split run");
  std::tie(p.clip_begin, p.clip_end) = range(path, "part_clips", text("part_clips"));
  std::tie(p.frame_begin, p.frame_end) = range(path, "part_frames", text("part_frames"));
  p.input_frames = whole(path, "part_input_frames", text("part_input_frames"));
  p.input_clips = whole(path, "part_input_clips", text("part_input_clips"));
  p.fingerprint = text("part_input_fingerprint");
  p.skeleton_hash = text("part_skeleton_hash");
  const h5::LibraryScope library;
  const Handle file = h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::missing_input, path,
                                       "cannot open");
  p.has_frames = H5Lexists(file.get(), "frames", H5P_DEFAULT) > 0;
  if (H5Aexists(file.get(), "quat_order") > 0) {
    const Handle a = h5::check_handle(H5Aopen(file.get(), "quat_order", H5P_DEFAULT), ErrorKind::bad_data,
                                      path + ":/ attribute quat_order", "cannot open");
    const std::vector<std::string> order_text = h5::read_string_attribute(a.get(), ErrorKind::bad_data, path + ":/ attribute quat_order");
    const auto order = order_text.size() == 1 ? parse_quat_order(order_text[0]) : std::nullopt;
    if (!order) throw Error(ErrorKind::bad_data, path + ":/ attribute quat_order: expected \"xyzw\" or \"wxyz\"");
    p.quat_order = *order;
  }
  return p;
}

FrameLayout stats_layout(const std::string& path) {
  const h5::LibraryScope library;
  const Handle file = h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::missing_input, path,
                                       "cannot open");
  const std::string object = "/stats/frames/energy_before";
  const Handle dataset = open_dataset(file.get(), path, object);
  const Handle plist = h5::check_handle(H5Dget_create_plist(dataset.get()), ErrorKind::bad_data, path + ":" + object,
                                        "cannot read the plist");
  FrameLayout layout;
  hsize_t chunk = 0;
  if (H5Pget_layout(plist.get()) != H5D_CHUNKED || H5Pget_chunk(plist.get(), 1, &chunk) != 1 || chunk == 0)
    throw Error(ErrorKind::bad_data, path + ":" + object + ": expected a chunked one-dimensional dataset");
  layout.chunk_frames = static_cast<std::int64_t>(chunk);
  for (int i = 0; i < H5Pget_nfilters(plist.get()); ++i) {
    unsigned flags = 0, values[8] = {};
    std::size_t n = 8;
    char name[64];
    const H5Z_filter_t filter = H5Pget_filter2(plist.get(), static_cast<unsigned>(i), &flags, &n, values, sizeof name, name, nullptr);
    if (filter == H5Z_FILTER_DEFLATE && n >= 1) layout.gzip_level = static_cast<int>(values[0]);
    if (filter == H5Z_FILTER_SHUFFLE) layout.shuffle = true;
  }
  return layout;
}

struct PartStatsReader::Impl {
  PartInfo part;
  Handle file;
  std::array<Handle, kStatNames.size()> columns;
  Handle hashes;
  std::vector<float> floats;
  std::vector<std::int32_t> ints;
  std::vector<std::uint8_t> bytes;
  std::vector<double> wide;
  Handle rotation, translation, coordinates;
  std::string where(const std::string& object) const { return part.path + ":" + object; }
};

PartStatsReader::PartStatsReader(const PartInfo& part) : impl_(std::make_unique<Impl>()) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  impl.part = part;
  impl.file = h5::check_handle(H5Fopen(part.path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::missing_input,
                               part.path, "cannot open");
  for (std::size_t c = 0; c < kStatNames.size(); ++c)
    impl.columns[c] = open_dataset(impl.file.get(), part.path, std::string("/stats/frames/") + kStatNames[c]);
  impl.hashes = open_dataset(impl.file.get(), part.path, kHashDataset);
  if (part.has_frames) {
    impl.rotation = open_dataset(impl.file.get(), part.path, "/frames/local_rotation");
    impl.translation = open_dataset(impl.file.get(), part.path, "/frames/root_translation");
    if (H5Lexists(impl.file.get(), "/frames/joint_position", H5P_DEFAULT) > 0)
      impl.coordinates = open_dataset(impl.file.get(), part.path, "/frames/joint_position");
  }
}

void PartStatsReader::read_frames(std::int64_t begin, std::int64_t count, int joints, engine::FrameBlock& out,
                                  int coordinates) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  DECLASH_ASSERT(impl.part.has_frames && begin >= impl.part.frame_begin && begin + count <= impl.part.frame_end);
  if (coordinates > 0 && !impl.coordinates.valid())
    throw Error(ErrorKind::bad_data, impl.where("/frames/joint_position") + ": missing (the skeleton has joint coordinates)");
  out.resize(count, joints, coordinates);
  out.begin = begin;
  if (count == 0) return;
  // rows of a [N, a, b] (or [N, a]) dataset into floats, through double where the file stores more
  auto rows = [&](hid_t dataset, const char* object, hsize_t a, hsize_t b, int rank, float* values) {
    const std::string where = impl.where(object);
    const hsize_t start[3] = {static_cast<hsize_t>(begin), 0, 0}, extent[3] = {static_cast<hsize_t>(count), a, b};
    const Handle space = h5::check_handle(H5Dget_space(dataset), ErrorKind::bad_data, where, "no dataspace");
    hsize_t dims[3] = {};
    if (H5Sget_simple_extent_ndims(space.get()) != rank || (H5Sget_simple_extent_dims(space.get(), dims, nullptr), dims[1]) != a ||
        (rank == 3 && dims[2] != b) || dims[0] < start[0] + extent[0])
      throw Error(ErrorKind::bad_data, where + ": not the shape of the merged file's frames");
    h5::check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, extent, nullptr), ErrorKind::bad_data, where,
              "cannot select frames");
    const Handle memory = h5::check_handle(H5Screate_simple(rank, extent, nullptr), ErrorKind::bad_data, where,
                                           "cannot create a dataspace");
    const Handle type = h5::check_handle(H5Dget_type(dataset), ErrorKind::bad_data, where, "no datatype");
    const std::size_t n = static_cast<std::size_t>(count) * static_cast<std::size_t>(a * (rank == 3 ? b : 1));
    if (H5Tget_size(type.get()) > sizeof(float)) {
      impl.wide.resize(n);
      h5::check(H5Dread(dataset, H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, impl.wide.data()),
                ErrorKind::bad_data, where, "cannot read frames");
      for (std::size_t i = 0; i < n; ++i) values[i] = static_cast<float>(impl.wide[i]);
    } else {
      h5::check(H5Dread(dataset, H5T_NATIVE_FLOAT, memory.get(), space.get(), H5P_DEFAULT, values), ErrorKind::bad_data,
                where, "cannot read frames");
    }
  };
  rows(impl.rotation.get(), "/frames/local_rotation", static_cast<hsize_t>(joints), 4, 3, out.local_rotation.data());
  rows(impl.translation.get(), "/frames/root_translation", 3, 1, 2, out.root_translation.data());
  if (coordinates > 0) {
    // float64 as the run wrote them: merge writes them back unchanged
    const std::string where = impl.where("/frames/joint_position");
    const hsize_t start[2] = {static_cast<hsize_t>(begin), 0}, extent[2] = {static_cast<hsize_t>(count), static_cast<hsize_t>(coordinates)};
    const Handle space = h5::check_handle(H5Dget_space(impl.coordinates.get()), ErrorKind::bad_data, where, "no dataspace");
    hsize_t dims[2] = {};
    if (H5Sget_simple_extent_ndims(space.get()) != 2 || (H5Sget_simple_extent_dims(space.get(), dims, nullptr), dims[1]) != extent[1] ||
        dims[0] < start[0] + extent[0])
      throw Error(ErrorKind::bad_data, where + ": not the shape of the merged file's frames");
    h5::check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, extent, nullptr), ErrorKind::bad_data, where,
              "cannot select frames");
    const Handle memory = h5::check_handle(H5Screate_simple(2, extent, nullptr), ErrorKind::bad_data, where,
                                           "cannot create a dataspace");
    h5::check(H5Dread(impl.coordinates.get(), H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT, out.joint_position.data()),
              ErrorKind::bad_data, where, "cannot read frames");
  }
  if (impl.part.quat_order == QuatOrder::xyzw) {
    float* q = out.local_rotation.data();
    for (std::size_t i = 0; i < out.local_rotation.size(); i += 4) {
      const float x = q[i], y = q[i + 1], z = q[i + 2], w = q[i + 3];
      q[i] = w;
      q[i + 1] = x;
      q[i + 2] = y;
      q[i + 3] = z;
    }
  }
}

PartStatsReader::~PartStatsReader() {
  const h5::LibraryScope library;
  impl_.reset();
}

void PartStatsReader::read_frame_stats(std::int64_t begin, std::int64_t count, engine::FrameStats* out) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  DECLASH_ASSERT(begin >= impl.part.frame_begin && begin + count <= impl.part.frame_end);
  const auto n = static_cast<std::size_t>(count);
  impl.floats.resize(n);
  for (std::size_t c = 0; c < kStatNames.size(); ++c) {
    const std::string where = impl.where(std::string("/stats/frames/") + kStatNames[c]);
    if (c == 9) {
      impl.ints.resize(n);
      read_rows(impl.columns[c].get(), H5T_NATIVE_INT32, begin, count, impl.ints.data(), where);
      for (std::size_t f = 0; f < n; ++f) out[f].steps = impl.ints[f];
      continue;
    }
    if (c == 10) {
      impl.bytes.resize(n);
      read_rows(impl.columns[c].get(), H5T_NATIVE_UINT8, begin, count, impl.bytes.data(), where);
      for (std::size_t f = 0; f < n; ++f) {
        if (impl.bytes[f] >= engine::kFrameStatusCount)
          throw Error(ErrorKind::bad_data, where + ": frame " + std::to_string(begin + static_cast<std::int64_t>(f)) +
                                               ": status " + std::to_string(impl.bytes[f]) + " is not a status");
        out[f].status = static_cast<engine::FrameStatus>(impl.bytes[f]);
      }
      continue;
    }
    read_rows(impl.columns[c].get(), H5T_NATIVE_FLOAT, begin, count, impl.floats.data(), where);
    for (std::size_t f = 0; f < n; ++f) {
      engine::FrameStats& s = out[f];
      const float v = impl.floats[f];
      switch (c) {
        case 0: s.before.total = v; break;
        case 1: s.after.total = v; break;
        case 2: s.before.sphere = v; break;
        case 3: s.before.capsule = v; break;
        case 4: s.after.sphere = v; break;
        case 5: s.after.capsule = v; break;
        case 6: s.before.penetration = v; break;
        case 7: s.after.penetration = v; break;
        default: s.rotation_change = v; break;
      }
    }
  }
}

void PartStatsReader::read_input_hashes(std::int64_t begin, std::int64_t count, std::uint64_t* out) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  read_rows(impl.hashes.get(), H5T_NATIVE_UINT64, begin - impl.part.frame_begin, count, out, impl.where(kHashDataset));
}

PairStatsColumns PartStatsReader::read_pairs() {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  const hid_t file = impl.file.get();
  PairStatsColumns p;
  const Handle names = open_dataset(file, impl.part.path, "/stats/pairs/name");
  p.name = h5::read_string_dataset(names.get(), ErrorKind::bad_data, impl.where("/stats/pairs/name"));
  const auto n = static_cast<std::int64_t>(p.name.size());
  const Handle kinds = open_dataset(file, impl.part.path, "/stats/pairs/kind");
  for (const std::string& kind : h5::read_string_dataset(kinds.get(), ErrorKind::bad_data, impl.where("/stats/pairs/kind")))
    p.capsule.push_back(kind == "capsule" ? 1 : 0);
  auto column = [&](const char* name, hid_t type, auto& values) {
    values.resize(static_cast<std::size_t>(n));
    const Handle d = open_dataset(file, impl.part.path, std::string("/stats/pairs/") + name);
    read_rows(d.get(), type, 0, n, values.data(), impl.where(std::string("/stats/pairs/") + name));
  };
  if (static_cast<std::int64_t>(p.capsule.size()) != n)
    throw Error(ErrorKind::bad_data, impl.where("/stats/pairs/kind") + ": expected " + std::to_string(n) + " elements");
  column("a", H5T_NATIVE_INT32, p.a);
  column("b", H5T_NATIVE_INT32, p.b);
  column("frames_before", H5T_NATIVE_INT64, p.frames_before);
  column("frames_after", H5T_NATIVE_INT64, p.frames_after);
  const Handle rest = open_dataset(file, impl.part.path, "/stats/pairs/rest_excluded");
  p.rest_excluded = h5::read_string_dataset(rest.get(), ErrorKind::bad_data, impl.where("/stats/pairs/rest_excluded"));
  for (const char* name : {"broadphase_tested", "broadphase_culled"}) {
    const Handle a = h5::check_handle(H5Aopen_by_name(file, "/stats/pairs", name, H5P_DEFAULT, H5P_DEFAULT),
                                      ErrorKind::bad_data, impl.where("/stats/pairs") + " attribute " + name, "cannot open");
    long long value = 0;
    h5::check(H5Aread(a.get(), H5T_NATIVE_LLONG, &value), ErrorKind::bad_data,
              impl.where("/stats/pairs") + " attribute " + name, "cannot read");
    (name[11] == 't' ? p.broadphase_tested : p.broadphase_culled) = value;
  }
  return p;
}

}  // namespace declash::io
