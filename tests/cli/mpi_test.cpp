// repair --mpi under mpirun (cli/mpi_run.hpp): three ranks, one part each, rank 0 merges; the output is
// byte-identical to the one-machine run and the part files are gone. Skipped, with the reason, when
// mpirun is absent, this declash was built without MPI, or under a sanitizer (OpenMPI's own leaks).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "tests/support/process.hpp"

namespace declash {
namespace {

using test::ProcessResult;
using test::read_bytes;
using test::run_declash;
using test::run_process;
using test::ScratchDir;
using test::with_env;

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

TEST(Mpi, ThreeRanksGiveTheOneMachineFile) {
  if (kSanitized) GTEST_SKIP() << "sanitizer build: OpenMPI's own allocations would be reported";
  // the launcher's path (the test spawns programs by path, not through PATH)
  std::string mpirun;
  for (const char* candidate : {"/usr/bin/mpirun", "/usr/local/bin/mpirun"})
    if (std::filesystem::exists(candidate)) mpirun = candidate;
  if (mpirun.empty()) GTEST_SKIP() << "mpirun not found (apt-get install openmpi-bin)";
  const ScratchDir dir("mpi");
  const std::string epoch = "SOURCE_DATE_EPOCH=1700000000";
  ProcessResult r = run_declash({"generate", "-o", dir.file("in.h5"), "--frames", "6000", "--clips", "8", "--seed", "2",
                                 "--colliding", "0.3", "--chunk-frames", "256", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  // without mpirun: a build without MPI says so (exit 64); with it, a one-rank run
  r = run_declash({"repair", dir.file("in.h5"), "-o", dir.file("single_rank.h5"), "--mpi", "-q"}, with_env({epoch}));
  if (r.exit_code == 64 && r.err.find("built without MPI") != std::string::npos)
    GTEST_SKIP() << "this declash was built without MPI (DECLASH_MPI, libopenmpi-dev)";
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  r = run_declash({"repair", dir.file("in.h5"), "-o", dir.file("whole.h5"), "-q"}, with_env({epoch}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(read_bytes(dir.file("single_rank.h5")) == read_bytes(dir.file("whole.h5")));

  r = run_process({mpirun, "--allow-run-as-root", "--oversubscribe", "-n", "3", "-x", "SOURCE_DATE_EPOCH", DECLASH_EXE,
                   "repair", dir.file("in.h5"), "-o", dir.file("mpi.h5"), "--mpi", "-q", "--threads", "1"},
                  with_env({epoch, "OMPI_MCA_btl=self,vader", "OMPI_MCA_btl_vader_single_copy_mechanism=none"}));
  ASSERT_EQ(r.exit_code, 0) << r.describe();
  EXPECT_TRUE(read_bytes(dir.file("mpi.h5")) == read_bytes(dir.file("whole.h5")));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename().string().find(".part-"), std::string::npos) << "left behind: " << entry.path();
}

}  // namespace
}  // namespace declash
