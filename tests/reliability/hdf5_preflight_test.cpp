// io::preflight_hdf5_input as an embedding process calls it (a Python module, later): in this test
// process, with no CLI around it. A valid file passes; a file the reader refuses gives exactly the
// reader's own error (same kind, same message, the independent reference being Hdf5Reader opened
// here); a child that crashes, hangs or blows its memory limit becomes io::Error(bad_data) naming the
// file, and this process carries on.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "io/error.hpp"
#include "io/hdf5_preflight.hpp"
#include "io/hdf5_reader.hpp"
#include "io/input_guard.hpp"
#include "tests/reliability/declash_process.hpp"
#include "tests/reliability/hdf5_edit.hpp"

namespace declash::reliability {
namespace {

class Hdf5Preflight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir("preflight");
    valid_ = (dir_->path() / "valid.h5").string();
    const ProcessResult r =
        run_declash({"generate", "-o", valid_, "--frames", "500", "--clips", "3", "--chunk-frames", "64", "-q"});
    ASSERT_TRUE(exited_with(r, {0})) << r.describe();
  }
  static void TearDownTestSuite() { delete dir_; }
  void TearDown() override { io::input_guard_state().preflight_fault.store(nullptr); }

  // a copy of the valid file, edited
  static std::string edited_copy(const std::string& name) {
    const std::string path = (dir_->path() / name).string();
    fs::copy_file(valid_, path, fs::copy_options::overwrite_existing);
    return path;
  }

  static inline ScratchDir* dir_ = nullptr;
  static inline std::string valid_;
};

// the error a call throws, or nothing
struct Caught {
  bool thrown = false;
  io::ErrorKind kind{};
  std::string message;
};
template <typename F>
Caught catch_error(F&& f) {
  try {
    f();
  } catch (const io::Error& e) {
    return {true, e.kind(), e.what()};
  }
  return {};
}

TEST_F(Hdf5Preflight, ValidFilePassesInBothScopes) {
  EXPECT_NO_THROW(io::preflight_hdf5_input(valid_, io::PreflightScope::reader));
  EXPECT_NO_THROW(io::preflight_hdf5_input(valid_, io::PreflightScope::reader_and_copies));
}

TEST_F(Hdf5Preflight, RefusedFileGivesTheReadersOwnError) {
  const std::string no_order = edited_copy("no-order.h5");
  H5Edit(no_order).remove_root_attribute("quat_order");
  const std::string bad_parent = edited_copy("bad-parent.h5");
  {
    H5Edit edit(bad_parent);
    std::vector<double> parents = edit.read_doubles("/skeleton/parent_indices");
    parents[3] = 7;  // a child before its parent
    edit.write_doubles("/skeleton/parent_indices", parents);
  }
  const std::string missing = (dir_->path() / "absent.h5").string();
  for (const std::string& path : {no_order, bad_parent, missing}) {
    SCOPED_TRACE(path);
    const Caught reference = catch_error([&] { io::Hdf5Reader reader(path); });
    ASSERT_TRUE(reference.thrown);
    const Caught preflight = catch_error([&] { io::preflight_hdf5_input(path); });
    ASSERT_TRUE(preflight.thrown);
    EXPECT_EQ(preflight.kind, reference.kind);
    EXPECT_EQ(preflight.message, reference.message);
  }
}

void crash_now() { std::raise(SIGSEGV); }
void abort_now() { std::abort(); }
void hang_now() {
  for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
}
void allocate_forever() {
  static std::vector<void*> held;
  for (;;) {
    void* block = std::malloc(std::size_t{16} << 20);
    if (block == nullptr) throw std::bad_alloc();
    held.push_back(block);
  }
}

TEST_F(Hdf5Preflight, CrashingChildIsCorruptFileAndTheCallerLivesOn) {
  for (const io::FaultHook fault : {crash_now, abort_now}) {
    io::input_guard_state().preflight_fault.store(fault);
    const Caught c = catch_error([&] { io::preflight_hdf5_input(valid_); });
    ASSERT_TRUE(c.thrown);
    EXPECT_EQ(c.kind, io::ErrorKind::bad_data);
    EXPECT_NE(c.message.find(valid_ + ": corrupt: the HDF5 library failed while reading it (killed by SIG"),
              std::string::npos)
        << c.message;
  }
  // and this process still opens the file itself
  io::input_guard_state().preflight_fault.store(nullptr);
  EXPECT_NO_THROW(io::Hdf5Reader reader(valid_));
}

// several files in one child (the report's statistics file and its --original): a failure names the file
// the child was reading, whichever place it has; a refused file gives the reader's own error
TEST_F(Hdf5Preflight, OneChildForSeveralFilesBlamesTheFileItWasReading) {
  const std::string aborting =
      (fs::path(DECLASH_SOURCE_DIR) / "tests/fuzz/regressions/hdf5/heap-corruption-abort.h5").string();
  const std::string no_order = edited_copy("no-order-2.h5");
  H5Edit(no_order).remove_root_attribute("quat_order");
  using io::PreflightScope;
  EXPECT_NO_THROW(io::preflight_hdf5_inputs({{valid_, PreflightScope::reader}, {valid_, PreflightScope::sampled_frames}}));
  for (const bool second : {false, true}) {
    SCOPED_TRACE(second ? "the aborting file second" : "the aborting file first");
    std::vector<io::PreflightInput> inputs{{valid_, PreflightScope::reader}, {aborting, PreflightScope::reader}};
    if (!second) std::swap(inputs[0], inputs[1]);
    const Caught c = catch_error([&] { io::preflight_hdf5_inputs(inputs); });
    ASSERT_TRUE(c.thrown);
    EXPECT_EQ(c.kind, io::ErrorKind::bad_data);
    // glibc notices libhdf5's heap overflow (an abort: "corrupt: the HDF5 library failed ...") on most
    // runs, not all (then the reader's own refusal): either way the message starts with that file
    EXPECT_EQ(c.message.rfind(aborting + ":", 0), 0u) << c.message;
  }
  const Caught reference = catch_error([&] { io::Hdf5Reader reader(no_order); });
  ASSERT_TRUE(reference.thrown);
  const Caught c = catch_error(
      [&] { io::preflight_hdf5_inputs({{valid_, PreflightScope::reader}, {no_order, PreflightScope::sampled_frames}}); });
  ASSERT_TRUE(c.thrown);
  EXPECT_EQ(c.kind, reference.kind);
  EXPECT_EQ(c.message, reference.message);
}

TEST_F(Hdf5Preflight, HangingChildIsKilledAtTheDeadline) {
  io::input_guard_state().preflight_fault.store(hang_now);
  io::PreflightLimits limits;
  limits.deadline_seconds = 1;
  const Caught c = catch_error([&] { io::preflight_hdf5_input(valid_, io::PreflightScope::reader, limits); });
  ASSERT_TRUE(c.thrown);
  EXPECT_EQ(c.kind, io::ErrorKind::bad_data);
  EXPECT_NE(c.message.find("corrupt: the HDF5 library failed while reading it (no answer after 1 s"), std::string::npos)
      << c.message;
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

TEST_F(Hdf5Preflight, ChildOverItsMemoryLimitIsCorruptFile) {
  if (kSanitized) GTEST_SKIP() << "the preflight sets no address-space limit under the sanitizers";
  io::input_guard_state().preflight_fault.store(allocate_forever);
  io::PreflightLimits limits;
  limits.memory_bytes = std::int64_t{256} << 20;
  const Caught c = catch_error([&] { io::preflight_hdf5_input(valid_, io::PreflightScope::reader, limits); });
  ASSERT_TRUE(c.thrown);
  EXPECT_EQ(c.kind, io::ErrorKind::bad_data);
  EXPECT_NE(c.message.find("(it needed more than 256 MiB of memory)"), std::string::npos) << c.message;
}

// the budgets grow with the file: a 4 GiB file (10 M frames of 24 joints) gets minutes, not 5 s
TEST(Hdf5PreflightLimits, DeadlineAndMemoryGrowWithTheFile) {
  EXPECT_DOUBLE_EQ(io::preflight_deadline_seconds(0), 5.0);
  EXPECT_DOUBLE_EQ(io::preflight_deadline_seconds(std::int64_t{4} << 30), 5.0 + 128.0);
  EXPECT_EQ(io::preflight_memory_bytes(0), std::int64_t{1} << 30);
  EXPECT_EQ(io::preflight_memory_bytes(std::int64_t{4} << 30), (std::int64_t{1} << 30) + (std::int64_t{8} << 30));
}

// DECLASH_PREFLIGHT_DEADLINE_SCALE (for emulators) can only lengthen the default deadline; a value that is
// not a number from 1 to 1000 is refused, never ignored. Unset, the native contract holds unchanged.
TEST(Hdf5PreflightLimits, DeadlineScaleOnlyLengthensAndBadValuesAreRefused) {
  const char* name = "DECLASH_PREFLIGHT_DEADLINE_SCALE";
  const char* saved = std::getenv(name);
  const std::string kept = saved ? saved : "";
  ::unsetenv(name);
  EXPECT_DOUBLE_EQ(io::preflight_deadline_scale(), 1.0);
  ::setenv(name, "", 1);
  EXPECT_DOUBLE_EQ(io::preflight_deadline_scale(), 1.0);
  ::setenv(name, "20", 1);
  EXPECT_DOUBLE_EQ(io::preflight_deadline_scale(), 20.0);
  ::setenv(name, "1.5", 1);
  EXPECT_DOUBLE_EQ(io::preflight_deadline_scale(), 1.5);
  for (const char* bad : {"0.5", "0", "-3", "1001", "abc", "20s", "nan", "inf"}) {
    SCOPED_TRACE(bad);
    ::setenv(name, bad, 1);
    try {
      (void)io::preflight_deadline_scale();
      ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("got \"") + bad + "\""), std::string::npos) << e.what();
    }
  }
  if (saved) ::setenv(name, kept.c_str(), 1);
  else ::unsetenv(name);
}

}  // namespace
}  // namespace declash::reliability
