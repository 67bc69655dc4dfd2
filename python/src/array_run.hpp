#pragma once
// declash.check / declash.repair on arrays the caller holds: a FrameSource that reads the caller's
// quaternions where they are (any strides, float32 or float64, xyzw or wxyz) one shard at a time, and a
// sink that writes the per-frame statistics and the repaired quaternions straight into numpy arrays.
// check runs BatchEngine::check directly (array_check.hpp), repair the pipeline.
// The engine and its pipeline are the CLI's, with the same parameters, so results are the same bits.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "engine/skeleton.hpp"
#include "run_options.hpp"

namespace declash::python {

// direct: check goes straight to the engine (array_check.hpp); pipeline: through the file pipeline, as
// repair always does (kept for check so that tests can compare the two).
enum class ArrayPath { direct, pipeline };

// rotations [N, J, 4]; root_translation [N, 3] or None (zeros: the energy does not depend on it);
// clips None (one clip), a list of frame counts, or of (name, frame count) pairs summing to N.
// Returns a dict of numpy arrays and the summary (see declash/__init__.py for the Python-side result).
pybind11::dict run_on_arrays(const engine::SkeletonSpec& skeleton, const pybind11::array& rotations,
                             const pybind11::object& root_translation, const pybind11::object& clips,
                             const std::string& quat_order, double fps, RunKind kind, const pybind11::kwargs& params,
                             ArrayPath path = ArrayPath::direct);

}  // namespace declash::python
