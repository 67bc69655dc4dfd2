#pragma once
// Reading NumPy .npz archives (np.savez: stored members, np.savez_compressed: deflated; zip64 included).
// libzip, a maintained zip library, opens and lists the archive and checks the central directory against
// each local header (ZIP_CHECKCONS). A whole member is then read without libzip's stream when its place
// is known (io/zip_directory, every field agreeing with libzip's listing): stored bytes with one pread
// into the caller's buffer, deflated ones inflated in one libdeflate call; the CRC-32 (libdeflate's) is
// checked either way. Other members, and the headers of deflated ones, go through libzip (which checks
// the CRC and inflates with zlib). Each member "<key>.npy" is one array; its .npy header is parsed by
// io/npy_header. Nothing is unpickled.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "io/npy_header.hpp"

namespace declash::io {

// One array as the file stores it: the header and its data bytes in file order (Fortran order when
// header.fortran_order) and byte order.
struct NpyArray {
  NpyHeader header;
  std::string data;
};

struct NpzMember {
  std::string key;          // member name without ".npy"
  std::uint64_t size = 0;   // uncompressed bytes (header + data)
  bool compressed = false;  // deflated (np.savez_compressed), else stored
};

class NpzReader {
 public:
  // Throws Error(missing_input) when the file cannot be opened, Error(bad_data) when it is not a valid
  // zip archive (truncated, inconsistent headers) or holds a member that is not a .npy array.
  static NpzReader open_file(const std::string& path);
  // An archive in memory (the fuzzer); `name` is used in messages.
  static NpzReader open_memory(std::string bytes, const std::string& name);
  NpzReader(NpzReader&&) noexcept;
  NpzReader& operator=(NpzReader&&) noexcept;
  ~NpzReader();

  const std::string& name() const;
  const std::vector<NpzMember>& members() const;
  // index into members(), or -1
  int find(const std::string& key) const;
  // Only the .npy header of a member: inflates no more than the header's bytes.
  NpyHeader header(int member) const;
  // The whole member, checked: header, data size equal to the header's shape and dtype, CRC-32.
  NpyArray read(int member) const;
  // The same with the data into `data` (its capacity reused: no allocation once it has held as much).
  NpyHeader read_into(int member, std::string& data) const;
  // Whether read() takes the member without libzip's stream (its place agreed with libzip's listing).
  bool reads_directly(int member) const;

 private:
  struct Impl;
  explicit NpzReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace declash::io
