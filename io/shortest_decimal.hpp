#pragma once
// The shortest decimal text that reads back to the same float or double (0.04, not 0.0399999991), in
// plain notation where that is readable (0.0001, not 1e-04), for messages, JSON and provenance.

#include <charconv>
#include <cmath>
#include <string>

namespace declash::io {

template <class T>
std::string shortest_decimal_text(T value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char text[400];
  // std::to_chars with a format but no precision gives the shortest text in that format that reads back
  const T magnitude = std::fabs(value);
  const bool plain = magnitude == T(0) || (magnitude >= T(1e-6) && magnitude < T(1e15));
  const auto [end, error] = plain ? std::to_chars(text, text + sizeof text, value, std::chars_format::fixed)
                                  : std::to_chars(text, text + sizeof text, value);
  return error == std::errc{} ? std::string(text, end) : std::string("?");
}

}  // namespace declash::io
