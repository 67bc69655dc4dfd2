// _declash: the compiled half of the declash Python package (python/declash/__init__.py is the other).

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "array_run.hpp"
#include "bindings.hpp"
#include "engine/frame_stats.hpp"
#include "errors.hpp"

namespace py = pybind11;

namespace declash::python {

void bind_arrays(py::module_& m) {
  m.def(
      "_check",
      [](const engine::SkeletonSpec& skeleton, const py::array& rotations, const py::object& root_translation,
         const py::object& clips, const std::string& quat_order, double fps, const py::kwargs& params) {
        return run_on_arrays(skeleton, rotations, root_translation, clips, quat_order, fps, RunKind::check, params);
      },
      py::arg("skeleton"), py::arg("rotations"), py::arg("root_translation") = py::none(), py::arg("clips") = py::none(),
      py::arg("quat_order") = "xyzw", py::arg("fps") = 30.0);
  // the same check through the file pipeline: for the tests that compare it with the direct path
  m.def(
      "_check_pipeline",
      [](const engine::SkeletonSpec& skeleton, const py::array& rotations, const py::object& root_translation,
         const py::object& clips, const std::string& quat_order, double fps, const py::kwargs& params) {
        return run_on_arrays(skeleton, rotations, root_translation, clips, quat_order, fps, RunKind::check, params,
                             ArrayPath::pipeline);
      },
      py::arg("skeleton"), py::arg("rotations"), py::arg("root_translation") = py::none(), py::arg("clips") = py::none(),
      py::arg("quat_order") = "xyzw", py::arg("fps") = 30.0);
  m.def(
      "_repair",
      [](const engine::SkeletonSpec& skeleton, const py::array& rotations, const py::object& root_translation,
         const py::object& clips, const std::string& quat_order, double fps, const py::kwargs& params) {
        return run_on_arrays(skeleton, rotations, root_translation, clips, quat_order, fps, RunKind::repair, params);
      },
      py::arg("skeleton"), py::arg("rotations"), py::arg("root_translation") = py::none(), py::arg("clips") = py::none(),
      py::arg("quat_order") = "xyzw", py::arg("fps") = 30.0);
  py::list names;
  for (int s = 0; s < engine::kFrameStatusCount; ++s) names.append(engine::status_name(static_cast<engine::FrameStatus>(s)));
  m.attr("STATUS_NAMES") = py::tuple(names);
}

}  // namespace declash::python

PYBIND11_MODULE(_declash, m) {
  m.doc() = "declash's compiled core; use the declash package";
  declash::python::register_errors(m);
  declash::python::bind_skeleton(m);
  declash::python::bind_arrays(m);
  declash::python::bind_files(m);
#ifdef DECLASH_VERSION
  m.attr("__version__") = DECLASH_VERSION;
#endif
}
