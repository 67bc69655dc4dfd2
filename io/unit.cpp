#include "io/unit.hpp"

#include <charconv>
#include <cmath>

namespace declash::io {

std::optional<LengthUnit> parse_length_unit(const std::string& text) {
  if (text == "cm") return LengthUnit{"cm", 0.01};
  if (text == "m") return LengthUnit{"m", 1.0};
  if (text == "mm") return LengthUnit{"mm", 0.001};
  if (text == "in") return LengthUnit{"in", 0.0254};
  // a bare number: meters per file unit; the whole text must be the number
  double factor = 0.0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(first, last, factor);
  if (text.empty() || ec != std::errc() || end != last) return std::nullopt;
  if (!std::isfinite(factor) || factor <= 0.0) return std::nullopt;
  return LengthUnit{text, factor};
}

}  // namespace declash::io
