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

// libhdf5 from several threads: the pipeline's read and write stages call it at the same time. A
// thread-safe build (H5is_library_threadsafe, asked once, at the first call) serialises its own API;
// for a build that is not, every libhdf5 call of io/ runs under one process-wide lock, taken by each
// public entry point (LibraryScope) and by Handle::close. DECLASH_HDF5_LOCK=1 in the environment
// forces the lock on for a thread-safe build too (how the tests walk the locked path).
bool library_calls_serialised();

// Holds the process-wide libhdf5 lock for its lifetime when calls are serialised, else does nothing.
// Recursive: entry points nest (a writer's constructor reads through the reader's helpers).
class LibraryLock {
 public:
  LibraryLock();
  ~LibraryLock();
  LibraryLock(const LibraryLock&) = delete;
  LibraryLock& operator=(const LibraryLock&) = delete;

 private:
  bool locked_ = false;
};

// Whether this thread may call libhdf5 now: it holds the lock, or calls are not serialised. check()
// asserts it, so a run with the lock forced on finds any entry point that forgot its LibraryScope.
bool library_lock_held();

// Turns off HDF5's automatic error printing on this thread for the guard's lifetime, restoring the
// previous handler afterwards. HDF5's error stack is per thread. Part of LibraryScope.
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

// What every public entry point of io/ that calls libhdf5 holds: the library lock (when calls are
// serialised), then a silenced error printer.
class LibraryScope {
 public:
  LibraryScope() = default;
  LibraryScope(const LibraryScope&) = delete;
  LibraryScope& operator=(const LibraryScope&) = delete;

 private:
  LibraryLock lock_;
  ErrorPrinterGuard quiet_;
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
