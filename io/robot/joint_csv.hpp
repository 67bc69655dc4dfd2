#pragma once
// The CSV layout of the public retargeted LAFAN1 data for Unitree robots: no header, one row per frame,
// comma-separated: root position (m, 3 values), root quaternion x y z w, then one angle (rad) per
// actuated joint in the description's joint order. No frame rate in the file (import's --fps, 30).
// The reader keeps every row's text, so an export writes unchanged frames back byte for byte.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace declash::io {

struct JointCsvText {
  std::int64_t frames = 0;
  int width = 0;                    // values per row (7 + n)
  std::vector<double> values;       // [frames][width] as written
  std::vector<std::string> lines;   // [frames] each row's text without its '\n' (a '\r' kept)
  std::string tail;                 // what follows the last row's text: its line end, blank lines, or nothing
};

// Parses `text` (named `name` in messages) expecting `joints` angles per row. Throws Error(bad_data):
// "<name>:<line>: 36 columns, expected 7 + 29 = 36 (...)", "<name>:<line>, column <c>: 'abc' is not a
// number", "...: nan is not a finite number", "<name>: empty (no rows)"; a blank line between rows is an error.
JointCsvText parse_joint_csv(std::string_view text, int joints, const std::string& name);

// The whole file. Throws Error(missing_input) when it cannot be read, else as parse_joint_csv.
JointCsvText read_joint_csv(const std::filesystem::path& file, int joints);

// One value as a CSV field: the shortest decimal that reads back to the same double.
std::string csv_number(double value);

// A row: `line` (a kept source row) with the fields whose changed[k] is set replaced by csv_number of
// row[k]; the other fields keep their text. With an empty line, every field formatted afresh.
std::string joint_csv_row(const std::string& line, const double* row, const std::vector<std::uint8_t>& changed, int width);

}  // namespace declash::io
