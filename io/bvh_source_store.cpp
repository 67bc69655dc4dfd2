// /source/bvh in and out of HDF5 files (io/bvh_source.hpp).

#include <hdf5.h>

#include <algorithm>
#include <cmath>

#include "io/bvh_source.hpp"
#include "io/hdf5_line_text.hpp"
#include "io/hdf5_strings.hpp"

namespace declash::io {
namespace {

constexpr ErrorKind kWrite = ErrorKind::write_failed;
constexpr const char* kGroup = "/source/bvh";

}  // namespace

void BvhSourceSet::add(BvhSourceText&& text, const std::string& source_file) {
  std::size_t h = 0;
  while (h < hierarchy.size() && hierarchy[h] != text.hierarchy) ++h;
  if (h == hierarchy.size()) hierarchy.push_back(std::move(text.hierarchy));
  clip_hierarchy.push_back(static_cast<std::int32_t>(h));
  motion_header.push_back(std::move(text.motion_header));
  file.push_back(source_file);
  const std::size_t begin = frame_text.size();
  frame_text += text.frame_text;
  for (std::size_t pos = begin; pos < frame_text.size(); ++pos)
    if (frame_text[pos] == '\n') line_start.push_back(pos + 1);
}

void BvhSourceSet::set_frame_text(std::string&& text) {
  frame_text = std::move(text);
  line_start.assign(1, 0);
  for (std::size_t pos = 0; pos < frame_text.size(); ++pos)
    if (frame_text[pos] == '\n') line_start.push_back(pos + 1);
}

void write_bvh_source(h5::Id file, h5::Id gcpl, h5::Id dcpl, const BvhSourceSet& set, const std::string& path,
                      int threads) {
  auto where = [&](const std::string& object) { return path + ":" + kGroup + object; };
  // /source may hold other formats' groups (/source/npz): open it when it is there
  h5::Handle source;
  if (H5Lexists(file, "source", H5P_DEFAULT) > 0)
    source = h5::check_handle(H5Gopen2(file, "source", H5P_DEFAULT), kWrite, path + ":/source", "cannot open the group");
  else
    source = h5::check_handle(H5Gcreate2(file, "source", H5P_DEFAULT, gcpl, H5P_DEFAULT), kWrite, path + ":/source",
                              "cannot create the group");
  const h5::Handle group =
      h5::check_handle(H5Gcreate2(source.get(), "bvh", H5P_DEFAULT, gcpl, H5P_DEFAULT), kWrite, where(""), "cannot create the group");
  h5::write_string_attribute(group.get(), "unit", set.unit.name, kWrite, where(""));
  {
    const h5::Handle space = h5::check_handle(H5Screate(H5S_SCALAR), kWrite, where(""), "cannot create a dataspace");
    const h5::Handle attribute = h5::check_handle(
        H5Acreate2(group.get(), "meters_per_unit", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), kWrite,
        where(" attribute meters_per_unit"), "cannot create");
    h5::check(H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, &set.unit.meters_per_unit), kWrite,
              where(" attribute meters_per_unit"), "cannot write");
  }
  h5::write_string_dataset(group.get(), "hierarchy", set.hierarchy, dcpl, kWrite, where("/hierarchy"));
  {
    const hsize_t clips = set.clip_hierarchy.size();
    const h5::Handle space = h5::check_handle(H5Screate_simple(1, &clips, nullptr), kWrite, where("/clip_hierarchy"),
                                              "cannot create a dataspace");
    const h5::Handle dataset = h5::check_handle(
        H5Dcreate2(group.get(), "clip_hierarchy", H5T_STD_I32LE, space.get(), H5P_DEFAULT, dcpl, H5P_DEFAULT), kWrite,
        where("/clip_hierarchy"), "cannot create the dataset");
    if (clips > 0)
      h5::check(H5Dwrite(dataset.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, set.clip_hierarchy.data()),
                kWrite, where("/clip_hierarchy"), "cannot write");
  }
  h5::write_string_dataset(group.get(), "motion_header", set.motion_header, dcpl, kWrite, where("/motion_header"));
  h5::write_string_dataset(group.get(), "file", set.file, dcpl, kWrite, where("/file"));
  write_line_text(group.get(), "frame_text", std::string_view(set.frame_text), dcpl, where("/frame_text"), threads);
}

std::optional<BvhSourceSet> read_bvh_source(const std::string& path, const engine::MotionHeader& header) {
  const h5::LibraryScope library;
  constexpr ErrorKind kBad = ErrorKind::bad_data;
  const h5::Handle file = h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), kBad, path, "cannot open");
  if (H5Lexists(file.get(), "source", H5P_DEFAULT) <= 0 || H5Lexists(file.get(), kGroup, H5P_DEFAULT) <= 0) {
    (void)h5::error_stack();
    return std::nullopt;
  }
  auto where = [&](const std::string& object) { return path + ":" + kGroup + object; };
  const h5::Handle group = h5::check_handle(H5Gopen2(file.get(), kGroup, H5P_DEFAULT), kBad, where(""), "cannot open");
  auto strings = [&](const char* name) {
    const std::string context = where(std::string("/") + name);
    const h5::Handle dataset = h5::check_handle(H5Dopen2(group.get(), name, H5P_DEFAULT), kBad, context, "cannot open");
    const h5::Handle type = h5::check_handle(H5Dget_type(dataset.get()), kBad, context, "cannot read the datatype");
    if (!h5::is_string_type(type.get())) throw Error(kBad, context + ": expected strings");
    return h5::read_string_dataset(dataset.get(), kBad, context);
  };
  BvhSourceSet set;
  {
    const std::string context = where(" attribute unit");
    const h5::Handle attribute = h5::check_handle(H5Aopen(group.get(), "unit", H5P_DEFAULT), kBad, context, "cannot open");
    const std::vector<std::string> unit = h5::read_string_attribute(attribute.get(), kBad, context);
    if (unit.size() != 1) throw Error(kBad, context + ": expected one string");
    set.unit.name = unit[0];
  }
  {
    const std::string context = where(" attribute meters_per_unit");
    const h5::Handle attribute =
        h5::check_handle(H5Aopen(group.get(), "meters_per_unit", H5P_DEFAULT), kBad, context, "cannot open");
    h5::check(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &set.unit.meters_per_unit), kBad, context, "cannot read");
    if (!(set.unit.meters_per_unit > 0.0) || !std::isfinite(set.unit.meters_per_unit))
      throw Error(kBad, context + ": expected a finite number > 0");
  }
  set.hierarchy = strings("hierarchy");
  set.motion_header = strings("motion_header");
  set.file = strings("file");
  set.set_frame_text(read_joined_line_text(group.get(), "frame_text", where("/frame_text")));
  {
    const std::string context = where("/clip_hierarchy");
    const h5::Handle dataset =
        h5::check_handle(H5Dopen2(group.get(), "clip_hierarchy", H5P_DEFAULT), kBad, context, "cannot open");
    const h5::Handle space = h5::check_handle(H5Dget_space(dataset.get()), kBad, context, "cannot read the dataspace");
    const hssize_t points = H5Sget_simple_extent_npoints(space.get());
    if (points != static_cast<hssize_t>(header.clips.size()))
      throw Error(kBad, context + ": " + std::to_string(points) + " elements, expected one per clip (" +
                            std::to_string(header.clips.size()) + ")");
    set.clip_hierarchy.resize(static_cast<std::size_t>(points));
    if (points > 0)
      h5::check(H5Dread(dataset.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, set.clip_hierarchy.data()),
                kBad, context, "cannot read");
    for (std::size_t k = 0; k < set.clip_hierarchy.size(); ++k)
      if (set.clip_hierarchy[k] < 0 || static_cast<std::size_t>(set.clip_hierarchy[k]) >= set.hierarchy.size())
        throw Error(kBad, context + ": element " + std::to_string(k) + " is " + std::to_string(set.clip_hierarchy[k]) +
                              ", not an index into /source/bvh/hierarchy [" + std::to_string(set.hierarchy.size()) + "]");
  }
  auto sized = [&](const std::vector<std::string>& values, const char* name, std::size_t want, const char* per) {
    if (values.size() != want)
      throw Error(kBad, where(std::string("/") + name) + ": " + std::to_string(values.size()) +
                            " elements, expected one per " + per + " (" + std::to_string(want) + ")");
  };
  sized(set.motion_header, "motion_header", header.clips.size(), "clip");
  sized(set.file, "file", header.clips.size(), "clip");
  if (set.frames() != static_cast<std::size_t>(header.num_frames))
    throw Error(kBad, where("/frame_text") + ": " + std::to_string(set.frames()) + " lines, expected one per frame (" +
                          std::to_string(header.num_frames) + ")");
  return set;
}

}  // namespace declash::io
