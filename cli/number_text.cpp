#include "cli/number_text.hpp"

#include "io/shortest_decimal.hpp"

namespace declash::cli {

std::string shortest_decimal(float value) { return io::shortest_decimal_text(value); }
std::string shortest_decimal(double value) { return io::shortest_decimal_text(value); }

std::string count_noun(long long count, const std::string& singular, const std::string& plural) {
  return std::to_string(count) + " " + (count == 1 ? singular : plural);
}

}  // namespace declash::cli
