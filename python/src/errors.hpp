#pragma once
// declash's exceptions in Python, one per CLI exit code class, each carrying `exit_code`:
//   declash.Error        base (RuntimeError)
//   declash.UsageError   64: a bad argument or parameter (also a ValueError)
//   declash.DataError    65: the input data is malformed (also a ValueError)
//   declash.IOError      66 / 73 / 74: input missing, output cannot be created, write failed (an OSError)
//   declash.InternalError 70: a bug in declash, never bad input
// C++ exceptions thrown under a binding are translated here (io::Error by its kind, CLI11's parse and
// validation errors as usage errors, std::invalid_argument as a usage error).

#include <pybind11/pybind11.h>

#include <string>

namespace declash::python {

void register_errors(pybind11::module_& module);

// Raise one of them from binding code (e.g. a wrong array shape).
[[noreturn]] void throw_usage_error(const std::string& message);
[[noreturn]] void throw_data_error(const std::string& message);

}  // namespace declash::python
