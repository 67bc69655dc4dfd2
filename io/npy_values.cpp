#include "io/npy_values.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace declash::io {
namespace {

bool host_big_endian() {
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

// copies n bytes, reversed when the array's byte order is not the host's
void copy_ordered(char* out, const char* in, std::size_t n, bool big_endian) {
  if (big_endian == host_big_endian()) std::memcpy(out, in, n);
  else std::reverse_copy(in, in + n, out);
}

// src element at C index -> out, permuting between the two orders. to_c: src is Fortran order.
std::string permute(const std::string& data, const NpyHeader& header, bool to_c) {
  const std::size_t rank = header.shape.size();
  if (!header.fortran_order || rank < 2 || header.elements() == 0) return data;
  const std::size_t size = header.item_size;
  std::string out(data.size(), '\0');
  std::vector<std::int64_t> index(rank, 0);
  std::vector<std::int64_t> f_stride(rank, 1);
  for (std::size_t d = 1; d < rank; ++d) f_stride[d] = f_stride[d - 1] * header.shape[d - 1];
  const auto n = static_cast<std::size_t>(header.elements());
  for (std::size_t c = 0; c < n; ++c) {
    std::int64_t f = 0;
    for (std::size_t d = 0; d < rank; ++d) f += index[d] * f_stride[d];
    const std::size_t from = to_c ? static_cast<std::size_t>(f) : c, to = to_c ? c : static_cast<std::size_t>(f);
    std::memcpy(out.data() + to * size, data.data() + from * size, size);
    for (std::size_t d = rank; d-- > 0;) {  // next C index: last dimension fastest
      if (++index[d] < header.shape[d]) break;
      index[d] = 0;
    }
  }
  return out;
}

}  // namespace

double npy_float_at(const std::string& data, const NpyHeader& header, std::size_t i) {
  if (header.item_size == 4) {
    float v;
    copy_ordered(reinterpret_cast<char*>(&v), data.data() + 4 * i, 4, header.big_endian);
    return v;
  }
  double v;
  copy_ordered(reinterpret_cast<char*>(&v), data.data() + 8 * i, 8, header.big_endian);
  return v;
}

void npy_set_float(std::string& data, const NpyHeader& header, std::size_t i, double value) {
  if (header.item_size == 4) {
    const auto v = static_cast<float>(value);
    copy_ordered(data.data() + 4 * i, reinterpret_cast<const char*>(&v), 4, header.big_endian);
  } else {
    copy_ordered(data.data() + 8 * i, reinterpret_cast<const char*>(&value), 8, header.big_endian);
  }
}

std::string npy_to_c_order(const std::string& data, const NpyHeader& header) { return permute(data, header, true); }
std::string npy_from_c_order(const std::string& data, const NpyHeader& header) { return permute(data, header, false); }

}  // namespace declash::io

namespace declash::io {

double npy_number_at(const std::string& data, const NpyHeader& header, std::size_t i) {
  if (header.kind == 'f' && (header.item_size == 4 || header.item_size == 8)) return npy_float_at(data, header, i);
  unsigned char bytes[8] = {};
  const std::size_t n = header.item_size;
  if (n > 8 || (header.kind != 'i' && header.kind != 'u' && header.kind != 'b')) return std::nan("");
  const auto* p = reinterpret_cast<const unsigned char*>(data.data() + n * i);
  std::uint64_t u = 0;
  for (std::size_t b = 0; b < n; ++b) bytes[b] = p[header.big_endian ? n - 1 - b : b];  // least significant first
  for (std::size_t b = n; b-- > 0;) u = u << 8 | bytes[b];
  if (header.kind == 'i' && n < 8 && (u >> (8 * n - 1)) & 1) u |= ~std::uint64_t(0) << (8 * n);  // sign-extend
  return header.kind == 'i' ? static_cast<double>(static_cast<std::int64_t>(u)) : static_cast<double>(u);
}

}  // namespace declash::io

namespace declash::io {

const std::string& npy_c_order_view(const std::string& data, const NpyHeader& header, std::string& scratch) {
  if (!header.fortran_order || header.shape.size() < 2) return data;
  scratch = npy_to_c_order(data, header);
  return scratch;
}

}  // namespace declash::io
