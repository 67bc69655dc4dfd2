#pragma once
// Any numeric dataset of a file, read whole into native byte order, and the names under a group: what
// the Python module's declash.open() hands out as numpy arrays (/stats/..., /masks/..., /clips/...).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace declash::io {

struct NumericDataset {
  char kind = 'f';                   // numpy's kind: 'f' float, 'i' signed, 'u' unsigned integer
  int item_bytes = 4;                // 1, 2, 4 or 8
  std::vector<std::int64_t> shape;   // empty for a scalar
  std::vector<std::byte> data;       // C order, native byte order
};

// Throws io::Error(bad_data) naming file and dataset when `dataset` is missing or not a numeric
// (integer or floating-point) dataset, or claims more elements than the file could hold.
NumericDataset read_numeric_dataset(const std::string& path, const std::string& dataset);

// Names of the links directly under `group` ("/stats/clips"), sorted; datasets and groups alike.
// Throws io::Error(bad_data) when the group is missing.
std::vector<std::string> list_group(const std::string& path, const std::string& group);

}  // namespace declash::io
