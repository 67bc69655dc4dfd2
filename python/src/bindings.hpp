#pragma once
// The pieces of the _declash module, each bound in its own file and registered by module.cpp.

#include <pybind11/pybind11.h>

#include <string>

#include "engine/skeleton.hpp"

namespace declash::python {

void bind_skeleton(pybind11::module_& m);   // skeleton.cpp
void bind_arrays(pybind11::module_& m);     // module.cpp: check, repair on arrays
void bind_files(pybind11::module_& m);      // files.cpp: check_file, repair_file, open

engine::SkeletonSpec skeleton_from_file(const std::string& path);

}  // namespace declash::python
