#pragma once
// Numbers as a user reads them: the shortest decimal that reads back to the same value (0.04, not
// 0.0399999991), for messages, JSON and provenance.

#include <string>

namespace declash::cli {

std::string shortest_decimal(float value);
std::string shortest_decimal(double value);
inline std::string shortest_decimal(int value) { return std::to_string(value); }
inline std::string shortest_decimal(long value) { return std::to_string(value); }
inline std::string shortest_decimal(long long value) { return std::to_string(value); }

// "1 clip", "7 clips"
std::string count_noun(long long count, const std::string& singular, const std::string& plural);
inline std::string count_noun(long long count, const std::string& singular) { return count_noun(count, singular, singular + "s"); }

}  // namespace declash::cli
