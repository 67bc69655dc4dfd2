#pragma once
// Writing NumPy .npz archives: a zip container (the few fixed records of PKWARE's APPNOTE, zip64 records
// when a member or the archive passes 4 GiB, or when forced), members stored or deflated by zlib, each a
// .npy header (io/npy_header) and the array's bytes. Same input, same bytes (fixed 1980-01-01 time stamps).

#include <string>
#include <vector>

#include "io/npy_header.hpp"

namespace declash::io {

struct NpzEntry {
  std::string key;       // member "<key>.npy"
  NpyHeader header;      // descr, fortran_order, shape
  std::string data;      // the array's bytes in that order, header.data_bytes() of them
  bool compressed = false;
};

struct NpzWriteOptions {
  bool force_zip64 = false;  // zip64 records even for small archives (as NumPy's own savez writes them)
};

// The archive's bytes. Throws io::Error(bad_data) when an entry's data size disagrees with its header.
std::string write_npz(const std::vector<NpzEntry>& entries, const NpzWriteOptions& options = {});

}  // namespace declash::io
