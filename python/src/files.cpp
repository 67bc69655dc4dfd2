// Whole files from Python: check_file and repair_file run exactly what `declash check` / `declash repair`
// run (cli/file_run.hpp), and open() reads a declash file's skeleton, clips, frames and statistics on
// demand. Every input is preflighted in a child process first (io/hdf5_preflight.hpp), so a file that
// crashes libhdf5 raises declash.DataError instead of killing the interpreter.

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>

#include "bindings.hpp"
#include "cli/file_run.hpp"
#include "cli/report.hpp"
#include "errors.hpp"
#include "gil_progress.hpp"
#include "io/error.hpp"
#include "io/hdf5_numeric.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/provenance.hpp"
#include "io/stats_reader.hpp"
#include "run_options.hpp"

namespace py = pybind11;

namespace declash::python {
namespace {

std::string run_file(RunKind kind, const std::string& input, const std::string& output, const std::string& report,
                     bool force, const py::object& progress, const py::kwargs& params) {
  cli::FileRun request;
  request.repair = kind == RunKind::repair;
  request.input = input;
  request.output = output;
  request.report = report;
  request.force = force;
  PythonRunOptions options = run_options_from_kwargs(params, kind);
  request.run = std::move(options.run);
  request.model = std::move(options.model);
  request.progress = gil_progress(progress);
  engine::RunSummary summary;
  {
    py::gil_scoped_release release;
    summary = cli::run_file(request);
  }
  return cli::format_json_summary(summary, {request.repair ? "repair" : "check", input, output});
}

py::array numpy_of(const io::NumericDataset& d) {
  const std::string format = std::string(1, d.kind) + std::to_string(d.item_bytes);
  std::vector<py::ssize_t> shape(d.shape.begin(), d.shape.end());
  py::array out(py::dtype(format), shape);
  std::memcpy(out.mutable_data(), d.data.data(), d.data.size());
  return out;
}

// An open declash file: the header is read once; frames and datasets when asked for.
class File {
 public:
  // A motion file (frames, maybe statistics), or a `check --frames-out` file (statistics only: no frames).
  explicit File(const std::string& path) : path_(path) {
    try {
      io::preflight_hdf5_input(path, io::PreflightScope::reader_and_copies);
    } catch (const io::Error& motion_error) {
      if (motion_error.kind() != io::ErrorKind::bad_data) throw;
      try {
        io::preflight_hdf5_input(path, io::PreflightScope::statistics);
      } catch (const io::Error&) {
        throw motion_error;  // neither: the motion reader's message says what is wrong
      }
      stats_header_ = io::read_stored_stats(path, io::FrameColumns::chunk_index).header;  // the header only
      if (stats_header_->num_frames >= 0) return;
    }
    reader_ = std::make_unique<io::Hdf5Reader>(path);
  }
  const std::string& path() const { return path_; }
  const engine::MotionHeader& header() const {
    if (stats_header_) return *stats_header_;
    return reader().header();
  }
  const io::Hdf5Reader& reader() const {
    if (stats_header_) throw std::invalid_argument(path_ + ": a statistics file (check --frames-out) has no frames");
    if (!reader_) throw std::invalid_argument(path_ + ": the file is closed");
    return *reader_;
  }
  void close() { reader_.reset(); }
  bool has_frames() const { return !stats_header_.has_value(); }

  py::tuple frames(std::int64_t start, std::optional<std::int64_t> stop, const std::string& quat_order) {
    const std::int64_t n = header().num_frames;
    const std::int64_t end = stop.value_or(n);
    if (start < 0 || end < start || end > n)
      throw_usage_error("frames: [" + std::to_string(start) + ", " + std::to_string(end) + ") is not within [0, " +
                        std::to_string(n) + ")");
    if (quat_order != "xyzw" && quat_order != "wxyz") throw_usage_error("quat_order must be \"xyzw\" or \"wxyz\"");
    engine::FrameBlock block;
    (void)reader();  // throws when closed or frameless
    reader_->read(start, end - start, block);
    const int joints = header().num_joints();
    py::array_t<float> rotations({static_cast<py::ssize_t>(end - start), static_cast<py::ssize_t>(joints), py::ssize_t{4}});
    float* q = rotations.mutable_data();
    const bool xyzw = quat_order == "xyzw";
    for (std::size_t i = 0; i < block.local_rotation.size(); i += 4)
      for (int c = 0; c < 4; ++c) q[i + static_cast<std::size_t>(xyzw ? (c + 3) % 4 : c)] = block.local_rotation[i + c];
    py::array_t<float> root({static_cast<py::ssize_t>(end - start), py::ssize_t{3}});
    std::copy(block.root_translation.begin(), block.root_translation.end(), root.mutable_data());
    return py::make_tuple(rotations, root);
  }

 private:
  std::string path_;
  std::unique_ptr<io::Hdf5Reader> reader_;
  std::optional<engine::MotionHeader> stats_header_;  // a statistics-only file
};

}  // namespace

void bind_files(py::module_& m) {
  m.def(
      "_check_file",
      [](const std::string& input, const std::optional<std::string>& frames_out, const std::optional<std::string>& report,
         bool force, const py::object& progress, const py::kwargs& params) {
        return run_file(RunKind::check, input, frames_out.value_or(""), report.value_or(""), force, progress, params);
      },
      py::arg("input"), py::arg("frames_out") = py::none(), py::arg("report") = py::none(), py::arg("force") = false,
      py::arg("progress") = py::none());
  m.def(
      "_repair_file",
      [](const std::string& input, const std::string& output, const std::optional<std::string>& report, bool force,
         const py::object& progress, const py::kwargs& params) {
        return run_file(RunKind::repair, input, output, report.value_or(""), force, progress, params);
      },
      py::arg("input"), py::arg("output"), py::arg("report") = py::none(), py::arg("force") = false,
      py::arg("progress") = py::none());

  py::class_<File>(m, "_File")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_property_readonly("path", &File::path)
      .def_property_readonly("skeleton", [](const File& f) { return f.header().skeleton; })
      .def_property_readonly("num_frames", [](const File& f) { return f.header().num_frames; })
      .def_property_readonly("has_frames", &File::has_frames)
      .def_property_readonly("quat_order", [](const File& f) { return io::quat_order_name(f.reader().quat_order()); })
      .def_property_readonly("clips",
                             [](const File& f) {
                               py::list clips;
                               for (const engine::ClipInfo& c : f.header().clips) {
                                 py::dict clip;
                                 clip["name"] = c.name;
                                 clip["start"] = c.start;
                                 clip["length"] = c.length;
                                 clip["fps"] = c.fps;
                                 clips.append(clip);
                               }
                               return clips;
                             })
      .def("frames", &File::frames, py::arg("start") = 0, py::arg("stop") = py::none(), py::arg("quat_order") = "xyzw")
      .def("dataset",
           [](const File& f, const std::string& name) { return numpy_of(io::read_numeric_dataset(f.path(), name)); },
           py::arg("name"))
      .def("list", [](const File& f, const std::string& group) { return io::list_group(f.path(), group); },
           py::arg("group") = "/")
      .def_property_readonly("provenance",
                             [](const File& f) {
                               py::dict out;
                               for (const io::ProvenanceAttribute& a : io::read_provenance(f.path()).attributes) {
                                 if (a.number) out[py::str(a.name)] = *a.number;
                                 else out[py::str(a.name)] = a.text;
                               }
                               return out;
                             })
      .def("close", &File::close);
}

}  // namespace declash::python
