#include "io/hdf5_metadata_walk.hpp"

#include <hdf5.h>

#include <algorithm>
#include <string>
#include <vector>

#include "io/hdf5_handle.hpp"
#include "io/hdf5_reader_impl.hpp"

namespace declash::io {
namespace {

using h5::Handle;

// bytes read per H5Dread of a copied dataset, so that a large one never needs one large buffer
constexpr std::size_t kSlabBytes = std::size_t{16} << 20;

// groups a derived file regenerates instead of copying (io/hdf5_writer.cpp)
bool is_regenerated(const std::string& name) {
  for (const char* group : {"stats", "masks", "provenance"}) {
    const std::string prefix(group);
    if (name == prefix || name.rfind(prefix + "/", 0) == 0) return true;
  }
  return name == "frames/local_rotation" || name == "frames/root_translation";
}

struct VisitedObject {
  std::string name;
  H5O_type_t type;
};

// every object reachable by hard links, each once (libhdf5 tracks cycles), "." for the root
std::vector<VisitedObject> visit_objects(hid_t file) {
  std::vector<VisitedObject> objects;
  auto collect = [](hid_t, const char* name, const H5O_info_t* info, void* data) noexcept -> herr_t {
    try {
      static_cast<std::vector<VisitedObject>*>(data)->push_back({name, info->type});
      return 0;
    } catch (...) {
      return -1;
    }
  };
  (void)H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, collect, &objects, H5O_INFO_BASIC);
  return objects;
}

// reads `points` elements of `memory_type` selected by `file_space` (or a whole attribute when
// dataset < 0), then frees what libhdf5 allocated for variable-length parts
void read_and_reclaim(hid_t dataset, hid_t attribute, hid_t memory_type, hid_t memory_space, hid_t file_space,
                      std::size_t points) {
  std::vector<unsigned char> buffer(H5Tget_size(memory_type) * std::max<std::size_t>(points, 1));
  const herr_t read = dataset >= 0 ? H5Dread(dataset, memory_type, memory_space, file_space, H5P_DEFAULT, buffer.data())
                                   : H5Aread(attribute, memory_type, buffer.data());
  if (read >= 0 && (H5Tdetect_class(memory_type, H5T_VLEN) > 0 || H5Tis_variable_str(memory_type) > 0))
    H5Dvlen_reclaim(memory_type, memory_space, H5P_DEFAULT, buffer.data());
}

void read_attributes(hid_t object) {
  H5O_info_t info;
  if (H5Oget_info2(object, &info, H5O_INFO_NUM_ATTRS) < 0) return;
  for (hsize_t i = 0; i < info.num_attrs; ++i) {
    const Handle attribute(H5Aopen_by_idx(object, ".", H5_INDEX_NAME, H5_ITER_INC, i, H5P_DEFAULT, H5P_DEFAULT));
    if (!attribute.valid()) continue;
    const Handle type(H5Aget_type(attribute.get()));
    const Handle space(H5Aget_space(attribute.get()));
    if (!type.valid() || !space.valid()) continue;
    const Handle memory_type(H5Tget_native_type(type.get(), H5T_DIR_DEFAULT));
    const hssize_t points = H5Sget_simple_extent_npoints(space.get());
    if (!memory_type.valid() || points < 0) continue;
    read_and_reclaim(-1, attribute.get(), memory_type.get(), space.get(), H5S_ALL, static_cast<std::size_t>(points));
  }
}

// the values of soft and external links, which a derived file copies as links
void read_link_values(hid_t group) {
  hsize_t index = 0;
  auto read_value = [](hid_t g, const char* name, const H5L_info_t* info, void*) noexcept -> herr_t {
    if (info->type == H5L_TYPE_HARD) return 0;
    try {
      std::vector<char> value(info->u.val_size + 1, '\0');
      (void)H5Lget_val(g, name, value.data(), value.size(), H5P_DEFAULT);
    } catch (...) {
    }
    return 0;
  };
  (void)H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &index, read_value, nullptr);
}

// a dataset's contents, in slabs along its first dimension
void read_contents(hid_t dataset) {
  const Handle type(H5Dget_type(dataset));
  const Handle space(H5Dget_space(dataset));
  if (!type.valid() || !space.valid()) return;
  const Handle memory_type(H5Tget_native_type(type.get(), H5T_DIR_DEFAULT));
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (!memory_type.valid() || rank < 0) return;
  if (rank == 0) {
    read_and_reclaim(dataset, -1, memory_type.get(), space.get(), H5S_ALL, 1);
    return;
  }
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  std::size_t row_bytes = H5Tget_size(memory_type.get());
  for (std::size_t i = 1; i < dims.size(); ++i) row_bytes *= static_cast<std::size_t>(dims[i]);
  if (row_bytes == 0) return;
  const hsize_t rows_per_slab = std::max<hsize_t>(1, kSlabBytes / row_bytes);
  for (hsize_t first = 0; first < dims[0]; first += rows_per_slab) {
    std::vector<hsize_t> start(dims.size(), 0), extent = dims;
    start[0] = first;
    extent[0] = std::min(rows_per_slab, dims[0] - first);
    const Handle file_space(H5Scopy(space.get()));
    const Handle memory_space(H5Screate_simple(rank, extent.data(), nullptr));
    if (!file_space.valid() || !memory_space.valid() ||
        H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, extent.data(), nullptr) < 0)
      return;
    std::size_t points = 1;
    for (const hsize_t e : extent) points *= static_cast<std::size_t>(e);
    read_and_reclaim(dataset, -1, memory_type.get(), memory_space.get(), file_space.get(), points);
  }
}

void walk_copied_objects(hid_t file) {
  for (const VisitedObject& object : visit_objects(file)) {
    if (object.name != "." && is_regenerated(object.name)) continue;
    const Handle opened(H5Oopen(file, object.name.c_str(), H5P_DEFAULT));
    if (!opened.valid()) continue;
    read_attributes(opened.get());
    if (object.type == H5O_TYPE_GROUP) read_link_values(opened.get());
    if (object.type == H5O_TYPE_DATASET) read_contents(opened.get());
  }
  // the frame datasets are recreated, not copied, but their attributes are
  for (const char* name : {"frames/local_rotation", "frames/root_translation"}) {
    const Handle opened(H5Oopen(file, name, H5P_DEFAULT));
    if (opened.valid()) read_attributes(opened.get());
  }
}

// H5Dget_num_chunks iterates the whole chunk index, so every index node is parsed here
void walk_chunk_index(hid_t dataset) {
  const Handle dcpl(H5Dget_create_plist(dataset));
  if (!dcpl.valid() || H5Pget_layout(dcpl.get()) != H5D_CHUNKED) return;
  const Handle space(H5Dget_space(dataset));
  hsize_t chunks = 0;
  if (space.valid()) (void)H5Dget_num_chunks(dataset, space.get(), &chunks);
}

}  // namespace

void walk_input_metadata(Hdf5Reader& reader, bool include_copied_objects) {
  const h5::LibraryScope scope;  // the lock (when calls are serialised) and a silenced printer
  const Hdf5Reader::Impl& impl = reader.impl();
  walk_chunk_index(impl.rotation.get());
  walk_chunk_index(impl.translation.get());
  const std::int64_t frames = reader.header().num_frames;
  engine::FrameBlock block;
  for (const std::int64_t f : {std::int64_t{0}, frames - 1})
    if (f >= 0) reader.read(f, 1, block);
  if (include_copied_objects) walk_copied_objects(impl.file.get());
  (void)h5::error_stack();  // drop what the ignored failures left
}

}  // namespace declash::io
