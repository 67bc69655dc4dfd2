// libFuzzer target: arbitrary bytes as BVH text through io::parse_bvh and io::convert_bvh.
// Seeds: tests/fuzz/corpus/bvh (small valid and near-valid files); dictionary: bvh.dict.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_bodies.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)declash::fuzz::run_bvh_input(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
