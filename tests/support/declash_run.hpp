#pragma once
// The declash binary for end-to-end tests (DECLASH_EXE, with a fixed SOURCE_DATE_EPOCH), and a field of
// its flat JSON summaries.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/support/process.hpp"

namespace declash::test {

inline ProcessResult run_declash_binary(std::vector<std::string> args) {
  return run_declash(args, with_env({"SOURCE_DATE_EPOCH=1700000000"}));
}

// the number after "key": in a flat JSON text; a test failure and -1 when the key is absent
inline double json_field(const std::string& text, const std::string& key) {
  const std::size_t at = text.find("\"" + key + "\":");
  EXPECT_NE(at, std::string::npos) << key;
  if (at == std::string::npos) return -1.0;
  return std::stod(text.substr(at + key.size() + 3));
}

}  // namespace declash::test
