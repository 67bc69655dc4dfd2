#pragma once
// Where the caller's numpy values are: base pointer, element type and byte strides, read without the GIL
// (nothing writes the arrays during a call). Shared by the pipeline path and the direct check.

#include <pybind11/numpy.h>

#include <cstdint>
#include <cstring>
#include <vector>

namespace declash::python {

struct ArrayView {
  const char* data = nullptr;
  bool is_double = false;
  std::vector<pybind11::ssize_t> strides;

  const char* address(pybind11::ssize_t a, pybind11::ssize_t b, pybind11::ssize_t c) const {
    return data + a * strides[0] + b * strides[1] + (strides.size() > 2 ? c * strides[2] : 0);
  }
  template <class T>
  static T load(const char* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  // the stored value, exactly
  double at(pybind11::ssize_t a, pybind11::ssize_t b, pybind11::ssize_t c = 0) const {
    const char* p = address(a, b, c);
    return is_double ? load<double>(p) : static_cast<double>(load<float>(p));
  }
  // float32 input keeps its bits (a NaN payload too); float64 is narrowed as libhdf5 narrows it
  float at_float(pybind11::ssize_t a, pybind11::ssize_t b, pybind11::ssize_t c) const {
    const char* p = address(a, b, c);
    return is_double ? static_cast<float>(load<double>(p)) : load<float>(p);
  }
};

// The caller's quaternion component c (0..3, in the engine's w, x, y, z) at its own position.
constexpr int source_component(bool xyzw, int c) { return xyzw ? (c + 3) % 4 : c; }

// True when a frame's quaternions are float32 and contiguous (any frame stride): one shuffle each.
inline bool contiguous_quaternions(const ArrayView& v) { return !v.is_double && v.strides[2] == 4 && v.strides[1] == 16; }

// True when frames of the view are already the engine's layout (float32, wxyz, quaternions of a frame
// contiguous), so the engine can read them where they are.
inline bool engine_layout(const ArrayView& v, bool xyzw, int joints) {
  return contiguous_quaternions(v) && !xyzw && v.strides[0] == 16 * joints;
}

namespace detail {
// One float32 quaternion of the caller's (16 contiguous bytes at in) as the engine's w, x, y, z into
// out; the component order is a constant, so the copy is one register shuffle (the element-wise copy
// compiles to scalar moves).
template <bool Xyzw>
inline void copy_quaternion(const char* in, float* out) {
#if defined(__GNUC__)
  typedef float Quat4 __attribute__((vector_size(16), aligned(4)));
  Quat4 c;
  std::memcpy(&c, in, sizeof c);
  if constexpr (Xyzw) {
#if defined(__clang__)
    c = __builtin_shufflevector(c, c, 3, 0, 1, 2);
#else
    typedef int Index4 __attribute__((vector_size(16)));
    c = __builtin_shuffle(c, Index4{3, 0, 1, 2});
#endif
  }
  std::memcpy(out, &c, sizeof c);
#else
  float c[4];
  std::memcpy(c, in, sizeof c);
  for (int k = 0; k < 4; ++k) out[k] = c[source_component(Xyzw, k)];
#endif
}

// float32 quaternions contiguous within a frame
template <bool Xyzw>
void convert_contiguous(const ArrayView& v, int joints, std::int64_t begin, std::int64_t count, float* q) {
  for (std::int64_t f = 0; f < count; ++f) {
    const char* frame = v.data + (begin + f) * v.strides[0];
    if constexpr (!Xyzw) {
      std::memcpy(q, frame, static_cast<std::size_t>(joints) * 16);
      q += joints * 4;
      continue;
    }
    for (int j = 0; j < joints; ++j, q += 4) copy_quaternion<true>(frame + j * 16, q);
  }
}
}  // namespace detail

// Frames [begin, begin + count) of a [N, J, 4] view as the engine's float32 wxyz AoS, into out
// (count * J * 4 floats). float64 is narrowed as libhdf5 narrows it (static_cast).
inline void convert_frames(const ArrayView& v, bool xyzw, int joints, std::int64_t begin, std::int64_t count, float* out) {
  if (contiguous_quaternions(v)) {
    if (xyzw) detail::convert_contiguous<true>(v, joints, begin, count, out);
    else detail::convert_contiguous<false>(v, joints, begin, count, out);
    return;
  }
  float* q = out;
  for (std::int64_t f = 0; f < count; ++f)
    for (int j = 0; j < joints; ++j)
      for (int c = 0; c < 4; ++c) *q++ = v.at_float(begin + f, j, source_component(xyzw, c));
}

}  // namespace declash::python
