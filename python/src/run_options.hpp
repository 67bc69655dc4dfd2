#pragma once
// Keyword arguments to the CLI's RunOptions, through the CLI's own option definitions
// (cli/common_options.hpp): rho=0.05 is parsed as `--rho 0.05`, so names, defaults, bounds and
// messages are the command line's. A trailing underscore is dropped (lambda_ for --lambda, a Python
// keyword), other underscores become dashes; True is a bare flag, False and None leave a setting at its
// default. Unknown names and bad values raise declash.UsageError.

#include <pybind11/pybind11.h>

#include "cli/common_options.hpp"
#include "cli/model_options.hpp"

namespace declash::python {

enum class RunKind { check, repair };

struct PythonRunOptions {
  cli::RunOptions run;
  cli::ModelOptions model;  // shapes, shape_scale, pairs, exclude_pair, include_pair, keep_rest_overlaps
};

// Python's default log level is "warn" (warnings, e.g. a capped thread count, but no progress lines).
// A list value repeats the flag (exclude_pair=["A B", "C D"]).
PythonRunOptions run_options_from_kwargs(const pybind11::kwargs& kwargs, RunKind kind);

}  // namespace declash::python
