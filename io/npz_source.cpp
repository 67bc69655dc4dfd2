#include "io/npz_source.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstring>

#include "io/hdf5_strings.hpp"
#include "io/npy_values.hpp"

namespace declash::io {
namespace {

using h5::Handle;
constexpr ErrorKind kWrite = ErrorKind::write_failed;
constexpr ErrorKind kRead = ErrorKind::bad_data;

std::string group_path(const std::string& clip) { return "/source/npz/" + clip; }

// UCS-4 code points (the array's byte order) to UTF-8, and back
void append_utf8(std::string& out, std::uint32_t c) {
  if (c < 0x80) out += static_cast<char>(c);
  else if (c < 0x800) {
    out += static_cast<char>(0xc0 | (c >> 6));
    out += static_cast<char>(0x80 | (c & 0x3f));
  } else if (c < 0x10000) {
    out += static_cast<char>(0xe0 | (c >> 12));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (c & 0x3f));
  } else {
    out += static_cast<char>(0xf0 | (c >> 18));
    out += static_cast<char>(0x80 | ((c >> 12) & 0x3f));
    out += static_cast<char>(0x80 | ((c >> 6) & 0x3f));
    out += static_cast<char>(0x80 | (c & 0x3f));
  }
}
std::uint32_t ucs4_at(const char* p, bool big_endian) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return big_endian ? (std::uint32_t(u[0]) << 24 | std::uint32_t(u[1]) << 16 | std::uint32_t(u[2]) << 8 | u[3])
                    : (std::uint32_t(u[3]) << 24 | std::uint32_t(u[2]) << 16 | std::uint32_t(u[1]) << 8 | u[0]);
}
void put_ucs4(char* p, std::uint32_t c, bool big_endian) {
  for (int b = 0; b < 4; ++b) p[big_endian ? 3 - b : b] = static_cast<char>((c >> (8 * b)) & 0xff);
}
std::vector<std::uint32_t> decode_utf8(const char* p, std::size_t n) {
  std::vector<std::uint32_t> out;
  for (std::size_t i = 0; i < n && p[i] != '\0';) {
    const auto c = static_cast<unsigned char>(p[i]);
    int extra = c < 0x80 ? 0 : c < 0xe0 ? 1 : c < 0xf0 ? 2 : 3;
    std::uint32_t v = extra == 0 ? c : extra == 1 ? (c & 0x1f) : extra == 2 ? (c & 0x0f) : (c & 0x07);
    ++i;
    for (; extra > 0 && i < n; --extra, ++i) v = v << 6 | (static_cast<unsigned char>(p[i]) & 0x3f);
    out.push_back(v);
  }
  return out;
}

// the HDF5 type that holds this dtype's bytes as they are; for 'U' the UTF-8 size is given
Handle file_type_of(const NpyHeader& h, std::size_t utf8_size, const std::string& context) {
  const bool be = h.big_endian;
  hid_t base = -1;
  switch (h.kind) {
    case 'f':
      if (h.item_size == 4) base = be ? H5T_IEEE_F32BE : H5T_IEEE_F32LE;
      if (h.item_size == 8) base = be ? H5T_IEEE_F64BE : H5T_IEEE_F64LE;
      break;
    case 'i':
      base = h.item_size == 1 ? H5T_STD_I8LE : h.item_size == 2 ? (be ? H5T_STD_I16BE : H5T_STD_I16LE)
             : h.item_size == 4 ? (be ? H5T_STD_I32BE : H5T_STD_I32LE) : (be ? H5T_STD_I64BE : H5T_STD_I64LE);
      break;
    case 'u':
      base = h.item_size == 1 ? H5T_STD_U8LE : h.item_size == 2 ? (be ? H5T_STD_U16BE : H5T_STD_U16LE)
             : h.item_size == 4 ? (be ? H5T_STD_U32BE : H5T_STD_U32LE) : (be ? H5T_STD_U64BE : H5T_STD_U64LE);
      break;
    case 'b': base = H5T_STD_U8LE; break;
    default: break;
  }
  if (base >= 0) return h5::check_handle(H5Tcopy(base), kWrite, context, "cannot copy a datatype");
  if (h.kind == 'S' || h.kind == 'U') {
    Handle type = h5::check_handle(H5Tcopy(H5T_C_S1), kWrite, context, "cannot create a string type");
    h5::check(H5Tset_size(type.get(), h.kind == 'S' ? h.item_size : std::max<std::size_t>(utf8_size, 1)), kWrite, context,
              "cannot size a string type");
    h5::check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), kWrite, context, "cannot pad a string type");
    if (h.kind == 'U') h5::check(H5Tset_cset(type.get(), H5T_CSET_UTF8), kWrite, context, "cannot set UTF-8");
    return type;
  }
  // complex, half floats: opaque bytes tagged with the dtype
  Handle type = h5::check_handle(H5Tcreate(H5T_OPAQUE, h.item_size), kWrite, context, "cannot create an opaque type");
  h5::check(H5Tset_tag(type.get(), h.descr.c_str()), kWrite, context, "cannot tag an opaque type");
  return type;
}

void int_attribute(hid_t object, const char* name, long long value, const std::string& context) {
  const Handle space = h5::check_handle(H5Screate(H5S_SCALAR), kWrite, context, "cannot create a dataspace");
  const Handle a = h5::check_handle(H5Acreate2(object, name, H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), kWrite,
                                    context, "cannot create an attribute");
  h5::check(H5Awrite(a.get(), H5T_NATIVE_LLONG, &value), kWrite, context, "cannot write an attribute");
}

long long read_int_attribute(hid_t object, const char* name, const std::string& context) {
  const Handle a = h5::check_handle(H5Aopen(object, name, H5P_DEFAULT), kRead, context, (std::string("no attribute ") + name).c_str());
  long long value = 0;
  h5::check(H5Aread(a.get(), H5T_NATIVE_LLONG, &value), kRead, context, "cannot read an attribute");
  return value;
}

std::string read_string_attr(hid_t object, const char* name, const std::string& context) {
  const Handle a = h5::check_handle(H5Aopen(object, name, H5P_DEFAULT), kRead, context, (std::string("no attribute ") + name).c_str());
  const std::vector<std::string> values = h5::read_string_attribute(a.get(), kRead, context);
  return values.empty() ? std::string() : values.front();
}

}  // namespace

void write_npz_source(h5::Id file, const std::string& clip, const std::string& layout, const std::string& source_file,
                      const std::vector<NpzEntry>& arrays, const std::string& context) {
  const h5::LibraryScope library;
  const std::string where = context + ":" + group_path(clip);
  const Handle lcpl = h5::check_handle(H5Pcreate(H5P_LINK_CREATE), kWrite, where, "cannot create a plist");
  h5::check(H5Pset_create_intermediate_group(lcpl.get(), 1), kWrite, where, "cannot set intermediate groups");
  h5::check(H5Pset_char_encoding(lcpl.get(), H5T_CSET_UTF8), kWrite, where, "cannot set UTF-8 names");
  const Handle gcpl = h5::check_handle(H5Pcreate(H5P_GROUP_CREATE), kWrite, where, "cannot create a plist");
  h5::check(H5Pset_obj_track_times(gcpl.get(), 0), kWrite, where, "cannot disable time stamps");
  const Handle dcpl = h5::check_handle(H5Pcreate(H5P_DATASET_CREATE), kWrite, where, "cannot create a plist");
  h5::check(H5Pset_obj_track_times(dcpl.get(), 0), kWrite, where, "cannot disable time stamps");
  const Handle group = h5::check_handle(H5Gcreate2(file, group_path(clip).c_str(), lcpl.get(), gcpl.get(), H5P_DEFAULT),
                                        kWrite, where, "cannot create the group (a clip name used twice?)");
  h5::write_string_attribute(group.get(), "layout", layout, kWrite, where);
  h5::write_string_attribute(group.get(), "source_file", source_file, kWrite, where);
  for (std::size_t m = 0; m < arrays.size(); ++m) {
    const NpzEntry& e = arrays[m];
    const NpyHeader& h = e.header;
    const std::string object = where + "/" + e.key;
    std::string scratch;
    const std::string* bytes = &npy_c_order_view(e.data, h, scratch);
    std::size_t utf8_size = 0;
    const auto n = static_cast<std::size_t>(h.elements());
    if (h.kind == 'U') {  // UCS-4 -> fixed-size UTF-8, each element null-padded to the longest
      const std::size_t chars = h.item_size / 4;
      std::vector<std::string> texts(n);
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t c = 0; c < chars; ++c) {
          const std::uint32_t code = ucs4_at(bytes->data() + i * h.item_size + 4 * c, h.big_endian);
          if (code == 0) break;
          append_utf8(texts[i], code);
        }
        utf8_size = std::max(utf8_size, texts[i].size());
      }
      utf8_size = std::max<std::size_t>(utf8_size, 1);
      std::string utf8(n * utf8_size, '\0');
      for (std::size_t i = 0; i < n; ++i) std::memcpy(utf8.data() + i * utf8_size, texts[i].data(), texts[i].size());
      scratch = std::move(utf8);
      bytes = &scratch;
    }
    const Handle type = file_type_of(h, utf8_size, object);
    std::vector<hsize_t> dims(h.shape.begin(), h.shape.end());
    const Handle space = h5::check_handle(dims.empty() ? H5Screate(H5S_SCALAR)
                                                       : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                                          kWrite, object, "cannot create a dataspace");
    const Handle dataset = h5::check_handle(H5Dcreate2(group.get(), e.key.c_str(), type.get(), space.get(), lcpl.get(), dcpl.get(),
                                                       H5P_DEFAULT),
                                            kWrite, object, "cannot create the dataset");
    if (n > 0)
      h5::check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes->data()), kWrite, object,
                "write failed");
    h5::write_string_attribute(dataset.get(), "npy_descr", h.descr, kWrite, object);
    int_attribute(dataset.get(), "npy_fortran_order", h.fortran_order ? 1 : 0, object);
    int_attribute(dataset.get(), "npz_compressed", e.compressed ? 1 : 0, object);
    int_attribute(dataset.get(), "npz_index", static_cast<long long>(m), object);
  }
}

bool has_npz_source(h5::Id file, const std::string& clip) {
  const h5::LibraryScope library;
  // every prefix must exist for H5Lexists not to fail
  std::string path;
  const std::string full = "source/npz/" + clip;
  std::size_t start = 0;
  while (start <= full.size()) {
    const std::size_t slash = full.find('/', start);
    path = full.substr(0, slash == std::string::npos ? full.size() : slash);
    if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0) {
      (void)h5::error_stack();
      return false;
    }
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  return true;
}

std::vector<NpzEntry> read_npz_source(h5::Id file, const std::string& clip, std::string* layout,
                                      const std::string& context) {
  const h5::LibraryScope library;
  const std::string where = context + ":" + group_path(clip);
  const Handle group = h5::check_handle(H5Gopen2(file, group_path(clip).c_str(), H5P_DEFAULT), kRead, where,
                                        "no such group: the clip was not imported from an .npz file");
  if (layout != nullptr) *layout = read_string_attr(group.get(), "layout", where);
  H5G_info_t info;
  h5::check(H5Gget_info(group.get(), &info), kRead, where, "cannot list the group");
  std::vector<std::pair<long long, NpzEntry>> found;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t length = H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (length < 0) h5::fail(kRead, where, "cannot read a link name");
    std::string name(static_cast<std::size_t>(length) + 1, '\0');
    H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size(), H5P_DEFAULT);
    name.resize(static_cast<std::size_t>(length));
    H5O_info_t object_info;
    h5::check(H5Oget_info_by_name(group.get(), name.c_str(), &object_info, H5P_DEFAULT), kRead, where + "/" + name,
              "cannot stat");
    if (object_info.type != H5O_TYPE_DATASET) continue;  // a sub-folder's clips
    const std::string object = where + "/" + name;
    const Handle dataset = h5::check_handle(H5Dopen2(group.get(), name.c_str(), H5P_DEFAULT), kRead, object, "cannot open");
    if (H5Aexists(dataset.get(), "npz_index") <= 0) continue;  // not one of ours
    NpzEntry e;
    e.key = name;
    const std::string descr = read_string_attr(dataset.get(), "npy_descr", object);
    if (!parse_npy_descr(descr, e.header)) throw Error(kRead, object + ": npy_descr '" + descr + "' is not a supported dtype");
    e.header.fortran_order = read_int_attribute(dataset.get(), "npy_fortran_order", object) != 0;
    e.compressed = read_int_attribute(dataset.get(), "npz_compressed", object) != 0;
    const long long index = read_int_attribute(dataset.get(), "npz_index", object);
    const Handle space = h5::check_handle(H5Dget_space(dataset.get()), kRead, object, "cannot read the dataspace");
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) h5::fail(kRead, object, "cannot read the rank");
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    e.header.shape.assign(dims.begin(), dims.end());
    const auto n = static_cast<std::size_t>(e.header.elements());
    const Handle type = h5::check_handle(H5Dget_type(dataset.get()), kRead, object, "cannot read the datatype");
    const std::size_t stored_size = H5Tget_size(type.get());
    if (e.header.kind != 'U' && stored_size != e.header.item_size)
      throw Error(kRead, object + ": element size " + std::to_string(stored_size) + " disagrees with npy_descr " + descr);
    std::string bytes(n * stored_size, '\0');
    if (n > 0)
      h5::check(H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()), kRead, object, "read failed");
    if (e.header.kind == 'U') {
      const std::size_t chars = e.header.item_size / 4;
      std::string ucs(n * e.header.item_size, '\0');
      for (std::size_t el = 0; el < n; ++el) {
        const std::vector<std::uint32_t> codes = decode_utf8(bytes.data() + el * stored_size, stored_size);
        for (std::size_t c = 0; c < std::min(chars, codes.size()); ++c)
          put_ucs4(ucs.data() + el * e.header.item_size + 4 * c, codes[c], e.header.big_endian);
      }
      bytes = std::move(ucs);
    }
    e.data = npy_from_c_order(bytes, e.header);
    found.emplace_back(index, std::move(e));
  }
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<NpzEntry> out;
  for (auto& f : found) out.push_back(std::move(f.second));
  return out;
}

}  // namespace declash::io
