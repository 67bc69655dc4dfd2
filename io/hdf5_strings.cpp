#include "io/hdf5_strings.hpp"

#include <hdf5.h>

#include <cstdint>
#include <cstring>
#include <limits>

namespace declash::io::h5 {

namespace {

// dataset and attribute reads differ only in the calls that fetch the type, space and bytes
struct StringSource {
  hid_t object;
  bool attribute;
  hid_t type() const { return attribute ? H5Aget_type(object) : H5Dget_type(object); }
  hid_t space() const { return attribute ? H5Aget_space(object) : H5Dget_space(object); }
  // bytes the variable-length values take in memory (datasets only: attributes have no such query)
  bool vlen_bytes(hid_t memory_type, hid_t space, hsize_t& bytes) const {
    return attribute || H5Dvlen_get_buf_size(object, memory_type, space, &bytes) >= 0;
  }
  herr_t read(hid_t memory_type, void* buffer) const {
    return attribute ? H5Aread(object, memory_type, buffer)
                     : H5Dread(object, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  }
};

// fixed-length strings: drop the padding (nulls, or trailing spaces for space-padded types)
std::string unpad(const char* bytes, std::size_t size, H5T_str_t pad) {
  std::size_t length = 0;
  while (length < size && bytes[length] != '\0') ++length;
  if (pad == H5T_STR_SPACEPAD)
    while (length > 0 && bytes[length - 1] == ' ') --length;
  return std::string(bytes, length);
}

// the size of the file holding object, or UINT64_MAX when it cannot be told
std::uint64_t file_bytes_of(hid_t object) {
  const Handle file(H5Iget_file_id(object));
  hsize_t size = 0;
  if (!file.valid() || H5Fget_filesize(file.get(), &size) < 0) return std::numeric_limits<std::uint64_t>::max();
  return size;
}

// variable-length strings live uncompressed in the file's heap, and attributes are never compressed,
// so their bytes cannot exceed the file's: a header claiming more is refused before they are read
void refuse_more_than_the_file(std::uint64_t bytes, hid_t object, ErrorKind kind, const std::string& context) {
  const std::uint64_t file_bytes = file_bytes_of(object);
  if (bytes > file_bytes)
    throw Error(kind, context + ": claims " + std::to_string(bytes) + " bytes of strings, more than the file (" +
                          std::to_string(file_bytes) + " bytes) can hold");
}

std::vector<std::string> read_strings(const StringSource& source, ErrorKind kind, const std::string& context) {
  const Handle file_type = check_handle(source.type(), kind, context, "cannot read the datatype");
  const Handle space = check_handle(source.space(), kind, context, "cannot read the dataspace");
  const hssize_t points = H5Sget_simple_extent_npoints(space.get());
  if (points < 0) fail(kind, context, "cannot count the elements");
  const auto count = static_cast<std::size_t>(points);
  std::vector<std::string> values;
  values.reserve(count);
  if (count == 0) return values;

  // read in the file's character set: HDF5 does not convert between ASCII and UTF-8
  const H5T_cset_t cset = H5Tget_cset(file_type.get());
  const htri_t variable = check(H5Tis_variable_str(file_type.get()), kind, context, "cannot inspect the string type");
  const Handle memory_type = check_handle(H5Tcopy(H5T_C_S1), kind, context, "cannot create a string type");
  check(H5Tset_cset(memory_type.get(), cset), kind, context, "cannot set the character set");
  if (variable > 0) {
    check(H5Tset_size(memory_type.get(), H5T_VARIABLE), kind, context, "cannot size the string type");
    hsize_t bytes = 0;
    if (!source.vlen_bytes(memory_type.get(), space.get(), bytes)) fail(kind, context, "cannot size the strings");
    refuse_more_than_the_file(bytes, source.object, kind, context);
    std::vector<char*> pointers(count, nullptr);
    check(source.read(memory_type.get(), pointers.data()), kind, context, "cannot read the strings");
    for (char* p : pointers) values.emplace_back(p != nullptr ? p : "");
    H5Dvlen_reclaim(memory_type.get(), space.get(), H5P_DEFAULT, pointers.data());
    return values;
  }

  // fixed length: read whole elements with the file's size and padding, then unpad each
  const std::size_t size = H5Tget_size(file_type.get());
  if (size == 0) fail(kind, context, "string type has size 0");
  // (a dataset's fixed-length bytes were checked against what it can hold, compressed, when it was opened)
  if (count > std::numeric_limits<std::uint64_t>::max() / size) fail(kind, context, "claims more than 2^64 bytes");
  if (source.attribute) refuse_more_than_the_file(count * size, source.object, kind, context);
  const H5T_str_t pad = H5Tget_strpad(file_type.get());
  check(H5Tset_size(memory_type.get(), size), kind, context, "cannot size the string type");
  check(H5Tset_strpad(memory_type.get(), pad), kind, context, "cannot set the string padding");
  std::vector<char> bytes(count * size);
  check(source.read(memory_type.get(), bytes.data()), kind, context, "cannot read the strings");
  for (std::size_t i = 0; i < count; ++i) values.push_back(unpad(bytes.data() + i * size, size, pad));
  return values;
}

std::vector<const char*> c_strings(const std::vector<std::string>& values) {
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const std::string& v : values) pointers.push_back(v.c_str());
  return pointers;
}

}  // namespace

bool is_string_type(Id type) { return H5Tget_class(type) == H5T_STRING; }

std::vector<std::string> read_string_dataset(Id dataset, ErrorKind kind, const std::string& context) {
  return read_strings(StringSource{dataset, false}, kind, context);
}

std::vector<std::string> read_string_attribute(Id attribute, ErrorKind kind, const std::string& context) {
  return read_strings(StringSource{attribute, true}, kind, context);
}

Handle utf8_string_type(ErrorKind kind, const std::string& context) {
  Handle type = check_handle(H5Tcopy(H5T_C_S1), kind, context, "cannot create a string type");
  check(H5Tset_size(type.get(), H5T_VARIABLE), kind, context, "cannot size the string type");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), kind, context, "cannot set UTF-8");
  return type;
}

void write_string_dataset(Id parent, const std::string& name, const std::vector<std::string>& values, Id dcpl,
                          ErrorKind kind, const std::string& context) {
  const Handle type = utf8_string_type(kind, context);
  const hsize_t dims[1] = {values.size()};
  const Handle space = check_handle(H5Screate_simple(1, dims, nullptr), kind, context, "cannot create a dataspace");
  const Handle dataset = check_handle(
      H5Dcreate2(parent, name.c_str(), type.get(), space.get(), H5P_DEFAULT, dcpl, H5P_DEFAULT), kind, context,
      "cannot create the dataset");
  if (values.empty()) return;
  const std::vector<const char*> pointers = c_strings(values);
  check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()), kind, context,
        "cannot write the strings");
}

void write_string_attribute(Id object, const std::string& name, const std::string& value, ErrorKind kind,
                            const std::string& context) {
  const Handle type = utf8_string_type(kind, context);
  const Handle space = check_handle(H5Screate(H5S_SCALAR), kind, context, "cannot create a dataspace");
  const Handle attribute = check_handle(
      H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), kind, context,
      "cannot create the attribute");
  const char* pointer = value.c_str();
  check(H5Awrite(attribute.get(), type.get(), &pointer), kind, context, "cannot write the attribute");
}

void write_string_array_attribute(Id object, const std::string& name, const std::vector<std::string>& values,
                                  ErrorKind kind, const std::string& context) {
  const Handle type = utf8_string_type(kind, context);
  const hsize_t dims[1] = {values.size()};
  const Handle space = check_handle(H5Screate_simple(1, dims, nullptr), kind, context, "cannot create a dataspace");
  const Handle attribute = check_handle(
      H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), kind, context,
      "cannot create the attribute");
  if (values.empty()) return;
  const std::vector<const char*> pointers = c_strings(values);
  check(H5Awrite(attribute.get(), type.get(), pointers.data()), kind, context, "cannot write the attribute");
}

}  // namespace declash::io::h5
