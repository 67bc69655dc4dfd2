#pragma once
// repair --mpi: under `mpirun -n N`, rank r computes part r+1 of N (cli/part_option.hpp) into a part file
// beside the output ("<output>.part-<r>-of-<N>"), all ranks agree on success, then rank 0 merges them
// into the output (cli/merge_parts.hpp) and removes the part files. If any rank fails, no output is
// written and every rank exits non-zero (a failed rank with its own error, the others with the first
// failure's code). Built only with OpenMPI (CMake option DECLASH_MPI); otherwise --mpi is a usage error.

#include <optional>

#include "cli/file_run.hpp"
#include "cli/merge_parts.hpp"

namespace declash::cli {

// Whether this binary was built with MPI.
bool mpi_available();

// Runs `request` as one part per rank. Returns the merged result on rank 0, nothing on the others.
// request.part must be unset (the rank chooses it) and request.output set.
std::optional<MergeResult> run_repair_over_mpi(FileRun request);

}  // namespace declash::cli
