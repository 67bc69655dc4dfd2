#pragma once
// The one exception io/ throws: a message naming the file, the dataset and the index, and the kind,
// which cli/ maps to a sysexits code.

#include <stdexcept>
#include <string>

namespace declash::io {

enum class ErrorKind {
  bad_data = 65,       // EX_DATAERR: the input is malformed (wrong shape, NaN, not a tree, bad BVH, ...)
  missing_input = 66,  // EX_NOINPUT: the input does not exist or cannot be opened or read
  cannot_create = 73,  // EX_CANTCREAT: the output cannot be created
  write_failed = 74,   // EX_IOERR: writing the output failed (disk full, file size limit, ...)
};

class Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  ErrorKind kind() const { return kind_; }

 private:
  ErrorKind kind_;
};

}  // namespace declash::io
