// The handle layer's libhdf5 lock (io/hdf5_handle.hpp): on when the library is not thread-safe or when
// DECLASH_HDF5_LOCK=1 (ctest runs this whole suite a second time so, as "hdf5_locked.*"), and then held
// by every entry point: h5::check asserts it, so any io/ call that forgot its scope aborts that run.

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "io/hdf5_handle.hpp"
#include "tests/io/hdf5_test_files.hpp"

namespace declash::io {
namespace {

TEST(Hdf5Handle, LibraryLockIsOnWhenForcedOrWhenLibhdf5IsNotThreadSafe) {
  const char* forced = std::getenv("DECLASH_HDF5_LOCK");
  hbool_t thread_safe = 0;
  ASSERT_GE(H5is_library_threadsafe(&thread_safe), 0);
  const bool expected = (forced != nullptr && std::strcmp(forced, "1") == 0) || !thread_safe;
  EXPECT_EQ(h5::library_calls_serialised(), expected);
}

TEST(Hdf5Handle, ScopesHoldTheLockOnlyWhileTheyLive) {
  if (!h5::library_calls_serialised()) GTEST_SKIP() << "libhdf5 locks itself here; DECLASH_HDF5_LOCK=1 walks this path";
  EXPECT_FALSE(h5::library_lock_held());
  {
    const h5::LibraryScope outer;
    EXPECT_TRUE(h5::library_lock_held());
    {
      const h5::LibraryScope nested;  // recursive: entry points nest
      EXPECT_TRUE(h5::library_lock_held());
    }
    EXPECT_TRUE(h5::library_lock_held());
  }
  EXPECT_FALSE(h5::library_lock_held());
}

}  // namespace
}  // namespace declash::io
