#include "io/hdf5_reader.hpp"

#include "io/input_guard.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>

#include "engine/assert.hpp"
#include "engine/pipeline/input_checksum.hpp"
#include "io/hdf5_reader_impl.hpp"
#include "io/hdf5_strings.hpp"

namespace declash::io {

namespace {

using h5::Handle;

enum class ValueClass { integer, floating, string };

// one expected dimension: a known size, or any size up to a cap, named by its symbol (N, J, K)
struct Dim {
  std::int64_t size;  // -1: any
  const char* symbol;
  std::int64_t max = std::numeric_limits<std::int64_t>::max();  // for size -1
  const char* what = nullptr;                                    // "joints", "clips": for the message
};

// a * b, or UINT64_MAX when it overflows
std::uint64_t saturating_product(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::numeric_limits<std::uint64_t>::max();
  return a * b;
}

// The most bytes of elements a dataset can hold in a file of file_bytes: the file itself when stored
// as is; kMaxDeflateRatio times it when only deflated (shuffle and fletcher32 do not shrink); no bound
// (UINT64_MAX) for other filters, which can shrink constant data to almost nothing.
std::uint64_t storable_bytes(hid_t dataset, std::uint64_t file_bytes) {
  const Handle dcpl(H5Dget_create_plist(dataset));
  if (!dcpl.valid()) return std::numeric_limits<std::uint64_t>::max();
  const int filters = H5Pget_nfilters(dcpl.get());
  std::uint64_t ratio = 1;
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0, config = 0, values[8] = {0};
    std::size_t value_count = 8;
    const H5Z_filter_t id =
        H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &value_count, values, 0, nullptr, &config);
    if (id == H5Z_FILTER_DEFLATE) ratio = kMaxDeflateRatio;
    else if (id != H5Z_FILTER_SHUFFLE && id != H5Z_FILTER_FLETCHER32) return std::numeric_limits<std::uint64_t>::max();
  }
  return saturating_product(file_bytes, ratio);
}

std::string shape_text(const std::vector<std::int64_t>& dims) {
  std::string text = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i > 0) text += ',';
    text += std::to_string(dims[i]);
  }
  return text + "]";
}

std::string shape_text(const std::vector<Dim>& dims) {
  std::string text = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i > 0) text += ',';
    text += dims[i].size >= 0 ? std::to_string(dims[i].size) : std::string(dims[i].symbol);
  }
  return text + "]";
}

const char* expected_text(ValueClass value_class) {
  switch (value_class) {
    case ValueClass::integer: return "integers";
    case ValueClass::floating: return "float32 or float64";
    case ValueClass::string: return "strings";
  }
  return "?";
}

// "int32", "uint8", "float64", "string", "compound", ... for messages
std::string type_text(hid_t type) {
  const std::size_t bits = 8 * H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
      return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
    case H5T_FLOAT: return "float" + std::to_string(bits);
    case H5T_STRING: return "string";
    case H5T_COMPOUND: return "compound";
    case H5T_ENUM: return "enum";
    case H5T_ARRAY: return "array";
    case H5T_VLEN: return "vlen";
    case H5T_OPAQUE: return "opaque";
    case H5T_REFERENCE: return "reference";
    case H5T_BITFIELD: return "bitfield";
    default: return "unknown";
  }
}

bool type_matches(hid_t type, ValueClass value_class) {
  const H5T_class_t c = H5Tget_class(type);
  switch (value_class) {
    case ValueClass::integer: return c == H5T_INTEGER;
    case ValueClass::floating: return c == H5T_FLOAT && (H5Tget_size(type) == 4 || H5Tget_size(type) == 8);
    case ValueClass::string: return c == H5T_STRING;
  }
  return false;
}

// The reader's validation steps, each naming the file and the object in its messages.
class Validator {
 public:
  Validator(const std::string& path, hid_t file, std::uint64_t file_bytes)
      : path_(path), file_(file), file_bytes_(file_bytes) {}

  std::string where(const std::string& object) const { return path_ + ":" + object; }
  [[noreturn]] void reject(const std::string& object, const std::string& what) const {
    throw Error(ErrorKind::bad_data, where(object) + ": " + what);
  }

  bool exists(const std::string& object) const {
    // check each level: H5Lexists fails (rather than returning false) below a missing group
    std::size_t slash = 0;
    while ((slash = object.find('/', slash + 1)) != std::string::npos) {
      if (H5Lexists(file_, object.substr(0, slash).c_str(), H5P_DEFAULT) <= 0) return false;
    }
    return H5Lexists(file_, object.c_str(), H5P_DEFAULT) > 0;
  }

  // Opens a dataset and checks its element class and shape; returns its dimensions.
  Handle open(const std::string& name, ValueClass value_class, const std::vector<Dim>& expected,
              std::vector<std::int64_t>& dims, hid_t dapl = H5P_DEFAULT) const {
    if (!exists(name))
      reject(name, std::string("missing (expected ") + expected_text(value_class) + " " + shape_text(expected) + ")");
    Handle object = h5::check_handle(H5Oopen(file_, name.c_str(), H5P_DEFAULT), ErrorKind::bad_data, where(name),
                                     "cannot open");
    if (H5Iget_type(object.get()) != H5I_DATASET) reject(name, "expected a dataset, found a group or named type");
    object.reset();
    Handle dataset = h5::check_handle(H5Dopen2(file_, name.c_str(), dapl), ErrorKind::bad_data, where(name),
                                      "cannot open the dataset");
    const Handle type = h5::check_handle(H5Dget_type(dataset.get()), ErrorKind::bad_data, where(name),
                                         "cannot read the datatype");
    const Handle space = h5::check_handle(H5Dget_space(dataset.get()), ErrorKind::bad_data, where(name),
                                          "cannot read the dataspace");
    const int rank = h5::check(H5Sget_simple_extent_ndims(space.get()), ErrorKind::bad_data, where(name),
                               "cannot read the rank");
    std::vector<hsize_t> raw(static_cast<std::size_t>(rank));
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), raw.data(), nullptr);
    dims.assign(raw.begin(), raw.end());

    bool ok = type_matches(type.get(), value_class) && dims.size() == expected.size();
    for (std::size_t i = 0; ok && i < dims.size(); ++i) ok = expected[i].size < 0 || expected[i].size == dims[i];
    if (!ok)
      reject(name, std::string("expected ") + expected_text(value_class) + " " + shape_text(expected) + ", got " +
                       type_text(type.get()) + " " + shape_text(dims));
    refuse_hostile_extent(name, dataset.get(), type.get(), expected, dims);
    return dataset;
  }

  // A claimed extent is checked against the caps and against what the file can hold before anything
  // is allocated for it (a header claiming 10^12 clips in a 100 kB file is bad data, not bad_alloc).
  void refuse_hostile_extent(const std::string& name, hid_t dataset, hid_t type, const std::vector<Dim>& expected,
                             const std::vector<std::int64_t>& dims) const {
    for (std::size_t i = 0; i < dims.size(); ++i)
      if (expected[i].size < 0 && dims[i] > expected[i].max)
        reject(name, "claims " + std::to_string(dims[i]) + " " + expected[i].what + " (" + expected[i].symbol +
                         "), more than the " + std::to_string(expected[i].max) + " declash accepts");
    // a variable-length string is stored as a 16-byte heap reference, its bytes elsewhere in the file
    const std::uint64_t element_bytes = H5Tis_variable_str(type) > 0 ? 16 : H5Tget_size(type);
    std::uint64_t bytes = element_bytes;
    for (const std::int64_t d : dims) bytes = saturating_product(bytes, static_cast<std::uint64_t>(d));
    const std::uint64_t storable = storable_bytes(dataset, file_bytes_);
    if (bytes > storable)
      reject(name, "claims " + shape_text(dims) + " elements of " + std::to_string(element_bytes) + " bytes (" +
                       (bytes == std::numeric_limits<std::uint64_t>::max() ? std::string("over 2^64")
                                                                           : std::to_string(bytes)) +
                       " bytes), more than the file (" + std::to_string(file_bytes_) + " bytes) can hold");
  }

  std::vector<std::int64_t> integers(const std::string& name, const std::vector<Dim>& expected,
                                     std::vector<std::int64_t>& dims) const {
    const Handle dataset = open(name, ValueClass::integer, expected, dims);
    std::vector<std::int64_t> values(element_count(dims));
    h5::check(H5Dread(dataset.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
              ErrorKind::bad_data, where(name), "cannot read");
    return values;
  }

  std::vector<float> floats(const std::string& name, const std::vector<Dim>& expected,
                            std::vector<std::int64_t>& dims) const {
    const Handle dataset = open(name, ValueClass::floating, expected, dims);
    std::vector<float> values(element_count(dims));
    h5::check(H5Dread(dataset.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
              ErrorKind::bad_data, where(name), "cannot read");
    return values;
  }

  // Adds the dataset's elements as the file stores them (its own type, in this machine's byte order) to
  // h: the input checksum covers the file's bytes, not the float32 values the engine gets. Called after
  // integers() or floats() validated the dataset.
  void add_stored(const std::string& name, engine::StreamHash& h) const {
    const Handle dataset = h5::check_handle(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), ErrorKind::bad_data,
                                            where(name), "cannot open the dataset");
    const Handle type = h5::check_handle(H5Dget_type(dataset.get()), ErrorKind::bad_data, where(name),
                                         "cannot read the datatype");
    const Handle native = h5::check_handle(H5Tget_native_type(type.get(), H5T_DIR_ASCEND), ErrorKind::bad_data,
                                           where(name), "cannot map the datatype");
    const Handle space = h5::check_handle(H5Dget_space(dataset.get()), ErrorKind::bad_data, where(name),
                                          "cannot read the dataspace");
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    if (count < 0) reject(name, "cannot read the dataspace");
    std::vector<unsigned char> bytes(static_cast<std::size_t>(count) * H5Tget_size(native.get()));
    h5::check(H5Dread(dataset.get(), native.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()), ErrorKind::bad_data,
              where(name), "cannot read");
    h.add_bytes(bytes.data(), bytes.size());
  }

  std::vector<std::string> strings(const std::string& name, const std::vector<Dim>& expected,
                                   std::vector<std::int64_t>& dims) const {
    const Handle dataset = open(name, ValueClass::string, expected, dims);
    return h5::read_string_dataset(dataset.get(), ErrorKind::bad_data, where(name));
  }

  // A scalar (or one-element) attribute of the root group.
  Handle root_attribute(const char* name, ValueClass value_class, const std::string& requirement) const {
    const std::string object = std::string("/ attribute ") + name;
    if (H5Aexists(file_, name) <= 0) reject(object, "missing (required: " + requirement + ")");
    Handle attribute = h5::check_handle(H5Aopen(file_, name, H5P_DEFAULT), ErrorKind::bad_data, where(object),
                                        "cannot open");
    const Handle type = h5::check_handle(H5Aget_type(attribute.get()), ErrorKind::bad_data, where(object),
                                         "cannot read the datatype");
    const Handle space = h5::check_handle(H5Aget_space(attribute.get()), ErrorKind::bad_data, where(object),
                                          "cannot read the dataspace");
    if (!type_matches(type.get(), value_class) || H5Sget_simple_extent_npoints(space.get()) != 1)
      reject(object, std::string("expected one of ") + expected_text(value_class) + " (" + requirement + "), got " +
                         type_text(type.get()) + " with " +
                         std::to_string(H5Sget_simple_extent_npoints(space.get())) + " elements");
    return attribute;
  }

  std::string root_string(const char* name, const std::string& requirement) const {
    const Handle attribute = root_attribute(name, ValueClass::string, requirement);
    return h5::read_string_attribute(attribute.get(), ErrorKind::bad_data, where(std::string("/ attribute ") + name))
        .front();
  }

  std::int64_t root_integer(const char* name, const std::string& requirement) const {
    const Handle attribute = root_attribute(name, ValueClass::integer, requirement);
    std::int64_t value = 0;
    h5::check(H5Aread(attribute.get(), H5T_NATIVE_INT64, &value), ErrorKind::bad_data,
              where(std::string("/ attribute ") + name), "cannot read");
    return value;
  }

  static std::size_t element_count(const std::vector<std::int64_t>& dims) {
    return static_cast<std::size_t>(
        std::accumulate(dims.begin(), dims.end(), std::int64_t{1}, std::multiplies<std::int64_t>()));
  }

 private:
  const std::string& path_;
  hid_t file_;
  std::uint64_t file_bytes_;
};

// Lengths (offsets, radii) beyond kMaxLengthMeters: finite, but no body is that large; index / 3 names
// the joint (values_per_joint = 3) or index the joint itself (1).
void refuse_absurd_lengths(const Validator& v, const std::string& name, const std::vector<float>& values,
                           std::size_t values_per_joint, const std::vector<std::string>& joint_names,
                           const std::string& prefix = "") {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::fabs(values[i]) <= kMaxLengthMeters) continue;
    const std::size_t joint = i / values_per_joint % joint_names.size();
    char value[32];
    std::snprintf(value, sizeof value, "%g", static_cast<double>(values[i]));
    v.reject(name, prefix + "joint " + std::to_string(joint) + " (" + joint_names[joint] + "): " +
                       (values_per_joint == 3 ? "offset component " + std::to_string(i % 3) : std::string("radius")) +
                       " is " + value + " m, beyond the " + std::to_string(static_cast<int>(kMaxLengthMeters)) +
                       " m declash accepts");
  }
}

std::string clip_label(const std::vector<engine::ClipInfo>& clips, std::size_t k) {
  return "clip " + std::to_string(k) + " (" + clips[k].name + ")";
}

std::string range_text(const engine::ClipInfo& clip) {
  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string temporaries
  std::string text = "[";
  text += std::to_string(clip.start);
  text += ", ";
  text += std::to_string(clip.start + clip.length);
  return text + ")";
}

void read_root_attributes(const Validator& v, Hdf5Reader::Impl& impl) {
  const std::string format = v.root_string("format", "\"declash.motion\"");
  if (format != "declash.motion") v.reject("/ attribute format", "expected \"declash.motion\", got \"" + format + "\"");
  const std::int64_t version = v.root_integer("format_version", "1");
  if (version != 1) v.reject("/ attribute format_version", "expected 1, got " + std::to_string(version));
  const std::string order = v.root_string("quat_order", "\"xyzw\" or \"wxyz\"; the order is never guessed");
  const std::optional<QuatOrder> parsed = parse_quat_order(order);
  if (!parsed) v.reject("/ attribute quat_order", "expected \"xyzw\" or \"wxyz\", got \"" + order + "\"");
  impl.quat_order = *parsed;
}

// The skeleton's optional robot datasets (README, "Robots"): joint frames and degrees of freedom, bone
// names, collider flags and the explicit pair list. Absent ones leave the spec as a ball-jointed body.
void read_robot_skeleton(const Validator& v, engine::SkeletonSpec& spec, engine::StreamHash& stored) {
  const auto joints = static_cast<std::int64_t>(spec.joint_parent.size());
  std::vector<std::int64_t> dims;
  auto validate = [&](const std::string& name) {
    if (std::string problem = engine::validate_skeleton(spec); !problem.empty()) v.reject(name, problem);
  };
  // strings are hashed by their text (a variable-length string's stored element is a pointer)
  auto hash_text = [&](const std::vector<std::string>& values) {
    for (const std::string& text : values) stored.add_bytes(text.c_str(), text.size() + 1);
  };
  if (v.exists("/skeleton/dof_type")) {
    const std::vector<std::string> types = v.strings("/skeleton/dof_type", {{joints, "J"}}, dims);
    spec.joint_dof.resize(types.size());
    for (std::size_t j = 0; j < types.size(); ++j) {
      const std::optional<engine::DofType> type = engine::parse_dof_type(types[j]);
      if (!type)
        v.reject("/skeleton/dof_type", "joint " + std::to_string(j) + " (" + spec.joint_name[j] + "): unknown joint type \"" +
                                           types[j] + "\" (expected ball, hinge, slide, fixed or free)");
      spec.joint_dof[j].type = *type;
    }
    const std::vector<float> axis = v.floats("/skeleton/dof_axis", {{joints, "J"}, {3, "3"}}, dims);
    const std::vector<float> range = v.floats("/skeleton/dof_range", {{joints, "J"}, {2, "2"}}, dims);
    const std::vector<float> frame = v.floats("/skeleton/joint_frame", {{joints, "J"}, {4, "4"}}, dims);
    for (std::size_t j = 0; j < spec.joint_dof.size(); ++j) {
      engine::JointDof& d = spec.joint_dof[j];
      for (std::size_t c = 0; c < 3; ++c) d.axis[c] = axis[3 * j + c];
      d.lower = range[2 * j];
      d.upper = range[2 * j + 1];
      for (std::size_t c = 0; c < 4; ++c) d.frame[c] = frame[4 * j + c];
    }
    for (const char* name : {"/skeleton/dof_type", "/skeleton/dof_axis", "/skeleton/dof_range", "/skeleton/joint_frame"})
      validate(name);
    hash_text(types);
    for (const char* name : {"/skeleton/dof_axis", "/skeleton/dof_range", "/skeleton/joint_frame"}) v.add_stored(name, stored);
  }
  if (v.exists("/skeleton/bone_name")) {
    spec.bone_name = v.strings("/skeleton/bone_name", {{joints, "J"}}, dims);
    validate("/skeleton/bone_name");
    hash_text(spec.bone_name);
  }
  auto flags = [&](const char* name, std::vector<std::uint8_t>& out) {
    if (!v.exists(name)) return;
    const std::vector<std::int64_t> values = v.integers(name, {{joints, "J"}}, dims);
    out.resize(values.size());
    for (std::size_t j = 0; j < values.size(); ++j) {
      if (values[j] != 0 && values[j] != 1)
        v.reject(name, "joint " + std::to_string(j) + " (" + spec.joint_name[j] + "): expected 0 or 1, got " +
                           std::to_string(values[j]));
      out[j] = static_cast<std::uint8_t>(values[j]);
    }
    validate(name);
    v.add_stored(name, stored);
  };
  flags("/skeleton/sphere_collides", spec.joint_collides);
  flags("/skeleton/capsule_collides", spec.bone_collides);
  if (v.exists("/skeleton/collision_pair_a")) {
    const std::vector<std::string> a = v.strings("/skeleton/collision_pair_a", {{-1, "P", kMaxJoints * kMaxJoints, "pairs"}}, dims);
    const std::vector<std::string> b = v.strings("/skeleton/collision_pair_b", {{dims[0], "P"}}, dims);
    for (std::size_t k = 0; k < a.size(); ++k) spec.listed_pairs.push_back({a[k], b[k], "model"});
    hash_text(a);
    hash_text(b);
  }
}

// stored: the input checksum's hash of the skeleton datasets as stored (Validator::add_stored)
void read_skeleton(const Validator& v, engine::SkeletonSpec& spec, engine::StreamHash& stored) {
  std::vector<std::int64_t> dims;
  spec.joint_name = v.strings("/skeleton/node_names", {{-1, "J", kMaxJoints, "joints"}}, dims);
  const std::int64_t joints = dims[0];
  const std::vector<std::int64_t> parents = v.integers("/skeleton/parent_indices", {{joints, "J"}}, dims);
  spec.joint_parent.resize(parents.size());
  for (std::size_t j = 0; j < parents.size(); ++j) {
    if (parents[j] < -1 || parents[j] >= joints)
      v.reject("/skeleton/parent_indices",
               "joint " + std::to_string(j) + " (" + spec.joint_name[j] + "): parent " + std::to_string(parents[j]) +
                   " is not -1 or a joint index in [0, " + std::to_string(joints) + ")");
    spec.joint_parent[j] = static_cast<std::int32_t>(parents[j]);
  }
  v.add_stored("/skeleton/parent_indices", stored);

  // validate in stages so the message names the dataset at fault: topology, then offsets, then radii
  spec.joint_offset.assign(static_cast<std::size_t>(joints) * 3, 0.0f);
  if (std::string problem = engine::validate_skeleton(spec); !problem.empty())
    v.reject("/skeleton/parent_indices", problem);
  spec.joint_offset = v.floats("/skeleton/local_translation", {{joints, "J"}, {3, "3"}}, dims);
  if (std::string problem = engine::validate_skeleton(spec); !problem.empty())
    v.reject("/skeleton/local_translation", problem);
  refuse_absurd_lengths(v, "/skeleton/local_translation", spec.joint_offset, 3, spec.joint_name);
  v.add_stored("/skeleton/local_translation", stored);
  if (v.exists("/skeleton/sphere_radius")) {
    spec.joint_radius = v.floats("/skeleton/sphere_radius", {{joints, "J"}}, dims);
    if (std::string problem = engine::validate_skeleton(spec); !problem.empty())
      v.reject("/skeleton/sphere_radius", problem);
    refuse_absurd_lengths(v, "/skeleton/sphere_radius", spec.joint_radius, 1, spec.joint_name);
    v.add_stored("/skeleton/sphere_radius", stored);
  }
  if (v.exists("/skeleton/capsule_radius")) {
    spec.bone_radius = v.floats("/skeleton/capsule_radius", {{joints, "J"}}, dims);
    if (std::string problem = engine::validate_skeleton(spec); !problem.empty())
      v.reject("/skeleton/capsule_radius", problem);
    refuse_absurd_lengths(v, "/skeleton/capsule_radius", spec.bone_radius, 1, spec.joint_name);
  }
  read_robot_skeleton(v, spec, stored);
}

void read_clips(const Validator& v, engine::MotionHeader& header, engine::StreamHash& stored_skeleton) {
  std::vector<std::int64_t> dims;
  const std::vector<std::string> names = v.strings("/clips/name", {{-1, "K", kMaxClips, "clips"}}, dims);
  const std::int64_t clips = dims[0];
  const std::vector<std::int64_t> start = v.integers("/clips/start", {{clips, "K"}}, dims);
  const std::vector<std::int64_t> length = v.integers("/clips/length", {{clips, "K"}}, dims);
  const std::vector<float> fps = v.floats("/clips/fps", {{clips, "K"}}, dims);
  const std::int64_t joints = header.num_joints();
  if (v.exists("/clips/local_translation")) {
    header.clip_joint_offset = v.floats("/clips/local_translation", {{clips, "K"}, {joints, "J"}, {3, "3"}}, dims);
    for (std::size_t i = 0; i < header.clip_joint_offset.size(); ++i)
      if (!std::isfinite(header.clip_joint_offset[i]))
        v.reject("/clips/local_translation", "clip " + std::to_string(i / (3 * joints)) + " (" +
                                                 names[i / (3 * joints)] + "): joint " +
                                                 std::to_string(i / 3 % joints) + " offset is not finite");
    for (std::size_t k = 0; k < static_cast<std::size_t>(clips); ++k) {
      const auto per_clip = static_cast<std::ptrdiff_t>(3 * joints);
      const std::vector<float> clip(header.clip_joint_offset.begin() + static_cast<std::ptrdiff_t>(k) * per_clip,
                                    header.clip_joint_offset.begin() + static_cast<std::ptrdiff_t>(k + 1) * per_clip);
      refuse_absurd_lengths(v, "/clips/local_translation", clip, 3, header.skeleton.joint_name,
                            "clip " + std::to_string(k) + " (" + names[k] + "): ");
    }
    v.add_stored("/clips/local_translation", stored_skeleton);
  }

  header.clips.resize(static_cast<std::size_t>(clips));
  for (std::size_t k = 0; k < header.clips.size(); ++k) {
    header.clips[k] = {names[k], start[k], length[k], fps[k]};
    if (start[k] < 0) v.reject("/clips/start", clip_label(header.clips, k) + ": start " + std::to_string(start[k]) + " is negative");
    if (length[k] < 0)
      v.reject("/clips/length", clip_label(header.clips, k) + ": length " + std::to_string(length[k]) + " is negative");
    if (start[k] > header.num_frames - length[k])
      v.reject("/clips/length", clip_label(header.clips, k) + ": frames " + range_text(header.clips[k]) +
                                    " run past the end of /frames (N = " + std::to_string(header.num_frames) + ")");
    if (!std::isfinite(fps[k]) || fps[k] <= 0.0f)
      v.reject("/clips/fps", clip_label(header.clips, k) + ": fps must be finite and > 0, got " + std::to_string(fps[k]));
  }

  // overlaps: sort the non-empty clips by start, then each must begin at or after its predecessor's end
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < header.clips.size(); ++k)
    if (header.clips[k].length > 0) order.push_back(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return header.clips[a].start < header.clips[b].start; });
  for (std::size_t i = 1; i < order.size(); ++i) {
    const engine::ClipInfo& prev = header.clips[order[i - 1]];
    const engine::ClipInfo& cur = header.clips[order[i]];
    if (cur.start < prev.start + prev.length)
      v.reject("/clips/start", clip_label(header.clips, order[i]) + " " + range_text(cur) + " overlaps " +
                                   clip_label(header.clips, order[i - 1]) + " " + range_text(prev));
  }
}

// chunk length along N and the filters of /frames/local_rotation; refuses filters this HDF5 lacks
FrameLayout read_layout(const Validator& v, hid_t dataset, const std::string& name) {
  FrameLayout layout;
  const Handle dcpl = h5::check_handle(H5Dget_create_plist(dataset), ErrorKind::bad_data, v.where(name),
                                       "cannot read the creation properties");
  if (H5Pget_layout(dcpl.get()) == H5D_CHUNKED) {
    hsize_t chunk[8] = {0};
    if (H5Pget_chunk(dcpl.get(), 8, chunk) >= 1 && chunk[0] > 0) layout.chunk_frames = static_cast<std::int64_t>(chunk[0]);
  }
  const int filters = H5Pget_nfilters(dcpl.get());
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0;
    unsigned values[8] = {0};
    std::size_t value_count = 8;
    char filter_name[64] = {0};
    unsigned config = 0;
    const H5Z_filter_t id = H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &value_count, values,
                                           sizeof(filter_name), filter_name, &config);
    if (id == H5Z_FILTER_DEFLATE) layout.gzip_level = value_count > 0 ? static_cast<int>(values[0]) : 6;
    if (id == H5Z_FILTER_SHUFFLE) layout.shuffle = true;
    if (H5Zfilter_avail(id) <= 0)
      v.reject(name, "compressed with filter " + std::to_string(id) + " (" + filter_name +
                         "), which this HDF5 library cannot decode");
  }
  return layout;
}

// Reopens a frame dataset with a chunk cache sized for reading it front to back in shards. Unfiltered:
// no cache, so that libhdf5 reads chunks straight into our buffers (a cached copy costs a malloc, a
// memcpy and, the first time, page faults per chunk). Filtered: room for four chunks (at least 1 MiB),
// so that a chunk cut by a shard boundary is inflated once, without holding megabytes nobody rereads.
void reopen_for_streaming(hid_t file, const char* name, const std::string& path, Handle& dataset) {
  const std::string where = path + ":" + name;
  const Handle dcpl = h5::check_handle(H5Dget_create_plist(dataset.get()), ErrorKind::bad_data, where,
                                       "cannot read the creation properties");
  std::size_t cache_bytes = 0;
  if (H5Pget_nfilters(dcpl.get()) != 0) {
    hsize_t chunk[8] = {0};
    const int rank = H5Pget_layout(dcpl.get()) == H5D_CHUNKED ? H5Pget_chunk(dcpl.get(), 8, chunk) : 0;
    std::size_t chunk_bytes = sizeof(float);
    for (int i = 0; i < rank; ++i) chunk_bytes *= static_cast<std::size_t>(chunk[i]);
    cache_bytes = std::max<std::size_t>(4 * chunk_bytes, std::size_t{1} << 20);
  }
  const Handle dapl = h5::check_handle(H5Pcreate(H5P_DATASET_ACCESS), ErrorKind::bad_data, where, "cannot create a plist");
  h5::check(H5Pset_chunk_cache(dapl.get(), 1009, cache_bytes, 1.0), ErrorKind::bad_data, where,
            "cannot size the chunk cache");
  dataset = h5::check_handle(H5Dopen2(file, name, dapl.get()), ErrorKind::bad_data, where, "cannot open the dataset");
}

// the element size of a float dataset as stored: 4 (float32) or 8 (float64), checked by Validator::open
std::size_t stored_size(hid_t dataset) {
  const Handle type(H5Dget_type(dataset));
  return type.valid() ? H5Tget_size(type.get()) : 4;
}

}  // namespace

Hdf5Reader::Hdf5Reader(const std::string& path) : Hdf5Reader(path, true) {}

Hdf5Reader::Hdf5Reader(const std::string& path, bool direct_rotations) : impl_(std::make_unique<Impl>()) {
  const h5::LibraryScope library;
  Impl& impl = *impl_;
  impl.path = path;
  const ParsingInput parsing(impl.path, true);

  // a file that is absent or unreadable is missing input; one HDF5 cannot open is bad data
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(ErrorKind::missing_input, path + ": " + (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
  if (!std::ifstream(path, std::ios::binary).good()) throw Error(ErrorKind::missing_input, path + ": cannot be read");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    (void)h5::error_stack();
    throw Error(ErrorKind::bad_data, path + ": not an HDF5 file");
  }
  // a reader of sampled frames (the report's) reads each frame's own bytes: without a sieve buffer,
  // libhdf5 would read 64 KiB around every single frame of an unfiltered chunk
  const Handle fapl = h5::check_handle(H5Pcreate(H5P_FILE_ACCESS), ErrorKind::bad_data, path, "cannot create a plist");
  if (!direct_rotations) h5::check(H5Pset_sieve_buf_size(fapl.get(), 0), ErrorKind::bad_data, path, "cannot size the sieve buffer");
  impl.file = h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), ErrorKind::bad_data, path,
                               "cannot open the HDF5 file (truncated or corrupt)");

  const Validator v(impl.path, impl.file.get(), static_cast<std::uint64_t>(std::filesystem::file_size(path, ec)));
  read_root_attributes(v, impl);
  engine::MotionHeader& header = impl.header;
  engine::StreamHash stored_skeleton;
  read_skeleton(v, header.skeleton, stored_skeleton);
  const std::int64_t joints = header.num_joints();

  std::vector<std::int64_t> dims;
  impl.rotation = v.open("/frames/local_rotation", ValueClass::floating, {{-1, "N"}, {joints, "J"}, {4, "4"}}, dims,
                         H5P_DEFAULT);
  header.num_frames = dims[0];
  impl.translation = v.open("/frames/root_translation", ValueClass::floating, {{header.num_frames, "N"}, {3, "3"}},
                            dims, H5P_DEFAULT);
  impl.rotation_bytes = stored_size(impl.rotation.get());
  impl.translation_bytes = stored_size(impl.translation.get());
  impl.layout = read_layout(v, impl.rotation.get(), "/frames/local_rotation");
  (void)read_layout(v, impl.translation.get(), "/frames/root_translation");
  reopen_for_streaming(impl.file.get(), "/frames/local_rotation", path, impl.rotation);
  reopen_for_streaming(impl.file.get(), "/frames/root_translation", path, impl.translation);
  if (v.exists("/frames/joint_position")) {
    if (header.skeleton.joint_dof.empty())
      v.reject("/frames/joint_position", "joint coordinates need joint types (/skeleton/dof_type), and the skeleton has none");
    const int coordinates = header.num_coordinates();
    impl.coordinates = v.open("/frames/joint_position", ValueClass::floating, {{header.num_frames, "N"}, {coordinates, "P"}},
                              dims, H5P_DEFAULT);
    reopen_for_streaming(impl.file.get(), "/frames/joint_position", path, impl.coordinates);
    impl.num_coordinates = coordinates;
  }
  if (direct_rotations)
    impl.direct = DirectRotations::try_open(path, impl.rotation.get(), header.num_frames, static_cast<int>(joints));
  // with the quaternions read directly, float32 translations are too: their inflate then runs on the
  // workers as well (finish_read hashes them first, as start_read would have)
  if (impl.direct && impl.rotation_bytes == 4 && impl.translation_bytes == 4)
    impl.direct_translation = DirectRotations::try_open(path, impl.translation.get(), "/frames/root_translation",
                                                        header.num_frames, 3);

  read_clips(v, header, stored_skeleton);
  header.stored_skeleton_hash = stored_skeleton.value();
}

engine::MotionHeader read_header_without_frames(const std::string& path, std::int64_t num_frames) {
  const h5::LibraryScope library;
  const ParsingInput parsing(path, true);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(ErrorKind::missing_input, path + ": no such file");
  const Handle file = h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::bad_data, path,
                                       "cannot open the HDF5 file (truncated or corrupt)");
  const Validator v(path, file.get(), static_cast<std::uint64_t>(std::filesystem::file_size(path, ec)));
  Hdf5Reader::Impl ignored;
  read_root_attributes(v, ignored);
  engine::MotionHeader header;
  engine::StreamHash stored_skeleton;
  read_skeleton(v, header.skeleton, stored_skeleton);
  header.num_frames = num_frames;
  read_clips(v, header, stored_skeleton);
  header.stored_skeleton_hash = stored_skeleton.value();
  return header;
}

Hdf5Reader::~Hdf5Reader() {
  const h5::LibraryScope library;
  impl_.reset();
}

const engine::MotionHeader& Hdf5Reader::header() const { return impl_->header; }
std::int64_t Hdf5Reader::chunk_frames() const { return impl_->layout.chunk_frames; }
const std::string& Hdf5Reader::path() const { return impl_->path; }
QuatOrder Hdf5Reader::quat_order() const { return impl_->quat_order; }
const FrameLayout& Hdf5Reader::layout() const { return impl_->layout; }

void read_frame_rows(hid_t dataset, hid_t memory_type, std::int64_t begin, std::int64_t count, hsize_t row_a,
                     hsize_t row_b, int rank, void* out, ErrorKind kind, const std::string& context) {
  const hsize_t start[3] = {static_cast<hsize_t>(begin), 0, 0};
  const hsize_t extent[3] = {static_cast<hsize_t>(count), row_a, row_b};
  const Handle file_space = h5::check_handle(H5Dget_space(dataset), kind, context, "cannot read the dataspace");
  h5::check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, extent, nullptr), kind, context,
            "cannot select frames");
  const Handle memory_space = h5::check_handle(H5Screate_simple(rank, extent, nullptr), kind, context,
                                               "cannot create a dataspace");
  h5::check(H5Dread(dataset, memory_type, memory_space.get(), file_space.get(), H5P_DEFAULT, out), kind, context,
            ("cannot read frames [" + std::to_string(begin) + ", " + std::to_string(begin + count) + ")").c_str());
}

void Hdf5Reader::read(std::int64_t begin, std::int64_t count, engine::FrameBlock& out) {
  start_read(begin, count, out);
  finish_read(out);
}

bool Hdf5Reader::reads_rotations_directly() const { return impl_->direct != nullptr; }
bool Hdf5Reader::reads_translations_directly() const { return impl_->direct_translation != nullptr; }

namespace {

// the engine works in (w, x, y, z): rotate xyzw files' components one place to the right
void xyzw_to_wxyz(float* q, std::size_t quats) {
  for (std::size_t i = 0; i < quats; ++i, q += 4) {
    const float w = q[3];
    q[3] = q[2];
    q[2] = q[1];
    q[1] = q[0];
    q[0] = w;
  }
}

[[noreturn]] void reject_root_translation(const std::string& path, std::int64_t frame, const double* t) {
  char values[96];
  std::snprintf(values, sizeof values, "(%g, %g, %g)", t[0], t[1], t[2]);
  const bool finite = std::isfinite(t[0]) && std::isfinite(t[1]) && std::isfinite(t[2]);
  throw Error(ErrorKind::bad_data, path + ":/frames/root_translation: frame " + std::to_string(frame) +
                                       (finite ? " does not fit float32 " : " is not finite ") + values);
}

// float32 root translations as read: each frame's hash starts from them; a non-finite one is refused
void hash_and_check_translations(const std::string& path, engine::FrameBlock& out) {
  const float* root = out.root_translation.data();
  const auto frames = static_cast<std::size_t>(out.count);
  for (std::size_t f = 0; f < frames; ++f)
    out.stored_hash[f] = engine::InputChecksum::root_hash(root + 3 * f, 3 * sizeof(float));
  int non_finite = 0;  // a pass without a branch per value (it vectorises), then the search for the culprit
  for (std::size_t i = 0; i < 3 * frames; ++i) non_finite |= !(root[i] - root[i] == 0.0f);
  for (std::size_t i = 0; non_finite != 0 && i < 3 * frames; ++i) {
    if (!std::isfinite(root[i])) {
      const std::size_t f = i / 3;
      const double t[3] = {static_cast<double>(root[3 * f]), static_cast<double>(root[3 * f + 1]),
                          static_cast<double>(root[3 * f + 2])};
      reject_root_translation(path, out.begin + static_cast<std::int64_t>(f), t);
    }
  }
}

}  // namespace

// Frames are hashed as stored (engine/pipeline/input_checksum.hpp) and handed to the engine as float32
// (w, x, y, z). float32 rotations are hashed and reordered here, in the parallel stage (after the pread
// of a direct read); float64 ones were already hashed and narrowed by start_read.
void Hdf5Reader::finish_read(engine::FrameBlock& out) const {
  const Impl& impl = *impl_;
  if (out.count == 0 || impl.rotation_bytes == 8) return;
  if (impl.direct_translation) {
    impl.direct_translation->read(out.begin, out.count, out.root_translation.data());
    hash_and_check_translations(impl.path, out);
  }
  if (impl.direct) impl.direct->read(out.begin, out.count, out.local_rotation.data());
  const std::size_t per_frame = static_cast<std::size_t>(impl.header.num_joints()) * 4;
  for (std::size_t f = 0; f < static_cast<std::size_t>(out.count); ++f)
    out.stored_hash[f] = engine::InputChecksum::frame_hash(out.local_rotation.data() + f * per_frame,
                                                           per_frame * sizeof(float), out.stored_hash[f]);
  if (impl.quat_order == QuatOrder::xyzw)
    xyzw_to_wxyz(out.local_rotation.data(), static_cast<std::size_t>(out.count) * static_cast<std::size_t>(impl.header.num_joints()));
}

void Hdf5Reader::start_read(std::int64_t begin, std::int64_t count, engine::FrameBlock& out) {
  Impl& impl = *impl_;
  DECLASH_ASSERT(begin >= 0 && count >= 0 && begin <= impl.header.num_frames - count);
  const h5::LibraryScope library;
  const ParsingInput parsing(impl.path, false);
  const int joints = impl.header.num_joints();
  out.begin = begin;
  out.resize(count, joints, impl.num_coordinates);
  if (count == 0) return;
  const auto frames = static_cast<std::size_t>(count);
  out.stored_hash.resize(frames);

  if (impl.num_coordinates > 0) {
    const auto width = static_cast<std::size_t>(impl.num_coordinates);
    read_frame_rows(impl.coordinates.get(), H5T_NATIVE_DOUBLE, begin, count, width, 1, 2, out.joint_position.data(),
                    ErrorKind::bad_data, impl.path + ":/frames/joint_position");
    for (std::size_t i = 0; i < out.joint_position.size(); ++i)
      if (!std::isfinite(out.joint_position[i]))
        throw Error(ErrorKind::bad_data, impl.path + ":/frames/joint_position: frame " +
                                             std::to_string(begin + static_cast<std::int64_t>(i / width)) + ", coordinate " +
                                             std::to_string(i % width) + " is not finite");
  }

  // root translations in their stored precision: hashed per frame, then float32 for the engine
  const std::string translation_context = impl.path + ":/frames/root_translation";
  float* root = out.root_translation.data();
  if (impl.translation_bytes == 8) {
    impl.wide.resize(3 * frames);
    read_frame_rows(impl.translation.get(), H5T_NATIVE_DOUBLE, begin, count, 3, 1, 2, impl.wide.data(),
                    ErrorKind::bad_data, translation_context);
    for (std::size_t i = 0; i < 3 * frames; ++i) root[i] = static_cast<float>(impl.wide[i]);  // IEEE nearest
    for (std::size_t f = 0; f < frames; ++f)
      out.stored_hash[f] = engine::InputChecksum::root_hash(&impl.wide[3 * f], 3 * sizeof(double));
    for (std::size_t i = 0; i < 3 * frames; ++i)
      if (!std::isfinite(root[i])) reject_root_translation(impl.path, begin + static_cast<std::int64_t>(i / 3), &impl.wide[i - i % 3]);
  } else if (!impl.direct_translation) {
    read_frame_rows(impl.translation.get(), H5T_NATIVE_FLOAT, begin, count, 3, 1, 2, root, ErrorKind::bad_data,
                    translation_context);
    hash_and_check_translations(impl.path, out);
  }

  // rotations: float32 ones are hashed in finish_read; float64 ones are hashed and narrowed here
  if (impl.direct) return;
  const std::string rotation_context = impl.path + ":/frames/local_rotation";
  float* rotation = out.local_rotation.data();
  if (impl.rotation_bytes != 8) {
    read_frame_rows(impl.rotation.get(), H5T_NATIVE_FLOAT, begin, count, static_cast<hsize_t>(joints), 4, 3, rotation,
                    ErrorKind::bad_data, rotation_context);
    return;
  }
  const std::size_t per_frame = static_cast<std::size_t>(joints) * 4;
  impl.wide.resize(per_frame * frames);
  read_frame_rows(impl.rotation.get(), H5T_NATIVE_DOUBLE, begin, count, static_cast<hsize_t>(joints), 4, 3,
                  impl.wide.data(), ErrorKind::bad_data, rotation_context);
  for (std::size_t f = 0; f < frames; ++f)
    out.stored_hash[f] = engine::InputChecksum::frame_hash(impl.wide.data() + f * per_frame,
                                                           per_frame * sizeof(double), out.stored_hash[f]);
  for (std::size_t i = 0; i < per_frame * frames; ++i) rotation[i] = static_cast<float>(impl.wide[i]);
  if (impl.quat_order == QuatOrder::xyzw) xyzw_to_wxyz(rotation, frames * static_cast<std::size_t>(joints));
}

}  // namespace declash::io
