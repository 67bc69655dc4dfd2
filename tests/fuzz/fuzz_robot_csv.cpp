// libFuzzer target: arbitrary bytes as joint-angle CSV (the LAFAN1 layout) through io::parse_joint_csv
// and io::joint_csv_row (the first byte picks the robot's joint count). Seeds: tests/fuzz/corpus/robot_csv.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tests/fuzz/fuzz_bodies.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)declash::fuzz::run_robot_csv_input(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
