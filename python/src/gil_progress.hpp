#pragma once
// Progress callbacks for a run with the GIL released: each takes the GIL briefly, lets Python handle
// pending signals (Ctrl-C raises KeyboardInterrupt, which cancels the run) and calls the user's
// callback, if any. Called from the pipeline's serial writer stage, once per shard.

#include <pybind11/pybind11.h>

#include <cstdint>
#include <functional>

namespace declash::python {

// user_callback: a callable or None, kept alive by the caller for the run. Held as a borrowed pointer so
// that copying the std::function without the GIL touches no reference count.
inline std::function<void(std::int64_t, std::int64_t)> gil_progress(const pybind11::object& user_callback) {
  PyObject* callback = user_callback.is_none() ? nullptr : user_callback.ptr();
  return [callback](std::int64_t done, std::int64_t total) {
    pybind11::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
    if (callback != nullptr) pybind11::handle{callback}(done, total);
  };
}

}  // namespace declash::python
