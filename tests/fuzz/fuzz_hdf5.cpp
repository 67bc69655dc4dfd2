// libFuzzer target: arbitrary bytes as an HDF5 file, opened and validated by io::Hdf5Reader, then a
// few frames read. Seeds are written at fuzz time by `declash generate` with tiny sizes (.ci/extra,
// tools/fuzz.sh), so no binary file is committed.

#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_bodies.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)declash::fuzz::run_hdf5_input(data, size);
  return 0;
}
