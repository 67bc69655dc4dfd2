#pragma once
// A path in the temporary directory that no other test process uses at the same time: ctest runs the io
// suite twice in parallel (once with libhdf5 behind io's lock), so a fixed name would be shared.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace declash::test_support {

inline std::filesystem::path unique_temp_path(const std::string& stem, const std::string& extension = "") {
  return std::filesystem::temp_directory_path() / (stem + "_" + std::to_string(::getpid()) + extension);
}

}  // namespace declash::test_support
