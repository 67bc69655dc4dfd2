#pragma once
// Length units of motion files: the BVH importer multiplies every file length by meters_per_unit,
// and the exporter divides by it.

#include <optional>
#include <string>

namespace declash::io {

struct LengthUnit {
  std::string name = "cm";         // as the user wrote it ("cm", "m", "mm", "in" or a number)
  double meters_per_unit = 0.01;   // finite, > 0
};

// Parses "cm", "m", "mm", "in" (inch, 0.0254 m) or a positive finite FACTOR in meters per file unit
// (e.g. "0.056" for CMU's ASF-derived files). Empty when the text is none of these; cli/ reports it.
std::optional<LengthUnit> parse_length_unit(const std::string& text);

// The default, centimeters.
inline LengthUnit centimeters() { return LengthUnit{}; }

}  // namespace declash::io
