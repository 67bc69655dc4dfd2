#pragma once
// RAII ownership of HDF5 identifiers and the error plumbing every HDF5 call in io/ goes through
// (after HighFive): a failed call throws io::Error with the caller's context ("walk.h5:/frames/...")
// followed by HDF5's own error stack, and a guard keeps HDF5 from printing that stack to stderr.
// The HDF5 headers stay in the .cpp files: an identifier is held as its integer value (hid_t is
// int64_t since HDF5 1.10, checked by a static_assert in hdf5_handle.cpp).

#include <cstdint>
#include <string>

#include "io/error.hpp"

namespace declash::io::h5 {

using Id = std::int64_t;  // hid_t

// Owns one HDF5 identifier of any kind (file, group, dataset, dataspace, datatype, attribute, property
// list) and closes it with the matching H5?close. Never wrap a library constant such as H5T_NATIVE_FLOAT.
class Handle {
 public:
  Handle() = default;
  explicit Handle(Id id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : id_(other.id_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  Id get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now; returns false if HDF5 reported an error while closing (a file's final flush).
  bool close();
  void reset() { (void)close(); }

 private:
  Id id_ = -1;
};

// Turns off HDF5's automatic error printing on this thread for the guard's lifetime, restoring the
// previous handler afterwards. HDF5's error stack is per thread, so every public entry point of io/
// that calls HDF5 holds one.
class ErrorPrinterGuard {
 public:
  ErrorPrinterGuard();
  ~ErrorPrinterGuard();
  ErrorPrinterGuard(const ErrorPrinterGuard&) = delete;
  ErrorPrinterGuard& operator=(const ErrorPrinterGuard&) = delete;

 private:
  void* saved_func_ = nullptr;
  void* saved_data_ = nullptr;
};

// The calling thread's current HDF5 error stack as one line, innermost cause last, e.g.
// " [HDF5: H5Fopen(): unable to open file; H5F__super_read(): file signature not found]"; empty when
// the stack is empty. Clears the stack.
std::string error_stack();

// Throws io::Error(kind, context + ": " + what + error_stack()).
[[noreturn]] void fail(ErrorKind kind, const std::string& context, const std::string& what);

// Returns id, or throws as fail() does when it is negative (HDF5's failure value).
Id check(Id id, ErrorKind kind, const std::string& context, const char* what);
inline Handle check_handle(Id id, ErrorKind kind, const std::string& context, const char* what) {
  return Handle(check(id, kind, context, what));
}
// herr_t / htri_t results: returns value, or throws when it is negative.
int check(int value, ErrorKind kind, const std::string& context, const char* what);

}  // namespace declash::io::h5
