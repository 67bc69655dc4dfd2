// declash.Skeleton: the engine's SkeletonSpec (names, parents, rest offsets, optional sphere radii),
// from arrays, from a declash file or from a built-in preset.

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "datasets/motion_model.hpp"
#include "errors.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"

namespace py = pybind11;

namespace declash::python {
namespace {

engine::SkeletonSpec make_skeleton(std::vector<std::string> names, std::vector<std::int32_t> parents,
                                   const py::array_t<double, py::array::c_style | py::array::forcecast>& offsets,
                                   const py::object& sphere_radius) {
  engine::SkeletonSpec spec;
  spec.joint_name = std::move(names);
  spec.joint_parent = std::move(parents);
  if (offsets.ndim() != 2 || offsets.shape(1) != 3)
    throw_usage_error("offsets must have shape [joints, 3] (meters)");
  for (py::ssize_t i = 0; i < offsets.size(); ++i) spec.joint_offset.push_back(static_cast<float>(offsets.data()[i]));
  if (!sphere_radius.is_none()) {
    const auto radius = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(sphere_radius);
    if (!radius || radius.ndim() != 1) throw_usage_error("sphere_radius must be a 1-D array of meters, one per joint");
    for (py::ssize_t i = 0; i < radius.size(); ++i) spec.joint_radius.push_back(static_cast<float>(radius.data()[i]));
  }
  const std::string problem = engine::validate_skeleton(spec);
  if (!problem.empty()) throw_data_error("skeleton: " + problem);
  return spec;
}

py::array_t<float> offsets_of(const engine::SkeletonSpec& s) {
  py::array_t<float> out({static_cast<py::ssize_t>(s.joint_parent.size()), py::ssize_t{3}});
  std::copy(s.joint_offset.begin(), s.joint_offset.end(), out.mutable_data());
  return out;
}

}  // namespace

engine::SkeletonSpec skeleton_from_file(const std::string& path) {
  io::preflight_hdf5_input(path, io::PreflightScope::reader);
  const io::Hdf5Reader reader(path);
  return reader.header().skeleton;
}

void bind_skeleton(py::module_& m) {
  py::class_<engine::SkeletonSpec>(m, "Skeleton", R"(A kinematic tree: joints as spheres, bones as capsules.

Skeleton(names, parents, offsets, sphere_radius=None)
  names:  joint names, [J]
  parents: parent index of each joint, -1 for the root (joint 0); parents come before children
  offsets: [J, 3] rest local translations in meters (joint 0's is the root's rest offset)
  sphere_radius: [J] explicit sphere radii in meters, or None for the rho rule (r = rho * |offset|)
Raises declash.DataError when the arrays do not make a valid tree.)")
      .def(py::init(&make_skeleton), py::arg("names"), py::arg("parents"), py::arg("offsets"),
           py::arg("sphere_radius") = py::none())
      .def_static(
          "from_file",
          [](const py::object& path) {
            return skeleton_from_file(py::module_::import("os").attr("fspath")(path).cast<std::string>());
          },
          py::arg("path"),
                  "The skeleton of a declash.motion HDF5 file (checked in a child process first: a hostile file raises).")
      .def_static(
          "preset",
          [](const std::string& name) {
            if (name == "smpl24") return datasets::skeleton_spec(datasets::SkeletonKind::smpl24);
            if (name == "robot") return datasets::skeleton_spec(datasets::SkeletonKind::robot);
            throw_usage_error("unknown preset \"" + name + "\" (known: smpl24, robot)");
          },
          py::arg("name"), "A built-in skeleton: \"smpl24\" (SMPL's 24-joint body) or \"robot\" (an H1-like humanoid).")
      .def_property_readonly("names", [](const engine::SkeletonSpec& s) { return s.joint_name; })
      .def_property_readonly("parents", [](const engine::SkeletonSpec& s) {
        return py::array_t<std::int32_t>(static_cast<py::ssize_t>(s.joint_parent.size()), s.joint_parent.data());
      })
      .def_property_readonly("offsets", &offsets_of)
      .def_property_readonly("sphere_radius", [](const engine::SkeletonSpec& s) -> py::object {
        if (s.joint_radius.empty()) return py::none();
        return py::array_t<float>(static_cast<py::ssize_t>(s.joint_radius.size()), s.joint_radius.data());
      })
      .def_property_readonly("num_joints", [](const engine::SkeletonSpec& s) { return s.joint_parent.size(); })
      .def("__len__", [](const engine::SkeletonSpec& s) { return s.joint_parent.size(); })
      .def("__repr__", [](const engine::SkeletonSpec& s) {
        return "<declash.Skeleton of " + std::to_string(s.joint_parent.size()) + " joints, root " +
               (s.joint_name.empty() ? std::string("?") : s.joint_name[0]) + ">";
      });
}

}  // namespace declash::python
