#include "cli/mpi_run.hpp"

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>

#include "io/error.hpp"

#if DECLASH_HAVE_MPI
// the C API only: the deprecated C++ bindings need a library of their own
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace declash::cli {

#if DECLASH_HAVE_MPI

namespace {

// MPI_Init on construction (when nobody did), MPI_Finalize on destruction
class MpiSession {
 public:
  MpiSession() {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      MPI_Init(nullptr, nullptr);
      owner_ = true;
    }
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiSession() {
    if (owner_) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  // the largest of every rank's code (0: all succeeded)
  int worst(int code) const {
    int out = 0;
    MPI_Allreduce(&code, &out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return out;
  }

 private:
  bool owner_ = false;
  int rank_ = 0;
  int size_ = 1;
};

std::string part_file(const std::string& output, int rank, int size) {
  return output + ".part-" + std::to_string(rank) + "-of-" + std::to_string(size);
}

// an exception's exit code, as main() maps it
int exit_code_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const io::Error& e) {
    return static_cast<int>(e.kind());
  } catch (const CLI::Error& e) {
    return 64;
  } catch (...) {
    return 70;
  }
}

}  // namespace

bool mpi_available() { return true; }

std::optional<MergeResult> run_repair_over_mpi(FileRun request) {
  const MpiSession mpi;
  const std::string output = request.output;
  request.part = PartChoice{mpi.rank(), mpi.size(), "--mpi: rank " + std::to_string(mpi.rank()) + " of " + std::to_string(mpi.size())};
  request.output = part_file(output, mpi.rank(), mpi.size());
  request.json.clear();
  request.force = true;  // a part file of an earlier, failed run of the same output
  if (mpi.rank() != 0) {
    request.progress = nullptr;
    request.frames_computed = nullptr;
  }
  std::exception_ptr error;
  try {
    (void)run_file(request);
  } catch (...) {
    error = std::current_exception();
  }
  const int worst = mpi.worst(error ? exit_code_of(error) : 0);
  std::optional<MergeResult> merged;
  std::exception_ptr merge_error;
  if (worst == 0 && mpi.rank() == 0) {
    MergeRequest merge;
    for (int r = 0; r < mpi.size(); ++r) merge.parts.push_back(part_file(output, r, mpi.size()));
    merge.output = output;
    merge.force = true;  // the output's own checks ran before MPI started (cmd_check_repair.cpp)
    try {
      merged = merge_parts(merge);
    } catch (...) {
      merge_error = std::current_exception();
    }
  }
  // the part files are removed once rank 0 is done with them, whatever happened
  const int merge_code = mpi.worst(merge_error ? exit_code_of(merge_error) : 0);
  std::error_code ignored;
  std::filesystem::remove(part_file(output, mpi.rank(), mpi.size()), ignored);
  if (error) std::rethrow_exception(error);
  if (merge_error) std::rethrow_exception(merge_error);
  if (worst != 0)
    throw io::Error(static_cast<io::ErrorKind>(worst), output + ": another MPI rank failed (exit " + std::to_string(worst) +
                                                           "): nothing was written");
  if (merge_code != 0)
    throw io::Error(static_cast<io::ErrorKind>(merge_code), output + ": the merge on rank 0 failed: nothing was written");
  return merged;
}

#else

bool mpi_available() { return false; }

std::optional<MergeResult> run_repair_over_mpi(FileRun) {
  throw CLI::ValidationError("--mpi", "this declash was built without MPI (install libopenmpi-dev and configure with -DDECLASH_MPI=ON)");
}

#endif

}  // namespace declash::cli
