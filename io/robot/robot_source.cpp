// /source/robot in and out of HDF5 files (io/robot/robot_source.hpp).

#include "io/robot/robot_source.hpp"

#include <hdf5.h>

#include <algorithm>

#include "io/hdf5_line_text.hpp"
#include "io/hdf5_strings.hpp"
#include "io/npz_source.hpp"

namespace declash::io {
namespace {

using h5::Handle;
constexpr ErrorKind kWrite = ErrorKind::write_failed;
constexpr ErrorKind kBad = ErrorKind::bad_data;
constexpr const char* kGroup = "/source/robot";

}  // namespace

void write_robot_source(h5::Id file, const RobotSourceSet& set, const std::string& path) {
  auto where = [&](const std::string& object) { return path + ":" + kGroup + object; };
  const Handle gcpl = h5::check_handle(H5Pcreate(H5P_GROUP_CREATE), kWrite, where(""), "cannot create a plist");
  h5::check(H5Pset_obj_track_times(gcpl.get(), 0), kWrite, where(""), "cannot disable time stamps");
  const Handle dcpl = h5::check_handle(H5Pcreate(H5P_DATASET_CREATE), kWrite, where(""), "cannot create a plist");
  h5::check(H5Pset_obj_track_times(dcpl.get(), 0), kWrite, where(""), "cannot disable time stamps");
  Handle source;
  if (H5Lexists(file, "source", H5P_DEFAULT) > 0)
    source = h5::check_handle(H5Gopen2(file, "source", H5P_DEFAULT), kWrite, path + ":/source", "cannot open the group");
  else
    source = h5::check_handle(H5Gcreate2(file, "source", H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), kWrite, path + ":/source",
                              "cannot create the group");
  const Handle group =
      h5::check_handle(H5Gcreate2(source.get(), "robot", H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), kWrite, where(""), "cannot create the group");
  h5::write_string_attribute(group.get(), "model", set.model, kWrite, where(""));
  h5::write_string_attribute(group.get(), "model_name", set.model_name, kWrite, where(""));
  h5::write_string_dataset(group.get(), "file", set.file, dcpl.get(), kWrite, where("/file"));
  h5::write_string_dataset(group.get(), "layout", set.layout, dcpl.get(), kWrite, where("/layout"));
  h5::write_string_dataset(group.get(), "tail", set.tail, dcpl.get(), kWrite, where("/tail"));
  {
    const hsize_t n = set.column_coordinate.size();
    const Handle space = h5::check_handle(H5Screate_simple(1, &n, nullptr), kWrite, where("/column_coordinate"), "cannot create a dataspace");
    const Handle dataset = h5::check_handle(
        H5Dcreate2(group.get(), "column_coordinate", H5T_STD_I32LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), kWrite,
        where("/column_coordinate"), "cannot create the dataset");
    if (n > 0)
      h5::check(H5Dwrite(dataset.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, set.column_coordinate.data()), kWrite,
                where("/column_coordinate"), "cannot write");
  }
  write_line_text(group.get(), "frame_text", set.frame_line, dcpl.get(), where("/frame_text"));
}

std::optional<RobotSourceSet> read_robot_source(const std::string& path, const engine::MotionHeader& header) {
  const h5::LibraryScope library;
  const Handle file = h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), kBad, path, "cannot open");
  if (H5Lexists(file.get(), "source", H5P_DEFAULT) <= 0 || H5Lexists(file.get(), kGroup, H5P_DEFAULT) <= 0) {
    (void)h5::error_stack();
    return std::nullopt;
  }
  auto where = [&](const std::string& object) { return path + ":" + kGroup + object; };
  const Handle group = h5::check_handle(H5Gopen2(file.get(), kGroup, H5P_DEFAULT), kBad, where(""), "cannot open");
  auto strings = [&](const char* name) {
    const std::string context = where(std::string("/") + name);
    const Handle dataset = h5::check_handle(H5Dopen2(group.get(), name, H5P_DEFAULT), kBad, context, "cannot open");
    const Handle type = h5::check_handle(H5Dget_type(dataset.get()), kBad, context, "cannot read the datatype");
    if (!h5::is_string_type(type.get())) throw Error(kBad, context + ": expected strings");
    std::vector<std::string> values = h5::read_string_dataset(dataset.get(), kBad, context);
    if (values.size() != header.clips.size())
      throw Error(kBad, context + ": " + std::to_string(values.size()) + " elements, expected one per clip (" +
                            std::to_string(header.clips.size()) + ")");
    return values;
  };
  auto attribute = [&](const char* name) {
    const std::string context = where(std::string(" attribute ") + name);
    const Handle a = h5::check_handle(H5Aopen(group.get(), name, H5P_DEFAULT), kBad, context, "cannot open");
    const std::vector<std::string> v = h5::read_string_attribute(a.get(), kBad, context);
    if (v.size() != 1) throw Error(kBad, context + ": expected one string");
    return v[0];
  };
  RobotSourceSet set;
  set.model = attribute("model");
  set.model_name = attribute("model_name");
  set.file = strings("file");
  set.layout = strings("layout");
  set.tail = strings("tail");
  {
    const std::string context = where("/column_coordinate");
    const Handle dataset = h5::check_handle(H5Dopen2(group.get(), "column_coordinate", H5P_DEFAULT), kBad, context, "cannot open");
    const Handle space = h5::check_handle(H5Dget_space(dataset.get()), kBad, context, "cannot read the dataspace");
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    if (n < 0 || H5Sget_simple_extent_ndims(space.get()) != 1) throw Error(kBad, context + ": expected a one-dimensional int32 dataset");
    set.column_coordinate.resize(static_cast<std::size_t>(n));
    if (n > 0)
      h5::check(H5Dread(dataset.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, set.column_coordinate.data()), kBad, context,
                "cannot read");
    for (std::size_t k = 0; k < set.column_coordinate.size(); ++k)
      if (set.column_coordinate[k] < 0)
        throw Error(kBad, context + ": element " + std::to_string(k) + " is " + std::to_string(set.column_coordinate[k]));
  }
  set.frame_line = read_line_text(group.get(), "frame_text", where("/frame_text"));
  std::int64_t lines = 0;
  for (std::size_t k = 0; k < header.clips.size(); ++k) {
    if (set.layout[k] != "csv" && set.layout[k] != "npz")
      throw Error(kBad, where("/layout") + ": element " + std::to_string(k) + " is '" + set.layout[k] + "', expected csv or npz");
    set.first_line.push_back(lines);
    if (set.layout[k] == "csv") lines += header.clips[k].length;
  }
  if (lines != static_cast<std::int64_t>(set.frame_line.size()))
    throw Error(kBad, where("/frame_text") + ": " + std::to_string(set.frame_line.size()) + " rows, the CSV clips have " +
                          std::to_string(lines) + " frames");
  return set;
}

std::vector<std::vector<NpzEntry>> read_robot_npz_arrays(const std::string& path, const engine::MotionHeader& header,
                                                         const RobotSourceSet& set) {
  const h5::LibraryScope library;
  const Handle file = h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), kBad, path, "cannot open");
  std::vector<std::vector<NpzEntry>> out(header.clips.size());
  for (std::size_t k = 0; k < header.clips.size(); ++k) {
    if (set.layout[k] != "npz") continue;
    const std::string& clip = header.clips[k].name;
    if (!has_npz_source(file.get(), clip))
      throw Error(kBad, path + ": clip '" + clip + "' was imported from .npz but has no /source/npz/" + clip);
    std::string layout;
    out[k] = read_npz_source(file.get(), clip, &layout, path);
  }
  return out;
}

}  // namespace declash::io
