// libFuzzer target: arbitrary bytes as an MJCF robot description through io::read_mjcf_text (pugixml's
// parser, our number and structure checks, the body-tree builder and the skeleton validation). Any
// exception other than io::Error is a bug. Seeds: tests/fuzz/corpus/mjcf (small hand-made descriptions).

#include <cstddef>
#include <cstdint>
#include <string>

#include "io/error.hpp"
#include "io/robot/mjcf_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)declash::io::read_mjcf_text(std::string(reinterpret_cast<const char*>(data), size), "fuzz.xml");
  } catch (const declash::io::Error&) {
  }
  return 0;
}
