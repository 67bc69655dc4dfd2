#include "io/hdf5_writer.hpp"

#include "io/input_guard.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <type_traits>

#include "engine/assert.hpp"
#include "io/atomic_file.hpp"
#include "io/direct_rotations.hpp"
#include "io/hdf5_copy.hpp"
#include "io/hdf5_reader_impl.hpp"
#include "io/hdf5_strings.hpp"
#include "io/precompressed_chunks.hpp"

namespace declash::io {

namespace {

using h5::Handle;
constexpr ErrorKind kWrite = ErrorKind::write_failed;

// per-frame statistics columns, in the order they are created and written
enum StatColumn {
  kEnergyBefore, kEnergyAfter, kSphereBefore, kCapsuleBefore, kSphereAfter, kCapsuleAfter,
  kPenetrationBefore, kPenetrationAfter, kRotationChange, kSteps, kStatus, kStatColumns
};
constexpr std::array<const char*, kStatColumns> kStatNames = {
    "energy_before", "energy_after", "sphere_before", "capsule_before", "sphere_after",
    "capsule_after", "penetration_before", "penetration_after", "rotation_change", "steps", "status"};

// the value of a float column of /stats/frames for one frame, as write() stores it
float stat_value(const engine::FrameStats& s, int column) {
  switch (column) {
    case kEnergyBefore: return s.before.total;
    case kEnergyAfter: return s.after.total;
    case kSphereBefore: return s.before.sphere;
    case kCapsuleBefore: return s.before.capsule;
    case kSphereAfter: return s.after.sphere;
    case kCapsuleAfter: return s.after.capsule;
    case kRotationChange: return s.rotation_change;
    case kPenetrationBefore: return s.before.penetration;
    default: return s.after.penetration;
  }
}

// How the workers may deflate one dataset's chunks ahead for libhdf5's deflate filter: on when its
// filters are deflate, after a shuffle or alone, over chunks of whole frames whose bytes are the memory
// values write() hands libhdf5 (a little-endian file type of the same size: no conversion)
struct ChunkPlan {
  bool on = false;
  int level = 0;
  bool shuffle = false;
  std::int64_t chunk_frames = 0;
  std::size_t element_bytes = 0;
};

// row: the dataset's dimensions after the frame axis, which each chunk must span whole
ChunkPlan plan_chunks(hid_t dataset, hid_t file_type, std::initializer_list<hsize_t> row) {
  if (dataset < 0 || std::endian::native != std::endian::little) return {};
  const Handle type(H5Dget_type(dataset));
  const Handle plist(H5Dget_create_plist(dataset));
  if (!type.valid() || !plist.valid() || H5Tequal(type.get(), file_type) <= 0 || H5Pget_layout(plist.get()) != H5D_CHUNKED)
    return {};
  const int rank = 1 + static_cast<int>(row.size());
  hsize_t chunk[4] = {0, 0, 0, 0};
  if (rank > 4 || H5Pget_chunk(plist.get(), 4, chunk) != rank || chunk[0] == 0) return {};
  if (!std::equal(row.begin(), row.end(), chunk + 1)) return {};
  ChunkPipeline filters;
  if (!decodable_pipeline(plist.get(), filters) || !filters.deflate || filters.deflate_level < 0) return {};
  return {true, filters.deflate_level, filters.shuffle, static_cast<std::int64_t>(chunk[0]), H5Tget_size(file_type)};
}

// On a worker: the chunks that lie whole in frames [begin, begin + count) (and in the dataset's
// `frames`), each filled by fill(first frame, frames, bytes) as write() will hand it to libhdf5, shuffled
// when the dataset shuffles, deflated ahead. A chunk the block holds only part of (a shard edge off the
// chunk grid, the file's short last chunk) is left to the filter itself.
template <class Fill>
void precompress_whole_chunks(const ChunkPlan& plan, std::uint64_t owner, std::int64_t begin, std::int64_t count,
                              std::int64_t frames, std::size_t frame_bytes, Fill fill) {
  if (!plan.on || count <= 0) return;
  const std::int64_t c = plan.chunk_frames, end = begin + count;
  for (std::int64_t first = (begin + c - 1) / c * c; first + c <= end && first + c <= frames; first += c) {
    // a shuffled chunk is filled into this thread's reused buffer and shuffled into the store's own; an
    // unshuffled one is filled straight into the buffer the store keeps
    thread_local std::vector<unsigned char> unshuffled;
    std::vector<unsigned char> kept;
    std::vector<unsigned char>& bytes = plan.shuffle ? unshuffled : kept;
    bytes.resize(static_cast<std::size_t>(c) * frame_bytes);
    fill(first, c, bytes.data());
    precompress_chunk(owner, plan.level,
                      plan.shuffle ? hdf5_shuffled(bytes.data(), bytes.size(), plan.element_bytes) : std::move(kept));
  }
}

// the roots a derived file never copies from its input: it writes its own
bool is_regenerated(const std::string& name) {
  return name == "frames" || name == "stats" || name == "masks" || name == "provenance";
}

std::string hex16(std::uint64_t value) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(value));
  return text;
}

// ISO-8601 UTC from SOURCE_DATE_EPOCH when it is a plain number (reproducible builds), else now
std::string created_time() {
  std::time_t seconds = std::time(nullptr);
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH"); epoch != nullptr && *epoch != '\0') {
    char* end = nullptr;
    errno = 0;
    const long long value = std::strtoll(epoch, &end, 10);
    if (errno == 0 && *end == '\0' && value >= 0) seconds = static_cast<std::time_t>(value);
  }
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

// the engine's (w, x, y, z) quaternions in an xyzw file's order
void wxyz_to_xyzw(const float* in, std::size_t quats, float* out) {
  for (std::size_t i = 0; i < quats; ++i) {
    out[4 * i + 0] = in[4 * i + 1];
    out[4 * i + 1] = in[4 * i + 2];
    out[4 * i + 2] = in[4 * i + 3];
    out[4 * i + 3] = in[4 * i + 0];
  }
}

}  // namespace

struct Hdf5Writer::Impl {
  std::string path;
  std::string target_path;  // path, or the end of its symlink chain: the file the commit replaces
  std::string temp_path;
  WriteOptions options;
  engine::MotionHeader header;
  QuatOrder quat_order = QuatOrder::xyzw;
  FrameLayout layout;  // of /frames, and of the per-frame statistics
  const Hdf5Reader::Impl* input = nullptr;  // during the derived constructor only
  hid_t copy_source = -1;                   // or the file it copies from (declash merge: a part file)
  Handle reread_file;                       // the file unchanged float64 values are reread from, when not the input
  std::string input_path;                   // the derived file's input, for provenance

  Handle file;
  Handle gcpl;  // groups: no time stamps
  Handle dcpl;  // small datasets: contiguous, no time stamps
  Handle rotation;
  Handle translation;
  Handle coordinates;  // /frames/joint_position, when the skeleton has joint coordinates
  int num_coordinates = 0;
  std::vector<double> coordinate_buffer;  // a block's coordinates derived from its rotations
  // a derived file's float64 input datasets, reread for the values a run leaves as they were
  Handle stored_rotation;
  Handle stored_translation;
  std::array<Handle, kStatColumns> stat_columns;
  std::int64_t next_frame = 0;
  bool finished = false;
  // the frames' chunks the workers deflate ahead (prepare, io/precompressed_chunks.hpp). Not the
  // statistics columns: their 4 KiB chunks deflate so fast that the store's copies cost more than the
  // serial deflate they move (perf/RESULTS.md, 2026-12-25: check --frames-out 0.77 -> 0.83 s)
  ChunkPlan rotation_plan, translation_plan;
  bool precompresses() const { return rotation_plan.on || translation_plan.on; }

  // reused between writes: the frames in file order, and one statistics column
  std::vector<float> rotation_buffer;
  std::vector<double> wide_buffer;
  std::vector<float> float_column;
  std::vector<std::int32_t> int_column;
  std::vector<std::uint8_t> byte_column;

  std::string where(const std::string& object) const { return path + ":" + object; }
  bool writes_frames() const { return options.mode != WriteMode::stats_only; }
  bool writes_stats() const { return options.mode != WriteMode::frames; }

  void create_file();
  void abandon();
  Handle create_group(hid_t parent, const char* name, const std::string& object);
  Handle frame_dcpl(int rank, const hsize_t* chunk) const;
  Handle frame_dapl() const;
  Handle create_frames_dataset(hid_t group, const char* name, int rank, const hsize_t* dims, hid_t dcpl_id);
  void write_array(hid_t parent, const char* name, hid_t file_type, hid_t memory_type,
                   std::initializer_list<hsize_t> dims, const void* data, const std::string& object);
  void write_scalar(hid_t object, const char* name, hid_t file_type, hid_t memory_type, const void* value,
                    const std::string& context);
  void write_robot_skeleton(hid_t group, const engine::SkeletonSpec& skel);
  void write_new_layout();
  void write_derived_layout();
  void create_stat_columns();
  void write_rows(hid_t dataset, hid_t memory_type, std::int64_t begin, std::int64_t count, hsize_t row_a,
                  hsize_t row_b, int rank, const void* data, const std::string& object);
  void write_frame_rows(hid_t dataset, hid_t stored, std::int64_t begin, std::int64_t count, hsize_t row_a,
                        hsize_t row_b, int rank, const float* data, const std::string& object);
  void write_statistics(const engine::RunSummary& summary);
  void write_provenance(const engine::RunSummary* summary);
  void write_shapes(const engine::SkeletonSpec& shapes);
  void close_all();
  void plan_precompression();
  std::uint64_t owner() const { return reinterpret_cast<std::uintptr_t>(this); }
};

void Hdf5Writer::Impl::create_file() {
  target_path = write_target(path);
  temp_path = temporary_path(target_path);
  // registered before it exists, so an interrupt at any moment after creation removes it
  register_temporary_output(temp_path);
  gcpl = h5::check_handle(H5Pcreate(H5P_GROUP_CREATE), ErrorKind::cannot_create, path, "cannot create a plist");
  h5::check(H5Pset_obj_track_times(gcpl.get(), 0), ErrorKind::cannot_create, path, "cannot disable time stamps");
  dcpl = h5::check_handle(H5Pcreate(H5P_DATASET_CREATE), ErrorKind::cannot_create, path, "cannot create a plist");
  h5::check(H5Pset_obj_track_times(dcpl.get(), 0), ErrorKind::cannot_create, path, "cannot disable time stamps");
  const Handle fcpl = h5::check_handle(H5Pcreate(H5P_FILE_CREATE), ErrorKind::cannot_create, path, "cannot create a plist");
  h5::check(H5Pset_obj_track_times(fcpl.get(), 0), ErrorKind::cannot_create, path, "cannot disable time stamps");
  // semi close degree: closing the file with an object still open is an error, never a silent deferral
  const Handle fapl = h5::check_handle(H5Pcreate(H5P_FILE_ACCESS), ErrorKind::cannot_create, path, "cannot create a plist");
  h5::check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_SEMI), ErrorKind::cannot_create, path, "cannot set close degree");
  file = h5::check_handle(H5Fcreate(temp_path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), ErrorKind::cannot_create,
                          path, ("cannot create " + temp_path).c_str());
}

Handle Hdf5Writer::Impl::create_group(hid_t parent, const char* name, const std::string& object) {
  return h5::check_handle(H5Gcreate2(parent, name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), kWrite, where(object),
                          "cannot create the group");
}

Handle Hdf5Writer::Impl::frame_dcpl(int rank, const hsize_t* chunk) const {
  Handle plist = h5::check_handle(H5Pcopy(dcpl.get()), kWrite, path, "cannot copy a plist");
  h5::check(H5Pset_chunk(plist.get(), rank, chunk), kWrite, path, "cannot set the chunk shape");
  if (layout.gzip_level >= 0) {
    h5::check(H5Pset_shuffle(plist.get()), kWrite, path, "cannot set shuffle");
    h5::check(H5Pset_deflate(plist.get(), static_cast<unsigned>(layout.gzip_level)), kWrite, path, "cannot set gzip");
  }
  return plist;
}

// a chunk cache of a few MiB, so that blocks not aligned to chunks never recompress a chunk twice
Handle Hdf5Writer::Impl::frame_dapl() const {
  Handle plist = h5::check_handle(H5Pcreate(H5P_DATASET_ACCESS), kWrite, path, "cannot create a plist");
  h5::check(H5Pset_chunk_cache(plist.get(), 1009, std::size_t{8} << 20, 1.0), kWrite, path, "cannot size the chunk cache");
  return plist;
}

Handle Hdf5Writer::Impl::create_frames_dataset(hid_t group, const char* name, int rank, const hsize_t* dims,
                                               hid_t dcpl_id) {
  // unlimited along N: a chunk may then be longer than the dataset (tiny files, N = 0)
  hsize_t max_dims[3] = {H5S_UNLIMITED, dims[1], rank > 2 ? dims[2] : 0};
  const Handle space = h5::check_handle(H5Screate_simple(rank, dims, max_dims), kWrite, path, "cannot create a dataspace");
  return h5::check_handle(H5Dcreate2(group, name, H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, dcpl_id, frame_dapl().get()),
                          kWrite, where(std::string("/frames/") + name), "cannot create the dataset");
}

void Hdf5Writer::Impl::write_array(hid_t parent, const char* name, hid_t file_type, hid_t memory_type,
                                   std::initializer_list<hsize_t> dims, const void* data, const std::string& object) {
  const Handle space = h5::check_handle(H5Screate_simple(static_cast<int>(dims.size()), dims.begin(), nullptr), kWrite,
                                        where(object), "cannot create a dataspace");
  const Handle dataset = h5::check_handle(
      H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), kWrite, where(object),
      "cannot create the dataset");
  hsize_t points = 1;
  for (hsize_t d : dims) points *= d;
  if (points == 0) return;
  h5::check(H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), kWrite, where(object),
            "cannot write");
}

void Hdf5Writer::Impl::write_scalar(hid_t object, const char* name, hid_t file_type, hid_t memory_type,
                                    const void* value, const std::string& context) {
  const Handle space = h5::check_handle(H5Screate(H5S_SCALAR), kWrite, context, "cannot create a dataspace");
  const Handle attribute = h5::check_handle(H5Acreate2(object, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                                            kWrite, context + " attribute " + name, "cannot create");
  h5::check(H5Awrite(attribute.get(), memory_type, value), kWrite, context + " attribute " + name, "cannot write");
}

// skeleton, clips and empty frame datasets of a file made from a header
void Hdf5Writer::Impl::write_new_layout() {
  const hid_t root = file.get();
  h5::write_string_attribute(root, "format", "declash.motion", kWrite, where("/"));
  const std::int64_t version = 1;
  write_scalar(root, "format_version", H5T_STD_I64LE, H5T_NATIVE_INT64, &version, where("/"));
  h5::write_string_attribute(root, "quat_order", quat_order_name(quat_order), kWrite, where("/"));

  const engine::SkeletonSpec& skel = header.skeleton;
  const auto joints = static_cast<hsize_t>(header.num_joints());
  {
    const Handle group = create_group(root, "skeleton", "/skeleton");
    h5::write_string_dataset(group.get(), "node_names", skel.joint_name, dcpl.get(), kWrite, where("/skeleton/node_names"));
    write_array(group.get(), "parent_indices", H5T_STD_I32LE, H5T_NATIVE_INT32, {joints}, skel.joint_parent.data(),
                "/skeleton/parent_indices");
    write_array(group.get(), "local_translation", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {joints, 3},
                skel.joint_offset.data(), "/skeleton/local_translation");
    if (!skel.joint_radius.empty())
      write_array(group.get(), "sphere_radius", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {joints}, skel.joint_radius.data(),
                  "/skeleton/sphere_radius");
    if (!skel.bone_radius.empty())
      write_array(group.get(), "capsule_radius", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {joints}, skel.bone_radius.data(),
                  "/skeleton/capsule_radius");
    write_robot_skeleton(group.get(), skel);
  }
  {
    const std::size_t clips = header.clips.size();
    std::vector<std::string> names(clips);
    std::vector<std::int64_t> start(clips), length(clips);
    std::vector<float> fps(clips);
    for (std::size_t k = 0; k < clips; ++k) {
      names[k] = header.clips[k].name;
      start[k] = header.clips[k].start;
      length[k] = header.clips[k].length;
      fps[k] = header.clips[k].fps;
    }
    const Handle group = create_group(root, "clips", "/clips");
    h5::write_string_dataset(group.get(), "name", names, dcpl.get(), kWrite, where("/clips/name"));
    write_array(group.get(), "start", H5T_STD_I64LE, H5T_NATIVE_INT64, {clips}, start.data(), "/clips/start");
    write_array(group.get(), "length", H5T_STD_I64LE, H5T_NATIVE_INT64, {clips}, length.data(), "/clips/length");
    write_array(group.get(), "fps", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {clips}, fps.data(), "/clips/fps");
    if (!header.clip_joint_offset.empty()) {
      DECLASH_ASSERT(header.clip_joint_offset.size() == clips * joints * 3);
      write_array(group.get(), "local_translation", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {clips, joints, 3},
                  header.clip_joint_offset.data(), "/clips/local_translation");
    }
  }
  if (writes_frames()) {
    const Handle group = create_group(root, "frames", "/frames");
    const auto frames = static_cast<hsize_t>(header.num_frames);
    const auto chunk = static_cast<hsize_t>(layout.chunk_frames);
    const hsize_t rotation_dims[3] = {frames, joints, 4}, rotation_chunk[3] = {chunk, joints, 4};
    const hsize_t translation_dims[2] = {frames, 3}, translation_chunk[2] = {chunk, 3};
    rotation = create_frames_dataset(group.get(), "local_rotation", 3, rotation_dims, frame_dcpl(3, rotation_chunk).get());
    translation = create_frames_dataset(group.get(), "root_translation", 2, translation_dims,
                                        frame_dcpl(2, translation_chunk).get());
    num_coordinates = header.skeleton.joint_dof.empty() ? 0 : header.num_coordinates();
    if (num_coordinates > 0) {
      const auto width = static_cast<hsize_t>(num_coordinates);
      const hsize_t dims[2] = {frames, width}, chunk_dims[2] = {chunk, width}, max_dims[2] = {H5S_UNLIMITED, width};
      const Handle space = h5::check_handle(H5Screate_simple(2, dims, max_dims), kWrite, path, "cannot create a dataspace");
      coordinates = h5::check_handle(H5Dcreate2(group.get(), "joint_position", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                                frame_dcpl(2, chunk_dims).get(), frame_dapl().get()),
                                     kWrite, where("/frames/joint_position"), "cannot create the dataset");
    }
  }
}

// joint frames, degrees of freedom, bone names, collider flags and the pair list, where the skeleton has them
void Hdf5Writer::Impl::write_robot_skeleton(hid_t group, const engine::SkeletonSpec& skel) {
  const auto joints = static_cast<hsize_t>(skel.joint_parent.size());
  if (!skel.joint_dof.empty()) {
    std::vector<std::string> types;
    std::vector<float> axis, range, frame;
    for (const engine::JointDof& d : skel.joint_dof) {
      types.emplace_back(engine::dof_type_name(d.type));
      axis.insert(axis.end(), d.axis.begin(), d.axis.end());
      range.push_back(d.lower);
      range.push_back(d.upper);
      frame.insert(frame.end(), d.frame.begin(), d.frame.end());
    }
    h5::write_string_dataset(group, "dof_type", types, dcpl.get(), kWrite, where("/skeleton/dof_type"));
    write_array(group, "dof_axis", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {joints, 3}, axis.data(), "/skeleton/dof_axis");
    write_array(group, "dof_range", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {joints, 2}, range.data(), "/skeleton/dof_range");
    write_array(group, "joint_frame", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {joints, 4}, frame.data(), "/skeleton/joint_frame");
  }
  if (!skel.bone_name.empty())
    h5::write_string_dataset(group, "bone_name", skel.bone_name, dcpl.get(), kWrite, where("/skeleton/bone_name"));
  // the flags only where some shape is no collider: a run's --shapes choice stays a run's
  auto flags = [&](const char* name, const std::vector<std::uint8_t>& values) {
    if (std::find(values.begin(), values.end(), std::uint8_t{0}) == values.end()) return;
    write_array(group, name, H5T_STD_U8LE, H5T_NATIVE_UINT8, {joints}, values.data(), std::string("/skeleton/") + name);
  };
  if (!skel.joint_dof.empty()) {
    flags("sphere_collides", skel.joint_collides);
    flags("capsule_collides", skel.bone_collides);
  }
  if (!skel.listed_pairs.empty()) {
    std::vector<std::string> a, b;
    for (const engine::PairPattern& p : skel.listed_pairs) {
      a.push_back(p.a);
      b.push_back(p.b);
    }
    h5::write_string_dataset(group, "collision_pair_a", a, dcpl.get(), kWrite, where("/skeleton/collision_pair_a"));
    h5::write_string_dataset(group, "collision_pair_b", b, dcpl.get(), kWrite, where("/skeleton/collision_pair_b"));
  }
}

// the run's radii over the copied /skeleton: a file records the shapes its statistics were computed with
void Hdf5Writer::Impl::write_shapes(const engine::SkeletonSpec& shapes) {
  const Handle group = h5::check_handle(H5Gopen2(file.get(), "skeleton", H5P_DEFAULT), kWrite, where("/skeleton"),
                                        "cannot open the copied group");
  const auto joints = static_cast<hsize_t>(shapes.joint_parent.size());
  for (const char* name : {"sphere_radius", "capsule_radius"})
    if (H5Lexists(group.get(), name, H5P_DEFAULT) > 0)
      h5::check(H5Ldelete(group.get(), name, H5P_DEFAULT), kWrite, where(std::string("/skeleton/") + name),
                "cannot replace");
  if (!shapes.joint_radius.empty())
    write_array(group.get(), "sphere_radius", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {joints}, shapes.joint_radius.data(),
                "/skeleton/sphere_radius");
  if (!shapes.bone_radius.empty())
    write_array(group.get(), "capsule_radius", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {joints}, shapes.bone_radius.data(),
                "/skeleton/capsule_radius");
}

// Which of the frames' datasets the workers can deflate exactly as libhdf5 would (plan_chunks): not
// where a float64 input's values are reread.
void Hdf5Writer::Impl::plan_precompression() {
  rotation_plan = translation_plan = {};
  if (!writes_frames() || !precompression_reaches_libhdf5()) return;
  if (!stored_rotation.valid())
    rotation_plan = plan_chunks(rotation.get(), H5T_IEEE_F32LE, {static_cast<hsize_t>(header.num_joints()), 4});
  if (!stored_translation.valid()) translation_plan = plan_chunks(translation.get(), H5T_IEEE_F32LE, {3});
}

// everything of the input but the regenerated roots, then /frames with the input's storage settings
void Hdf5Writer::Impl::write_derived_layout() {
  const hid_t source = input != nullptr ? input->file.get() : copy_source;
  h5::copy_attributes(source, file.get(), where("/"));
  for (const std::string& name : h5::link_names(source, where("/")))
    if (!is_regenerated(name)) h5::copy_link(source, file.get(), name, where("/" + name));
  if (options.shapes != nullptr) write_shapes(*options.shapes);
  if (!writes_frames()) return;

  const Handle source_frames = h5::check_handle(H5Gopen2(source, "frames", H5P_DEFAULT), kWrite, where("/frames"),
                                                "cannot open the input's group");
  const Handle group = create_group(file.get(), "frames", "/frames");
  h5::copy_attributes(source_frames.get(), group.get(), where("/frames"));
  // the frame datasets: the input's dataspace, chunking, filters and element type (float64 stays float64)
  auto recreate = [&](hid_t in, const char* name, Handle& stored) {
    const std::string object = std::string("/frames/") + name;
    const Handle space = h5::check_handle(H5Dget_space(in), kWrite, where(object), "cannot read the input's dataspace");
    const Handle plist = h5::check_handle(H5Dget_create_plist(in), kWrite, where(object), "cannot read the input's plist");
    const Handle type = h5::check_handle(H5Dget_type(in), kWrite, where(object), "cannot read the input's type");
    h5::check(H5Pset_obj_track_times(plist.get(), 0), kWrite, where(object), "cannot disable time stamps");
    Handle out = h5::check_handle(
        H5Dcreate2(group.get(), name, type.get(), space.get(), H5P_DEFAULT, plist.get(), frame_dapl().get()), kWrite,
        where(object), "cannot create the dataset");
    h5::copy_attributes(in, out.get(), where(object));
    if (H5Tget_size(type.get()) > sizeof(float))
      stored = h5::check_handle(H5Dopen2(source_frames.get(), name, H5P_DEFAULT), ErrorKind::bad_data,
                                input_path + ":" + object, "cannot open");
    return out;
  };
  const Handle copied_rotation = input != nullptr ? Handle() : h5::check_handle(
      H5Dopen2(source_frames.get(), "local_rotation", H5P_DEFAULT), ErrorKind::bad_data, input_path + ":/frames/local_rotation", "cannot open");
  const Handle copied_translation = input != nullptr ? Handle() : h5::check_handle(
      H5Dopen2(source_frames.get(), "root_translation", H5P_DEFAULT), ErrorKind::bad_data, input_path + ":/frames/root_translation", "cannot open");
  rotation = recreate(input != nullptr ? input->rotation.get() : copied_rotation.get(), "local_rotation", stored_rotation);
  translation = recreate(input != nullptr ? input->translation.get() : copied_translation.get(), "root_translation",
                         stored_translation);
  // a robot's joint coordinates follow the frames (the pipeline rewrites those of the frames it moved)
  if (input != nullptr && input->num_coordinates > 0) {
    Handle unused;
    coordinates = recreate(input->coordinates.get(), "joint_position", unused);
    num_coordinates = input->num_coordinates;
  } else if (input == nullptr && !header.skeleton.joint_dof.empty() && header.num_coordinates() > 0 &&
             H5Lexists(source_frames.get(), "joint_position", H5P_DEFAULT) > 0) {
    // a merge (frames from the parts, not from a reader): the coordinates are written with the frames too
    const Handle copied = h5::check_handle(H5Dopen2(source_frames.get(), "joint_position", H5P_DEFAULT), ErrorKind::bad_data,
                                           input_path + ":/frames/joint_position", "cannot open");
    Handle unused;
    coordinates = recreate(copied.get(), "joint_position", unused);
    num_coordinates = header.num_coordinates();
  }
  // anything else the input keeps beside the frames (its own per-frame data) is copied unchanged
  for (const std::string& name : h5::link_names(source_frames.get(), where("/frames")))
    if (name != "local_rotation" && name != "root_translation" && !(name == "joint_position" && num_coordinates > 0))
      h5::copy_link(source_frames.get(), group.get(), name, where("/frames/" + name));
}

void Hdf5Writer::Impl::create_stat_columns() {
  const Handle stats = create_group(file.get(), "stats", "/stats");
  const Handle group = create_group(stats.get(), "frames", "/stats/frames");
  const hsize_t frames = static_cast<hsize_t>(header.num_frames);
  const hsize_t chunk = static_cast<hsize_t>(layout.chunk_frames);
  const hsize_t max_dims = H5S_UNLIMITED;
  const Handle space = h5::check_handle(H5Screate_simple(1, &frames, &max_dims), kWrite, path, "cannot create a dataspace");
  const Handle plist = frame_dcpl(1, &chunk);
  for (int c = 0; c < kStatColumns; ++c) {
    const hid_t type = c == kSteps ? H5T_STD_I32LE : c == kStatus ? H5T_STD_U8LE : H5T_IEEE_F32LE;
    const std::string object = std::string("/stats/frames/") + kStatNames[c];
    stat_columns[c] = h5::check_handle(
        H5Dcreate2(group.get(), kStatNames[c], type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT), kWrite,
        where(object), "cannot create the dataset");
  }
  std::vector<std::string> names;
  for (int s = 0; s < engine::kFrameStatusCount; ++s) names.emplace_back(engine::status_name(static_cast<engine::FrameStatus>(s)));
  h5::write_string_array_attribute(stat_columns[kStatus].get(), "names", names, kWrite, where("/stats/frames/status"));
  const char* units[] = {"m^2", "m^2", "m^2", "m^2", "m^2", "m^2", "m", "m", "rad"};
  for (int c = 0; c <= kRotationChange; ++c)
    h5::write_string_attribute(stat_columns[c].get(), "units", units[c], kWrite, where(std::string("/stats/frames/") + kStatNames[c]));
}

void Hdf5Writer::Impl::write_rows(hid_t dataset, hid_t memory_type, std::int64_t begin, std::int64_t count,
                                  hsize_t row_a, hsize_t row_b, int rank, const void* data, const std::string& object) {
  const hsize_t start[3] = {static_cast<hsize_t>(begin), 0, 0};
  const hsize_t extent[3] = {static_cast<hsize_t>(count), row_a, row_b};
  const Handle file_space = h5::check_handle(H5Dget_space(dataset), kWrite, where(object), "cannot read the dataspace");
  h5::check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, extent, nullptr), kWrite,
            where(object), "cannot select frames");
  const Handle memory_space = h5::check_handle(H5Screate_simple(rank, extent, nullptr), kWrite, where(object),
                                               "cannot create a dataspace");
  h5::check(H5Dwrite(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, data), kWrite,
            where(object),
            ("cannot write frames [" + std::to_string(begin) + ", " + std::to_string(begin + count) + ")").c_str());
}

// Frames into a /frames dataset. A float32 dataset takes the run's values (for any byte order, a lossless
// conversion). A float64 one (stored valid) is reread from the input: each quaternion or root position
// whose float32 value is the float32 rounding of the input's, bit for bit (a run leaves it as it was),
// is written from the input's own float64 value; a changed one gets the run's value, widened exactly.
void Hdf5Writer::Impl::write_frame_rows(hid_t dataset, hid_t stored, std::int64_t begin, std::int64_t count,
                                        hsize_t row_a, hsize_t row_b, int rank, const float* data,
                                        const std::string& object) {
  if (stored < 0) {
    write_rows(dataset, H5T_NATIVE_FLOAT, begin, count, row_a, row_b, rank, data, object);
    return;
  }
  const std::size_t group = rank == 3 ? static_cast<std::size_t>(row_b) : static_cast<std::size_t>(row_a);
  const std::size_t values = static_cast<std::size_t>(count) * static_cast<std::size_t>(row_a * row_b);
  wide_buffer.resize(values);
  read_frame_rows(stored, H5T_NATIVE_DOUBLE, begin, count, row_a, row_b, rank, wide_buffer.data(), ErrorKind::bad_data,
                  input_path + ":" + object);
  for (std::size_t i = 0; i < values; i += group) {
    bool unchanged = true;
    for (std::size_t c = 0; c < group; ++c) {
      const float narrowed = static_cast<float>(wide_buffer[i + c]);  // as the reader narrowed it
      unchanged = unchanged && std::memcmp(&narrowed, &data[i + c], sizeof(float)) == 0;
    }
    if (!unchanged)
      for (std::size_t c = 0; c < group; ++c) wide_buffer[i + c] = static_cast<double>(data[i + c]);
  }
  write_rows(dataset, H5T_NATIVE_DOUBLE, begin, count, row_a, row_b, rank, wide_buffer.data(), object);
}

// /stats/clips, /stats/pairs and /masks from the run's summary
void Hdf5Writer::Impl::write_statistics(const engine::RunSummary& summary) {
  const std::size_t clips = header.clips.size();
  DECLASH_ASSERT(summary.clips.size() == clips);
  const Handle stats = h5::check_handle(H5Gopen2(file.get(), "stats", H5P_DEFAULT), kWrite, where("/stats"), "cannot open");
  {
    const Handle group = create_group(stats.get(), "clips", "/stats/clips");
    std::vector<std::int64_t> ints(clips);
    auto write_ints = [&](const char* name, auto field) {
      for (std::size_t k = 0; k < clips; ++k) ints[k] = field(summary.clips[k]);
      write_array(group.get(), name, H5T_STD_I64LE, H5T_NATIVE_INT64, {clips}, ints.data(),
                  std::string("/stats/clips/") + name);
    };
    write_ints("frames", [](const engine::ClipSummary& c) { return c.frames; });
    write_ints("colliding_before", [](const engine::ClipSummary& c) { return c.colliding_before; });
    write_ints("colliding_after", [](const engine::ClipSummary& c) { return c.colliding_after; });
    for (int s = 0; s < engine::kFrameStatusCount; ++s)
      write_ints(engine::status_name(static_cast<engine::FrameStatus>(s)),
                 [s](const engine::ClipSummary& c) { return c.status_count[static_cast<std::size_t>(s)]; });
    std::vector<double> doubles(clips);
    for (std::size_t k = 0; k < clips; ++k) doubles[k] = summary.clips[k].energy_before;
    write_array(group.get(), "energy_before", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {clips}, doubles.data(),
                "/stats/clips/energy_before");
    for (std::size_t k = 0; k < clips; ++k) doubles[k] = summary.clips[k].energy_after;
    write_array(group.get(), "energy_after", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {clips}, doubles.data(),
                "/stats/clips/energy_after");
    std::vector<float> floats(clips);
    for (std::size_t k = 0; k < clips; ++k) floats[k] = summary.clips[k].max_penetration_before;
    write_array(group.get(), "max_penetration_before", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {clips}, floats.data(),
                "/stats/clips/max_penetration_before");
    for (std::size_t k = 0; k < clips; ++k) floats[k] = summary.clips[k].max_penetration_after;
    write_array(group.get(), "max_penetration_after", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {clips}, floats.data(),
                "/stats/clips/max_penetration_after");
  }
  {
    const std::size_t pairs = summary.pairs.size();
    const Handle group = create_group(stats.get(), "pairs", "/stats/pairs");
    std::vector<std::string> names(pairs), kinds(pairs);
    std::vector<std::int32_t> a(pairs), b(pairs);
    std::vector<std::int64_t> before(pairs), after(pairs);
    for (std::size_t p = 0; p < pairs; ++p) {
      const engine::PairSummary& pair = summary.pairs[p];
      names[p] = pair.name;
      kinds[p] = pair.capsule ? "capsule" : "sphere";
      a[p] = pair.a;
      b[p] = pair.b;
      before[p] = pair.frames_before;
      after[p] = pair.frames_after;
    }
    h5::write_string_dataset(group.get(), "name", names, dcpl.get(), kWrite, where("/stats/pairs/name"));
    h5::write_string_dataset(group.get(), "kind", kinds, dcpl.get(), kWrite, where("/stats/pairs/kind"));
    write_array(group.get(), "a", H5T_STD_I32LE, H5T_NATIVE_INT32, {pairs}, a.data(), "/stats/pairs/a");
    write_array(group.get(), "b", H5T_STD_I32LE, H5T_NATIVE_INT32, {pairs}, b.data(), "/stats/pairs/b");
    write_array(group.get(), "frames_before", H5T_STD_I64LE, H5T_NATIVE_INT64, {pairs}, before.data(),
                "/stats/pairs/frames_before");
    write_array(group.get(), "frames_after", H5T_STD_I64LE, H5T_NATIVE_INT64, {pairs}, after.data(),
                "/stats/pairs/frames_after");
    h5::write_string_dataset(group.get(), "rest_excluded", summary.rest_excluded_pairs, dcpl.get(), kWrite,
                             where("/stats/pairs/rest_excluded"));
    write_scalar(group.get(), "broadphase_tested", H5T_STD_I64LE, H5T_NATIVE_INT64, &summary.broadphase.tested,
                 where("/stats/pairs"));
    write_scalar(group.get(), "broadphase_culled", H5T_STD_I64LE, H5T_NATIVE_INT64, &summary.broadphase.culled,
                 where("/stats/pairs"));
  }
  {
    // disjoint lists: unresolved if any frame is reduced, unchanged or invalid; else clean if nothing collided
    std::vector<std::string> clean, repaired, unresolved;
    for (std::size_t k = 0; k < clips; ++k) {
      const auto& count = summary.clips[k].status_count;
      const auto n = [&](engine::FrameStatus s) { return count[static_cast<std::size_t>(s)]; };
      const bool stuck = n(engine::FrameStatus::reduced) + n(engine::FrameStatus::unchanged) +
                             n(engine::FrameStatus::invalid) > 0;
      const std::string& name = header.clips[k].name;
      if (stuck) unresolved.push_back(name);
      else if (summary.clips[k].colliding_before == 0) clean.push_back(name);
      else repaired.push_back(name);
    }
    const Handle group = create_group(file.get(), "masks", "/masks");
    h5::write_string_dataset(group.get(), "clean", clean, dcpl.get(), kWrite, where("/masks/clean"));
    h5::write_string_dataset(group.get(), "repaired", repaired, dcpl.get(), kWrite, where("/masks/repaired"));
    h5::write_string_dataset(group.get(), "unresolved", unresolved, dcpl.get(), kWrite, where("/masks/unresolved"));
  }
}

// /provenance attributes; summary is null in frames mode (command and engine version only)
void Hdf5Writer::Impl::write_provenance(const engine::RunSummary* summary) {
  const Handle group = create_group(file.get(), "provenance", "/provenance");
  const hid_t g = group.get();
  const std::string context = where("/provenance");
  h5::write_string_attribute(g, "engine_version", DECLASH_VERSION, kWrite, context);
  h5::write_string_attribute(g, "command", options.command, kWrite, context);
  if (summary == nullptr) return;
  h5::write_string_attribute(g, "engine_commit", DECLASH_GIT_COMMIT, kWrite, context);
  const engine::Params& p = summary->params;
  h5::write_string_attribute(g, "method", engine::method_name(p.method), kWrite, context);
  const std::uint8_t repaired = summary->repaired ? 1 : 0;
  write_scalar(g, "repaired", H5T_STD_U8LE, H5T_NATIVE_UINT8, &repaired, context);
  // every engine::Params field, by its name, in its own type
  engine::for_each_recorded_param(p, [&](const char* name, const auto& value) {
    using Field = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<Field, float>) {
      write_scalar(g, name, H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, &value, context);
    } else if constexpr (std::is_same_v<Field, int>) {
      const std::int32_t v = value;
      write_scalar(g, name, H5T_STD_I32LE, H5T_NATIVE_INT32, &v, context);
    } else {
      static_assert(std::is_same_v<Field, bool>);
      const std::uint8_t v = value ? 1 : 0;
      write_scalar(g, name, H5T_STD_U8LE, H5T_NATIVE_UINT8, &v, context);
    }
  });
  const std::string input_file = options.input_name.empty() ? input_path : options.input_name;
  h5::write_string_attribute(g, "input_file", std::filesystem::path(input_file).filename().string(), kWrite, context);
  h5::write_string_attribute(g, "input_checksum", hex16(summary->input_checksum), kWrite, context);
  h5::write_string_attribute(g, "created", created_time(), kWrite, context);
  for (const auto& [name, text] : options.provenance_text) h5::write_string_attribute(g, name.c_str(), text, kWrite, context);
}

void Hdf5Writer::Impl::close_all() {
  if (precompresses()) forget_precompressed(owner());
  for (Handle& column : stat_columns) column.reset();
  reread_file.reset();
  rotation.reset();
  translation.reset();
  coordinates.reset();
  stored_rotation.reset();
  stored_translation.reset();
  dcpl.reset();
  gcpl.reset();
  file.reset();
}

Hdf5Writer::Hdf5Writer(const std::string& path, const engine::MotionHeader& header, const WriteOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  impl.path = path;
  impl.options = options;
  impl.header = header;
  impl.quat_order = options.quat_order;
  impl.layout = options.layout;
  DECLASH_ASSERT(impl.layout.chunk_frames > 0 && impl.layout.gzip_level <= 9);
  try {
    impl.create_file();
    impl.write_new_layout();
    if (options.write_extra) options.write_extra(impl.file.get(), impl.gcpl.get(), impl.dcpl.get(), path);
    if (impl.writes_stats()) impl.create_stat_columns();
    impl.plan_precompression();
  } catch (...) {
    impl.abandon();  // the destructor does not run for a constructor that throws
    throw;
  }
}

Hdf5Writer::Hdf5Writer(const std::string& path, const Hdf5Reader& input, const WriteOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  impl.path = path;
  impl.options = options;
  impl.input = &input.impl();
  impl.header = input.header();
  impl.quat_order = input.quat_order();
  impl.layout = input.layout();
  impl.input_path = input.path();
  try {
    impl.create_file();
    {
      const ParsingInput parsing(impl.input_path, false);  // copying parses the input's objects
      impl.write_derived_layout();
    }
    impl.input = nullptr;
    if (impl.writes_stats()) impl.create_stat_columns();
    impl.plan_precompression();
    impl.next_frame = options.frame_begin;
  } catch (const Error& e) {
    impl.abandon();
    // a copy that fails without a failed write comes from a corrupt input, not from the output
    const std::string message = e.what();
    if (e.kind() == ErrorKind::write_failed && message.find("write failed") == std::string::npos &&
        message.find("too large") == std::string::npos)
      throw Error(ErrorKind::bad_data, impl.input_path + ": cannot copy its objects (corrupt file?): " + message);
    throw;
  } catch (...) {
    impl.abandon();
    throw;
  }
}

Hdf5Writer::Hdf5Writer(const std::string& path, const std::string& copy_from, const engine::MotionHeader& header,
                       const FrameLayout& layout, QuatOrder quat_order, const WriteOptions& options)
    : impl_(std::make_unique<Impl>()) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  DECLASH_ASSERT(options.mode != WriteMode::frames);
  impl.path = path;
  impl.options = options;
  impl.header = header;
  impl.layout = layout;
  impl.quat_order = quat_order;
  impl.input_path = copy_from;
  try {
    const Handle source = h5::check_handle(H5Fopen(copy_from.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT),
                                           ErrorKind::missing_input, copy_from, "cannot open");
    impl.create_file();
    impl.copy_source = source.get();
    impl.write_derived_layout();
    impl.copy_source = -1;
    impl.reread_file.reset();
    impl.create_stat_columns();
    impl.plan_precompression();
    impl.next_frame = options.frame_begin;
  } catch (...) {
    impl.abandon();
    throw;
  }
}

Hdf5Writer::~Hdf5Writer() {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  if (impl.precompresses()) forget_precompressed(impl.owner());  // chunks no write claimed, if any
  if (impl.finished) return;
  impl.abandon();
}

// a failed run: drop the half-written temporary so nothing partial survives
void Hdf5Writer::Impl::abandon() {
  close_all();
  (void)h5::error_stack();
  if (!temp_path.empty()) std::remove(temp_path.c_str());
  unregister_temporary_output();
}

// On a worker: the block's whole chunks of /frames/local_rotation and /frames/root_translation, as
// write() will hand them to libhdf5, deflated ahead for libhdf5's deflate filter to find.
void Hdf5Writer::prepare(const engine::FrameBlock& block) const {
  const Impl& impl = *impl_;
  const std::int64_t begin = block.begin, count = block.count, frames = impl.header.num_frames;
  const auto joints = static_cast<std::size_t>(impl.header.num_joints());
  auto at = [&](std::int64_t first) { return static_cast<std::size_t>(first - begin); };
  precompress_whole_chunks(impl.rotation_plan, impl.owner(), begin, count, frames, joints * 4 * sizeof(float),
                           [&](std::int64_t first, std::int64_t n, unsigned char* out) {
                             const float* q = block.local_rotation.data() + at(first) * joints * 4;
                             const std::size_t quats = static_cast<std::size_t>(n) * joints;
                             if (impl.quat_order == QuatOrder::xyzw) wxyz_to_xyzw(q, quats, reinterpret_cast<float*>(out));
                             else std::memcpy(out, q, quats * 4 * sizeof(float));
                           });
  precompress_whole_chunks(impl.translation_plan, impl.owner(), begin, count, frames, 3 * sizeof(float),
                           [&](std::int64_t first, std::int64_t n, unsigned char* out) {
                             std::memcpy(out, block.root_translation.data() + at(first) * 3,
                                         static_cast<std::size_t>(n) * 3 * sizeof(float));
                           });
}

void Hdf5Writer::write(const engine::FrameBlock& block, std::span<const engine::FrameStats> stats) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  DECLASH_ASSERT(!impl.finished && block.begin == impl.next_frame);
  DECLASH_ASSERT(block.count >= 0 && block.begin <= impl.header.num_frames - block.count);
  const std::int64_t count = block.count;
  const int joints = impl.header.num_joints();
  if (count == 0) return;

  if (impl.writes_frames()) {
    const std::size_t quats = static_cast<std::size_t>(count) * static_cast<std::size_t>(joints);
    DECLASH_ASSERT(block.local_rotation.size() >= 4 * quats && block.root_translation.size() >= 3 * static_cast<std::size_t>(count));
    const float* rotation = block.local_rotation.data();
    // the engine's (w, x, y, z) back to the file's order
    if (impl.quat_order == QuatOrder::xyzw) {
      impl.rotation_buffer.resize(4 * quats);
      wxyz_to_xyzw(rotation, quats, impl.rotation_buffer.data());
      rotation = impl.rotation_buffer.data();
    }
    impl.write_frame_rows(impl.rotation.get(), impl.stored_rotation.get(), block.begin, count,
                          static_cast<hsize_t>(joints), 4, 3, rotation, "/frames/local_rotation");
    impl.write_frame_rows(impl.translation.get(), impl.stored_translation.get(), block.begin, count, 3, 1, 2,
                          block.root_translation.data(), "/frames/root_translation");
    if (impl.num_coordinates > 0) {
      const auto width = static_cast<std::size_t>(impl.num_coordinates);
      const double* values = block.joint_position.data();
      if (block.joint_position.size() != width * static_cast<std::size_t>(count)) {
        // a source without coordinates (frames made from rotations alone): derive them from the rotations
        const std::vector<int> offsets = engine::coordinate_offsets(impl.header.skeleton.joint_dof);
        impl.coordinate_buffer.assign(width * static_cast<std::size_t>(count), 0.0);
        for (std::size_t f = 0; f < static_cast<std::size_t>(count); ++f)
          engine::refresh_coordinates(impl.header.skeleton.joint_dof, offsets,
                                      block.local_rotation.data() + f * static_cast<std::size_t>(joints) * 4,
                                      impl.coordinate_buffer.data() + f * width);
        values = impl.coordinate_buffer.data();
      }
      impl.write_rows(impl.coordinates.get(), H5T_NATIVE_DOUBLE, block.begin, count, width, 1, 2, values,
                      "/frames/joint_position");
    }
  }

  if (impl.writes_stats()) {
    DECLASH_ASSERT(static_cast<std::int64_t>(stats.size()) == count);
    const auto n = static_cast<std::size_t>(count);
    impl.float_column.resize(n);
    for (int c = 0; c < kStatColumns; ++c) {
      const std::string object = std::string("/stats/frames/") + kStatNames[c];
      const void* data = impl.float_column.data();
      hid_t memory_type = H5T_NATIVE_FLOAT;
      if (c == kSteps) {
        impl.int_column.resize(n);
        for (std::size_t f = 0; f < n; ++f) impl.int_column[f] = stats[f].steps;
        data = impl.int_column.data();
        memory_type = H5T_NATIVE_INT32;
      } else if (c == kStatus) {
        impl.byte_column.resize(n);
        for (std::size_t f = 0; f < n; ++f) impl.byte_column[f] = static_cast<std::uint8_t>(stats[f].status);
        data = impl.byte_column.data();
        memory_type = H5T_NATIVE_UINT8;
      } else {
        for (std::size_t f = 0; f < n; ++f) impl.float_column[f] = stat_value(stats[f], c);
      }
      impl.write_rows(impl.stat_columns[c].get(), memory_type, block.begin, count, 1, 1, 1, data, object);
    }
  }
  impl.next_frame += count;
}

std::int64_t Hdf5Writer::file_id() const { return impl_->file.get(); }

bool Hdf5Writer::rereads_unchanged_frames() const {
  return impl_->stored_rotation.valid() || impl_->stored_translation.valid();
}

void Hdf5Writer::reread_unchanged_frames_from(const std::string& source) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  if (!rereads_unchanged_frames() || source == impl.input_path) return;
  impl.input_path = source;
  impl.stored_rotation.reset();
  impl.stored_translation.reset();
  impl.reread_file = h5::check_handle(H5Fopen(source.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::missing_input,
                                      source, "cannot open");
  auto reopen = [&](Handle& stored, const char* name) {
    const std::string object = std::string("/frames/") + name;
    const Handle dataset = h5::check_handle(H5Dopen2(impl.reread_file.get(), object.c_str(), H5P_DEFAULT),
                                            ErrorKind::bad_data, impl.input_path + ":" + object, "cannot open");
    const Handle type = h5::check_handle(H5Dget_type(dataset.get()), ErrorKind::bad_data, impl.input_path + ":" + object,
                                         "cannot read the type");
    if (H5Tget_size(type.get()) > sizeof(float)) stored = h5::check_handle(H5Dopen2(impl.reread_file.get(), object.c_str(), H5P_DEFAULT),
                                                        ErrorKind::bad_data, impl.input_path + ":" + object, "cannot open");
  };
  reopen(impl.stored_rotation, "local_rotation");
  reopen(impl.stored_translation, "root_translation");
}

void Hdf5Writer::finish(const engine::RunSummary& summary) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  DECLASH_ASSERT(!impl.finished &&
                 impl.next_frame == (impl.options.frame_end < 0 ? impl.header.num_frames : impl.options.frame_end));
  impl.stored_rotation.reset();  // every frame is written: the input is no longer read
  impl.stored_translation.reset();
  impl.reread_file.reset();
  if (impl.writes_stats()) {
    impl.write_statistics(summary);
    impl.write_provenance(&summary);
  } else {
    impl.write_provenance(nullptr);
  }

  // close everything; the file's final flush is where a full disk or a size limit shows up
  for (Handle& column : impl.stat_columns) column.reset();
  impl.rotation.reset();
  impl.translation.reset();
  impl.coordinates.reset();
  impl.dcpl.reset();
  impl.gcpl.reset();
  if (!impl.file.close()) h5::fail(kWrite, impl.path, "cannot flush and close " + impl.temp_path);
  try {
    commit_temporary(impl.temp_path, impl.target_path, impl.path);
  } catch (...) {
    unregister_temporary_output();
    impl.finished = true;  // the temporary is gone: nothing left for the destructor to abandon
    throw;
  }
  unregister_temporary_output();
  impl.finished = true;
}

}  // namespace declash::io
