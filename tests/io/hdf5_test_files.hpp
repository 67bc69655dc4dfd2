#pragma once
// Test fixtures for the HDF5 reader and writer: random motion content from readable parts, files
// written with the raw HDF5 C API (independent of io/, so that the reader is checked against files it
// did not write, and deliberately broken ones), and raw reads that check what the writer produced.

// tests/CMakeLists.txt does not put HDF5's include directory on the io suite: find the header directly
#if __has_include(<hdf5.h>)
#include <hdf5.h>
#else
#include <hdf5/serial/hdf5.h>
#endif

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "datasets/skeletons.hpp"
#include "engine/pipeline/memory_frames.hpp"
#include "io/quat_order.hpp"

namespace declash::io::testing {

// Sets SOURCE_DATE_EPOCH (the time /provenance records) for one test, so two runs can match byte for byte.
class ScopedEpoch {
 public:
  explicit ScopedEpoch(const char* value) { setenv("SOURCE_DATE_EPOCH", value, 1); }
  ~ScopedEpoch() { unsetenv("SOURCE_DATE_EPOCH"); }
};

// A fresh directory removed with everything in it at the end of the test.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("declash_hdf5_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(path_)) names.push_back(e.path().filename().string());
    return names;
  }

 private:
  std::filesystem::path path_;
};

// SMPL-24 motion: clips of the given lengths laid end to end, random unit quaternions (w, x, y, z) and
// root translations in meters; per-clip bone offsets scaled by 0.9..1.1 when clip_offsets is set.
inline engine::MotionData random_motion(std::uint32_t seed, const std::vector<std::int64_t>& clip_lengths,
                                        bool clip_offsets = false) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::uniform_real_distribution<float> uniform(0.9f, 1.1f);
  engine::MotionData data;
  data.header.skeleton = datasets::smpl24_skeleton();
  const int joints = data.header.num_joints();
  std::int64_t start = 0;
  for (std::size_t k = 0; k < clip_lengths.size(); ++k) {
    data.header.clips.push_back({"subject_" + std::to_string(k) + "_walk", start, clip_lengths[k], k % 2 ? 30.0f : 120.0f});
    start += clip_lengths[k];
  }
  data.header.num_frames = start;
  if (clip_offsets) {
    for (std::size_t k = 0; k < clip_lengths.size(); ++k) {
      const float scale = uniform(rng);
      for (float t : data.header.skeleton.joint_offset) data.header.clip_joint_offset.push_back(scale * t);
    }
  }
  data.frames.resize(start, joints);
  for (std::size_t i = 0; i < data.frames.local_rotation.size(); i += 4) {
    float q[4] = {gauss(rng), gauss(rng), gauss(rng), gauss(rng)};
    const float norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int c = 0; c < 4; ++c) data.frames.local_rotation[i + c] = q[c] / norm;
  }
  for (float& t : data.frames.root_translation) t = gauss(rng);
  return data;
}

// One dataset of a raw file. Numbers are given as doubles and converted by HDF5 to `type`.
struct RawDataset {
  std::string path;                  // e.g. "/frames/local_rotation"; groups are created as needed
  hid_t type = -1;                   // file type for numbers (H5T_IEEE_F32LE, H5T_STD_I8LE, ...)
  std::vector<hsize_t> dims;
  std::vector<double> numbers;
  bool is_string = false;
  std::vector<std::string> strings;
  bool fixed_length = false;         // fixed-length null-padded ASCII instead of variable-length UTF-8
  hsize_t chunk = 0;                 // chunk length along dims[0]; 0: contiguous
  int gzip = -1;
  bool shuffle = false;
  bool fletcher32 = false;           // a checksum filter after the others (declash decodes none itself)
};

// One attribute of a raw file: a string (is_string) or a scalar number of type `type`.
struct RawAttribute {
  std::string object;  // "/" or a dataset or group path
  std::string name;
  bool is_string = true;
  std::string text;
  bool fixed_length = false;
  hid_t type = -1;
  double number = 0.0;
};

struct RawFile {
  std::vector<RawDataset> datasets;
  std::vector<RawAttribute> attributes;

  RawDataset& dataset(const std::string& path) {
    for (RawDataset& d : datasets)
      if (d.path == path) return d;
    ADD_FAILURE() << "no dataset " << path;
    return datasets.front();
  }
  RawAttribute& attribute(const std::string& name) {
    for (RawAttribute& a : attributes)
      if (a.name == name) return a;
    ADD_FAILURE() << "no attribute " << name;
    return attributes.front();
  }
  void remove_dataset(const std::string& path) {
    std::erase_if(datasets, [&](const RawDataset& d) { return d.path == path; });
  }
  void remove_attribute(const std::string& name) {
    std::erase_if(attributes, [&](const RawAttribute& a) { return a.name == name; });
  }
};

inline RawDataset raw_numbers(const std::string& path, hid_t type, std::vector<hsize_t> dims, std::vector<double> values) {
  RawDataset d;
  d.path = path;
  d.type = type;
  d.dims = std::move(dims);
  d.numbers = std::move(values);
  return d;
}

inline RawDataset raw_strings(const std::string& path, std::vector<std::string> values) {
  RawDataset d;
  d.path = path;
  d.is_string = true;
  d.dims = {values.size()};
  d.strings = std::move(values);
  return d;
}

inline RawAttribute string_attribute(const std::string& object, const std::string& name, const std::string& text) {
  RawAttribute a;
  a.object = object;
  a.name = name;
  a.text = text;
  return a;
}

inline RawAttribute number_attribute(const std::string& object, const std::string& name, hid_t type, double value) {
  RawAttribute a;
  a.object = object;
  a.name = name;
  a.is_string = false;
  a.type = type;
  a.number = value;
  return a;
}

template <typename T>
std::vector<double> as_doubles(const std::vector<T>& values) {
  return std::vector<double>(values.begin(), values.end());
}

// The DESIGN §2 layout of `data` in the given quaternion order, float32 or float64 frames.
inline RawFile motion_file(const engine::MotionData& data, QuatOrder order, hid_t float_type = H5T_IEEE_F32LE) {
  const engine::MotionHeader& h = data.header;
  const auto joints = static_cast<hsize_t>(h.num_joints());
  const auto frames = static_cast<hsize_t>(h.num_frames);
  const auto clips = static_cast<hsize_t>(h.clips.size());
  RawFile file;
  file.attributes.push_back(string_attribute("/", "format", "declash.motion"));
  file.attributes.push_back(number_attribute("/", "format_version", H5T_STD_I64LE, 1));
  file.attributes.push_back(string_attribute("/", "quat_order", quat_order_name(order)));

  file.datasets.push_back(raw_strings("/skeleton/node_names", h.skeleton.joint_name));
  file.datasets.push_back(raw_numbers("/skeleton/parent_indices", H5T_STD_I32LE, {joints}, as_doubles(h.skeleton.joint_parent)));
  file.datasets.push_back(
      raw_numbers("/skeleton/local_translation", float_type, {joints, 3}, as_doubles(h.skeleton.joint_offset)));
  std::vector<std::string> names;
  std::vector<double> start, length, fps;
  for (const engine::ClipInfo& c : h.clips) {
    names.push_back(c.name);
    start.push_back(static_cast<double>(c.start));
    length.push_back(static_cast<double>(c.length));
    fps.push_back(c.fps);
  }
  file.datasets.push_back(raw_strings("/clips/name", names));
  file.datasets.push_back(raw_numbers("/clips/start", H5T_STD_I64LE, {clips}, start));
  file.datasets.push_back(raw_numbers("/clips/length", H5T_STD_I64LE, {clips}, length));
  file.datasets.push_back(raw_numbers("/clips/fps", float_type, {clips}, fps));
  if (!h.clip_joint_offset.empty())
    file.datasets.push_back(
        raw_numbers("/clips/local_translation", float_type, {clips, joints, 3}, as_doubles(h.clip_joint_offset)));

  // quaternions from the engine's (w, x, y, z) into the file's order
  std::vector<double> rotation(data.frames.local_rotation.size());
  for (std::size_t i = 0; i < rotation.size(); i += 4) {
    const float* q = &data.frames.local_rotation[i];
    if (order == QuatOrder::xyzw) rotation[i] = q[1], rotation[i + 1] = q[2], rotation[i + 2] = q[3], rotation[i + 3] = q[0];
    else rotation[i] = q[0], rotation[i + 1] = q[1], rotation[i + 2] = q[2], rotation[i + 3] = q[3];
  }
  file.datasets.push_back(raw_numbers("/frames/local_rotation", float_type, {frames, joints, 4}, rotation));
  file.datasets.push_back(
      raw_numbers("/frames/root_translation", float_type, {frames, 3}, as_doubles(data.frames.root_translation)));
  return file;
}

// Writes a raw file with the plain C API (fails the test on any HDF5 error); fapl chooses, e.g., the
// file format's version bounds.
inline void write_raw(const std::string& path, const RawFile& raw, hid_t fapl = H5P_DEFAULT) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  ASSERT_GE(file, 0) << path;
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  auto string_type = [](bool fixed, std::size_t size) {
    const hid_t t = H5Tcopy(H5T_C_S1);
    if (fixed) {
      H5Tset_size(t, size == 0 ? 1 : size);
      H5Tset_strpad(t, H5T_STR_NULLPAD);
    } else {
      H5Tset_size(t, H5T_VARIABLE);
      H5Tset_cset(t, H5T_CSET_UTF8);
    }
    return t;
  };
  for (const RawDataset& d : raw.datasets) {
    const hid_t space = H5Screate_simple(static_cast<int>(d.dims.size()), d.dims.data(), nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (d.chunk > 0) {
      std::vector<hsize_t> chunk = d.dims;
      chunk[0] = d.chunk;
      H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
      if (d.shuffle) H5Pset_shuffle(dcpl);
      if (d.gzip >= 0) H5Pset_deflate(dcpl, static_cast<unsigned>(d.gzip));
      if (d.fletcher32) H5Pset_fletcher32(dcpl);
    }
    if (d.is_string) {
      std::size_t longest = 0;
      for (const std::string& s : d.strings) longest = std::max(longest, s.size());
      const hid_t type = string_type(d.fixed_length, longest);
      const hid_t dataset = H5Dcreate2(file, d.path.c_str(), type, space, lcpl, dcpl, H5P_DEFAULT);
      EXPECT_GE(dataset, 0) << d.path;
      if (d.fixed_length) {
        std::vector<char> bytes(d.strings.size() * std::max<std::size_t>(longest, 1), '\0');
        for (std::size_t i = 0; i < d.strings.size(); ++i)
          std::copy(d.strings[i].begin(), d.strings[i].end(), bytes.begin() + static_cast<std::ptrdiff_t>(i * longest));
        if (!bytes.empty()) {
          EXPECT_GE(H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()), 0);
        }
      } else {
        std::vector<const char*> pointers;
        for (const std::string& s : d.strings) pointers.push_back(s.c_str());
        if (!pointers.empty()) {
          EXPECT_GE(H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()), 0);
        }
      }
      H5Dclose(dataset);
      H5Tclose(type);
    } else {
      const hid_t dataset = H5Dcreate2(file, d.path.c_str(), d.type, space, lcpl, dcpl, H5P_DEFAULT);
      EXPECT_GE(dataset, 0) << d.path;
      if (!d.numbers.empty()) {
        EXPECT_GE(H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, d.numbers.data()), 0) << d.path;
      }
      H5Dclose(dataset);
    }
    H5Pclose(dcpl);
    H5Sclose(space);
  }
  for (const RawAttribute& a : raw.attributes) {
    const hid_t object = H5Oopen(file, a.object.c_str(), H5P_DEFAULT);
    EXPECT_GE(object, 0) << a.object;
    const hid_t space = H5Screate(H5S_SCALAR);
    if (a.is_string) {
      const hid_t type = string_type(a.fixed_length, a.text.size());
      const hid_t attribute = H5Acreate2(object, a.name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
      const char* pointer = a.text.c_str();
      EXPECT_GE(H5Awrite(attribute, type, a.fixed_length ? static_cast<const void*>(pointer) : &pointer), 0) << a.name;
      H5Aclose(attribute);
      H5Tclose(type);
    } else {
      const hid_t attribute = H5Acreate2(object, a.name.c_str(), a.type, space, H5P_DEFAULT, H5P_DEFAULT);
      EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_DOUBLE, &a.number), 0) << a.name;
      H5Aclose(attribute);
    }
    H5Sclose(space);
    H5Oclose(object);
  }
  H5Pclose(lcpl);
  ASSERT_GE(H5Fclose(file), 0);
}

// Raw reads of a finished file, for checking the writer without the reader.
class RawReader {
 public:
  explicit RawReader(const std::string& path) : file_(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {
    EXPECT_GE(file_, 0) << path;
  }
  ~RawReader() {
    if (file_ >= 0) H5Fclose(file_);
  }
  RawReader(const RawReader&) = delete;
  RawReader& operator=(const RawReader&) = delete;
  hid_t file() const { return file_; }

  bool exists(const std::string& path) const {
    std::size_t slash = 0;
    while ((slash = path.find('/', slash + 1)) != std::string::npos)
      if (H5Lexists(file_, path.substr(0, slash).c_str(), H5P_DEFAULT) <= 0) return false;
    return H5Lexists(file_, path.c_str(), H5P_DEFAULT) > 0;
  }
  std::vector<hsize_t> dims(const std::string& path) const {
    const hid_t d = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    const hid_t s = H5Dget_space(d);
    std::vector<hsize_t> out(static_cast<std::size_t>(H5Sget_simple_extent_ndims(s)));
    H5Sget_simple_extent_dims(s, out.data(), nullptr);
    H5Sclose(s);
    H5Dclose(d);
    return out;
  }
  // the stored type's class and size in bytes, e.g. {H5T_FLOAT, 4}
  std::pair<H5T_class_t, std::size_t> type(const std::string& path) const {
    const hid_t d = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    const hid_t t = H5Dget_type(d);
    const std::pair<H5T_class_t, std::size_t> out{H5Tget_class(t), H5Tget_size(t)};
    H5Tclose(t);
    H5Dclose(d);
    return out;
  }
  std::vector<double> numbers(const std::string& path) const {
    const hid_t d = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    EXPECT_GE(d, 0) << path;
    const hid_t s = H5Dget_space(d);
    std::vector<double> out(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
    if (!out.empty()) {
      EXPECT_GE(H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), 0) << path;
    }
    H5Sclose(s);
    H5Dclose(d);
    return out;
  }
  // variable-length UTF-8 strings only (what the writer must produce): anything else fails the test
  std::vector<std::string> strings(const std::string& path) const {
    const hid_t d = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
    EXPECT_GE(d, 0) << path;
    const hid_t t = H5Dget_type(d);
    EXPECT_TRUE(H5Tis_variable_str(t) > 0 && H5Tget_cset(t) == H5T_CSET_UTF8) << path << " is not vlen UTF-8";
    const hid_t s = H5Dget_space(d);
    std::vector<char*> pointers(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)), nullptr);
    const hid_t memory = H5Tcopy(H5T_C_S1);
    H5Tset_size(memory, H5T_VARIABLE);
    H5Tset_cset(memory, H5T_CSET_UTF8);
    if (!pointers.empty()) {
      EXPECT_GE(H5Dread(d, memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()), 0);
    }
    std::vector<std::string> out(pointers.begin(), pointers.end());
    if (!pointers.empty()) H5Dvlen_reclaim(memory, s, H5P_DEFAULT, pointers.data());
    H5Tclose(memory);
    H5Tclose(t);
    H5Sclose(s);
    H5Dclose(d);
    return out;
  }
  // a scalar or array attribute as strings (variable-length UTF-8) or numbers
  std::vector<std::string> string_attribute(const std::string& object, const std::string& name) const {
    const hid_t a = H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(a, 0) << object << " " << name;
    if (a < 0) return {};
    const hid_t t = H5Aget_type(a);
    EXPECT_TRUE(H5Tis_variable_str(t) > 0 && H5Tget_cset(t) == H5T_CSET_UTF8) << name << " is not vlen UTF-8";
    const hid_t s = H5Aget_space(a);
    std::vector<char*> pointers(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)), nullptr);
    const hid_t memory = H5Tcopy(H5T_C_S1);
    H5Tset_size(memory, H5T_VARIABLE);
    H5Tset_cset(memory, H5T_CSET_UTF8);
    EXPECT_GE(H5Aread(a, memory, pointers.data()), 0);
    std::vector<std::string> out(pointers.begin(), pointers.end());
    H5Dvlen_reclaim(memory, s, H5P_DEFAULT, pointers.data());
    H5Tclose(memory);
    H5Tclose(t);
    H5Sclose(s);
    H5Aclose(a);
    return out;
  }
  double number_attribute(const std::string& object, const std::string& name) const {
    const hid_t a = H5Aopen_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(a, 0) << object << " " << name;
    double value = std::nan("");
    if (a >= 0) {
      EXPECT_GE(H5Aread(a, H5T_NATIVE_DOUBLE, &value), 0);
      H5Aclose(a);
    }
    return value;
  }

 private:
  hid_t file_;
};

inline std::vector<char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace declash::io::testing
