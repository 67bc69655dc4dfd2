#include "errors.hpp"

#include <CLI/CLI.hpp>

#include <stdexcept>

#include "io/error.hpp"

namespace py = pybind11;

namespace declash::python {
namespace {

// what Python raises for each kind; set once at import
PyObject* g_error = nullptr;
PyObject* g_usage = nullptr;
PyObject* g_data = nullptr;
PyObject* g_io = nullptr;
PyObject* g_internal = nullptr;

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct DataError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void raise(PyObject* type, const std::string& message, int exit_code) {
  py::object error = py::reinterpret_borrow<py::object>(type)(message);
  error.attr("exit_code") = exit_code;
  PyErr_SetObject(type, error.ptr());
}

PyObject* new_type(py::module_& module, const char* name, PyObject* bases, const char* doc) {
  PyObject* type = PyErr_NewExceptionWithDoc((std::string("declash.") + name).c_str(), doc, bases, nullptr);
  if (type == nullptr) throw py::error_already_set();
  module.add_object(name, py::handle(type));
  return type;
}

}  // namespace

void throw_usage_error(const std::string& message) { throw UsageError(message); }
void throw_data_error(const std::string& message) { throw DataError(message); }

void register_errors(py::module_& module) {
  g_error = new_type(module, "Error", PyExc_RuntimeError, "Base of every error declash raises; exit_code is the CLI's.");
  const py::tuple usage_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_usage = new_type(module, "UsageError", usage_bases.ptr(), "A bad argument or parameter (the CLI's exit code 64).");
  const py::tuple data_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
  g_data = new_type(module, "DataError", data_bases.ptr(),
                    "The input data is malformed or hostile (exit code 65); the message names file, dataset and index.");
  const py::tuple io_bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_OSError));
  g_io = new_type(module, "IOError", io_bases.ptr(),
                  "Input missing or unreadable (66), output cannot be created or exists (73), write failed (74).");
  g_internal = new_type(module, "InternalError", g_error, "A bug in declash (exit code 70), never bad input.");

  py::register_exception_translator([](std::exception_ptr pending) {
    try {
      if (pending) std::rethrow_exception(pending);
    } catch (const UsageError& e) {
      raise(g_usage, e.what(), 64);
    } catch (const DataError& e) {
      raise(g_data, e.what(), 65);
    } catch (const io::Error& e) {
      const int code = static_cast<int>(e.kind());
      raise(e.kind() == io::ErrorKind::bad_data ? g_data : g_io, e.what(), code);
    } catch (const CLI::Error& e) {
      // CLI11 names the flag; Python callers gave a keyword, so say it their way too
      raise(g_usage, e.what(), 64);
    } catch (const std::invalid_argument& e) {
      raise(g_usage, e.what(), 64);
    } catch (const std::bad_alloc&) {
      PyErr_SetString(PyExc_MemoryError, "declash: out of memory");
    } catch (const std::logic_error& e) {
      raise(g_internal, std::string("internal error: ") + e.what(), 70);
    }
  });
}

}  // namespace declash::python
