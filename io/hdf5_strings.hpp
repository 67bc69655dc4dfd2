#pragma once
// Strings in HDF5 files as h5py writes them (variable-length UTF-8, DESIGN §2) and as other tools
// write them (fixed-length, null- or space-padded, ASCII or UTF-8): reading accepts both, writing always
// produces variable-length UTF-8 so every reader sees the same bytes.

#include <string>
#include <vector>

#include "io/hdf5_handle.hpp"

namespace declash::io::h5 {

// True if the datatype is an HDF5 string (fixed- or variable-length).
bool is_string_type(Id type);

// Every element of a string dataset, in row-major order (any shape, scalar = one element).
// Precondition: the dataset's type is a string type. Fixed-length values lose their padding.
std::vector<std::string> read_string_dataset(Id dataset, ErrorKind kind, const std::string& context);
// The same for an attribute.
std::vector<std::string> read_string_attribute(Id attribute, ErrorKind kind, const std::string& context);

// A new variable-length UTF-8 string datatype (caller owns it).
Handle utf8_string_type(ErrorKind kind, const std::string& context);

// Creates parent/name as a one-dimensional variable-length UTF-8 string dataset [values.size()] with
// the dataset creation property list dcpl (which carries the time tracking setting).
void write_string_dataset(Id parent, const std::string& name, const std::vector<std::string>& values, Id dcpl,
                          ErrorKind kind, const std::string& context);
// Scalar variable-length UTF-8 string attribute on object.
void write_string_attribute(Id object, const std::string& name, const std::string& value, ErrorKind kind,
                            const std::string& context);
// One-dimensional variable-length UTF-8 string array attribute on object.
void write_string_array_attribute(Id object, const std::string& name, const std::vector<std::string>& values,
                                  ErrorKind kind, const std::string& context);

}  // namespace declash::io::h5
