#pragma once
// The .npy array header (NumPy's format, versions 1.0, 2.0 and 3.0): parsed from and formatted to bytes.
// Only plain dtypes are accepted (floats, integers, bools, byte and unicode strings, complex); an object
// ('O', pickled) or structured dtype is refused, never unpickled.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace declash::io {

struct NpyHeader {
  std::string descr;             // as written, e.g. "<f4", ">f8", "|u1", "<U8"
  char kind = 'f';               // 'f' float, 'i' signed, 'u' unsigned, 'b' bool, 'U' unicode, 'S' bytes, 'c' complex
  bool big_endian = false;       // byte order of multi-byte elements ('|' and '=' are treated as little)
  std::size_t item_size = 0;     // bytes per element ('U': 4 bytes per character)
  bool fortran_order = false;
  std::vector<std::int64_t> shape;  // empty for a 0-d array
  int version = 1;               // 1, 2 or 3
  std::size_t data_offset = 0;   // bytes of magic + header: where the data start

  std::int64_t elements() const;
  std::uint64_t data_bytes() const { return static_cast<std::uint64_t>(elements()) * item_size; }
  std::string shape_text() const;  // "[2558, 72]"
};

// Parses the header at the start of `bytes` (at least the whole header). Throws io::Error(bad_data)
// with `where` ("clip.npz:poses") and what is wrong. Also refuses sizes whose product overflows.
NpyHeader parse_npy_header(std::string_view bytes, const std::string& where);

// How many leading bytes parse_npy_header needs: 0 when `prefix` is too short to tell yet.
std::size_t npy_header_length(std::string_view prefix);

// The header NumPy writes for these fields (version 1.0 unless the header needs 2.0), padded so the
// data start on a multiple of 64 bytes; header.version and data_offset are ignored.
std::string format_npy_header(const NpyHeader& header);

// A descr ("<f8") into kind, byte order and item size; false when it is not a plain supported dtype.
bool parse_npy_descr(const std::string& descr, NpyHeader& out);

}  // namespace declash::io
