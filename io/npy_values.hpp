#pragma once
// Element access and memory order for .npy arrays held as raw bytes: float values of either byte order,
// and the C <-> Fortran order permutation (element size only, so any dtype's bits move unchanged).

#include <cstdint>
#include <string>

#include "io/npy_header.hpp"

namespace declash::io {

// Element i of a float array ('f', 4 or 8 bytes, either byte order) as a double.
double npy_float_at(const std::string& data, const NpyHeader& header, std::size_t i);
// Stores value as element i in the array's own dtype and byte order (float32: rounded once).
void npy_set_float(std::string& data, const NpyHeader& header, std::size_t i, double value);

// The bytes of a Fortran-order array rearranged into C order (a copy for C-order arrays), and back.
std::string npy_to_c_order(const std::string& data, const NpyHeader& header);
std::string npy_from_c_order(const std::string& data, const NpyHeader& header);

}  // namespace declash::io

namespace declash::io {
// Element i of any integer, bool or float array as a double (integers above 2^53 round).
double npy_number_at(const std::string& data, const NpyHeader& header, std::size_t i);
}  // namespace declash::io

namespace declash::io {
// The array's bytes in C order without a copy when they already are (`data` itself), else permuted into
// `scratch` (returned).
const std::string& npy_c_order_view(const std::string& data, const NpyHeader& header, std::string& scratch);
}  // namespace declash::io
