#include "io/hdf5_numeric.hpp"

#include <hdf5.h>

#include <algorithm>
#include <filesystem>

#include "io/hdf5_handle.hpp"

namespace declash::io {
namespace {

h5::Handle open_file(const std::string& path) {
  return h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::missing_input, path,
                          "cannot open as HDF5");
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

}  // namespace

NumericDataset read_numeric_dataset(const std::string& path, const std::string& name) {
  h5::LibraryScope scope;
  const std::string context = path + ":" + name;
  const h5::Handle file = open_file(path);
  if (H5Lexists(file.get(), name.c_str(), H5P_DEFAULT) <= 0)
    throw Error(ErrorKind::bad_data, context + ": no such dataset");
  const h5::Handle dataset = h5::check_handle(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), ErrorKind::bad_data,
                                              context, "cannot open as a dataset");
  const h5::Handle type = h5::check_handle(H5Dget_type(dataset.get()), ErrorKind::bad_data, context, "no type");
  const h5::Handle space = h5::check_handle(H5Dget_space(dataset.get()), ErrorKind::bad_data, context, "no dataspace");
  NumericDataset out;
  const H5T_class_t type_class = H5Tget_class(type.get());
  out.item_bytes = static_cast<int>(H5Tget_size(type.get()));
  hid_t memory_type = -1;
  if (type_class == H5T_FLOAT && (out.item_bytes == 4 || out.item_bytes == 8)) {
    out.kind = 'f';
    memory_type = out.item_bytes == 4 ? H5T_NATIVE_FLOAT : H5T_NATIVE_DOUBLE;
  } else if (type_class == H5T_INTEGER && (out.item_bytes == 1 || out.item_bytes == 2 || out.item_bytes == 4 ||
                                           out.item_bytes == 8)) {
    const bool is_signed = H5Tget_sign(type.get()) == H5T_SGN_2;
    out.kind = is_signed ? 'i' : 'u';
    const hid_t signed_types[] = {H5T_NATIVE_INT8, H5T_NATIVE_INT16, H5T_NATIVE_INT32, H5T_NATIVE_INT64};
    const hid_t unsigned_types[] = {H5T_NATIVE_UINT8, H5T_NATIVE_UINT16, H5T_NATIVE_UINT32, H5T_NATIVE_UINT64};
    const int slot = out.item_bytes == 1 ? 0 : out.item_bytes == 2 ? 1 : out.item_bytes == 4 ? 2 : 3;
    memory_type = is_signed ? signed_types[slot] : unsigned_types[slot];
  } else {
    throw Error(ErrorKind::bad_data, context + ": not a numeric dataset (integers or floats)");
  }
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0 || rank > 8) throw Error(ErrorKind::bad_data, context + ": unsupported rank " + std::to_string(rank));
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  h5::check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), ErrorKind::bad_data, context, "no extent");
  std::uint64_t elements = 1;
  for (const hsize_t d : dims) {
    out.shape.push_back(static_cast<std::int64_t>(d));
    elements *= d;
  }
  // a header may claim more than the file holds: refuse before allocating (compression is bounded too)
  std::error_code error;
  const std::uint64_t file_bytes = std::filesystem::file_size(path, error);
  if (!error && elements * static_cast<std::uint64_t>(out.item_bytes) > file_bytes * 1032 + 4096)
    throw Error(ErrorKind::bad_data, context + ": claims " + std::to_string(elements) +
                                         " elements, more than the file can hold");
  out.data.resize(static_cast<std::size_t>(elements) * static_cast<std::size_t>(out.item_bytes));
  if (elements > 0)
    h5::check(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data.data()), ErrorKind::bad_data,
              context, "cannot read");
  return out;
}

std::vector<std::string> list_group(const std::string& path, const std::string& group) {
  h5::LibraryScope scope;
  const std::string context = path + ":" + group;
  const h5::Handle file = open_file(path);
  if (group != "/" && H5Lexists(file.get(), group.c_str(), H5P_DEFAULT) <= 0)
    throw Error(ErrorKind::bad_data, context + ": no such group");
  const h5::Handle handle = h5::check_handle(H5Gopen2(file.get(), group.c_str(), H5P_DEFAULT), ErrorKind::bad_data,
                                             context, "cannot open as a group");
  std::vector<std::string> names;
  h5::check(H5Literate(handle.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &names), ErrorKind::bad_data,
            context, "cannot list");
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace declash::io
