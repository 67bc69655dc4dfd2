#pragma once
// Copying objects and attributes between HDF5 files unchanged, for a derived file that must keep
// everything of its input it does not regenerate (DESIGN §3, "nothing lost"). Failures throw
// io::Error(write_failed) with the context and HDF5's error stack.

#include <string>
#include <vector>

#include "io/hdf5_handle.hpp"

namespace declash::io::h5 {

// Names of every link in a group, in increasing name order.
std::vector<std::string> link_names(Id group, const std::string& context);

// Copies every attribute of source onto target with its type, shape and value (variable-length data
// included). Object references inside attributes are copied as bytes and do not follow the objects.
void copy_attributes(Id source, Id target, const std::string& context);

// Copies link `name` of source_group into target_group: the object behind a hard link by H5Ocopy
// (recursively, with its attributes), soft and external links as links.
void copy_link(Id source_group, Id target_group, const std::string& name, const std::string& context);

}  // namespace declash::io::h5
