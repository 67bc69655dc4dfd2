#include "run_options.hpp"

#include <string>
#include <vector>

namespace py = pybind11;

namespace declash::python {

PythonRunOptions run_options_from_kwargs(const py::kwargs& kwargs, RunKind kind) {
  PythonRunOptions result;
  cli::RunOptions& options = result.run;
  CLI::App app("declash");
  cli::add_model_options(app, options.params, options.checks);
  cli::add_shape_options(app, result.model, options.checks);
  cli::add_repair_options(app, options, kind == RunKind::check);
  cli::add_logging_options(app, options);

  std::vector<std::string> args = {"declash"};
  bool log_level_given = false;
  for (const auto& [key, value] : kwargs) {
    std::string name = py::cast<std::string>(key);
    if (!name.empty() && name.back() == '_') name.pop_back();
    for (char& c : name)
      if (c == '_') c = '-';
    if (name == "log-level" || name == "quiet") log_level_given = true;
    if (value.is_none()) continue;
    if (py::isinstance<py::bool_>(value)) {
      if (value.cast<bool>()) args.push_back("--" + name);
      continue;
    }
    if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
      for (const py::handle item : value) {
        args.push_back("--" + name);
        args.push_back(py::str(item).cast<std::string>());
      }
      continue;
    }
    args.push_back("--" + name);
    // repr gives the shortest decimal that reads back to the same double, as the CLI prints numbers
    args.push_back(py::isinstance<py::str>(value) ? value.cast<std::string>() : py::repr(value).cast<std::string>());
  }
  if (!log_level_given) {
    args.push_back("--log-level");
    args.push_back("warn");
  }
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  app.parse(static_cast<int>(argv.size()), argv.data());  // CLI::ParseError -> declash.UsageError
  cli::apply_run_options(options);                         // bounds, method, verbosity, thread cap
  return result;
}

}  // namespace declash::python
