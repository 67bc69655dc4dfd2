#pragma once
// Every array of an imported .npz file kept in the HDF5 output, so nothing is lost and `export smpl`
// can write the file back: /source/npz/<clip>/<key>, one dataset per key with the key's shape (C order)
// and an HDF5 type of the same kind, size and byte order (raw bytes, never converted; unicode strings
// as UTF-8, other dtypes opaque). Attributes: on each dataset `npy_descr` (the dtype as NumPy wrote it),
// `npy_fortran_order` and `npz_compressed` (0/1), `npz_index` (member order); on the clip's group
// `layout` and `source_file`. A repaired file carries /source unchanged (hdf5_writer copies it).

#include <string>
#include <vector>

#include "io/hdf5_handle.hpp"
#include "io/npz_writer.hpp"

namespace declash::io {

// Writes the clip's arrays (NpzEntry::data in its header's order) under /source/npz/<clip> of the open
// file; `context` is the output's name for errors (write_failed).
void write_npz_source(h5::Id file, const std::string& clip, const std::string& layout, const std::string& source_file,
                      const std::vector<NpzEntry>& arrays, const std::string& context);

// Whether the file has /source/npz/<clip>.
bool has_npz_source(h5::Id file, const std::string& clip);

// The arrays back, in member order, data in each header's own order; *layout from the group's
// attribute. Throws Error(bad_data) naming the dataset when one is missing or malformed.
std::vector<NpzEntry> read_npz_source(h5::Id file, const std::string& clip, std::string* layout,
                                      const std::string& context);

}  // namespace declash::io
