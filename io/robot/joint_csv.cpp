#include "io/robot/joint_csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "io/error.hpp"
#include "io/shortest_decimal.hpp"

namespace declash::io {
namespace {

bool blank(std::string_view s) {
  for (const char c : s)
    if (c != ' ' && c != '\t' && c != '\r') return false;
  return true;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// the fields of a row (split at commas), as views into it
std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = line.find(',', pos);
    out.push_back(line.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos));
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  return out;
}

std::string shown(std::string_view field) {
  std::string s(field.substr(0, 40));
  if (field.size() > 40) s += "...";
  return s;
}

}  // namespace

JointCsvText parse_joint_csv(std::string_view text, int joints, const std::string& name) {
  JointCsvText out;
  out.width = 7 + joints;
  // rows end at the last non-blank line; what follows (line end, blank lines) is the tail
  std::size_t end = text.size();
  while (true) {
    const std::size_t start = end == 0 ? 0 : text.rfind('\n', end - 1);
    const std::size_t from = start == std::string_view::npos ? 0 : (end == 0 ? 0 : start + 1);
    if (!blank(text.substr(from, end - from))) break;
    if (from == 0) {
      end = 0;
      break;
    }
    end = from - 1;  // the '\n' before the blank line
  }
  if (end == 0) throw Error(ErrorKind::bad_data, name + ": empty (no rows)");
  out.tail = std::string(text.substr(end));
  std::size_t pos = 0;
  std::int64_t line_number = 0;
  while (pos < end) {
    std::size_t stop = text.find('\n', pos);
    if (stop == std::string_view::npos || stop > end) stop = end;
    const std::string_view line = text.substr(pos, stop - pos);
    ++line_number;
    const std::string at = name + ":" + std::to_string(line_number);
    if (blank(line)) throw Error(ErrorKind::bad_data, at + ": blank line between rows");
    const std::vector<std::string_view> fields = fields_of(line);
    if (static_cast<int>(fields.size()) != out.width)
      throw Error(ErrorKind::bad_data, at + ": " + std::to_string(fields.size()) + " columns, expected 7 + " + std::to_string(joints) +
                                           " = " + std::to_string(out.width) +
                                           " (root position 3, root quaternion x y z w 4, one angle per joint of the model: " +
                                           std::to_string(joints) + ")");
    for (std::size_t c = 0; c < fields.size(); ++c) {
      const std::string_view f = trim(fields[c]);
      const std::string col = at + ", column " + std::to_string(c + 1);
      double v = 0.0;
      const char* first = f.data();
      if (!f.empty() && *first == '+') ++first;  // from_chars takes no '+'
      const auto [ptr, ec] = std::from_chars(first, f.data() + f.size(), v);
      if (f.empty() || ec == std::errc::invalid_argument || ptr != f.data() + f.size())
        throw Error(ErrorKind::bad_data, col + ": '" + shown(fields[c]) + "' is not a number");
      if (ec == std::errc::result_out_of_range || !std::isfinite(v))
        throw Error(ErrorKind::bad_data, col + ": " + shown(f) + " is not a finite number");
      out.values.push_back(v);
    }
    out.lines.emplace_back(line);
    pos = stop + 1;
  }
  out.frames = static_cast<std::int64_t>(out.lines.size());
  return out;
}

JointCsvText read_joint_csv(const std::filesystem::path& file, int joints) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(ErrorKind::missing_input, file.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(ErrorKind::missing_input, file.string() + ": cannot read");
  return parse_joint_csv(text.str(), joints, file.string());
}

std::string csv_number(double value) { return shortest_decimal_text(value); }

std::string joint_csv_row(const std::string& line, const double* row, const std::vector<std::uint8_t>& changed, int width) {
  std::vector<std::string_view> fields;
  if (!line.empty()) fields = fields_of(line);
  const bool fresh = static_cast<int>(fields.size()) != width;
  std::string out;
  for (int k = 0; k < width; ++k) {
    if (k > 0) out += ',';
    const bool replace = fresh || (static_cast<std::size_t>(k) < changed.size() && changed[static_cast<std::size_t>(k)] != 0);
    if (!replace) {
      out += fields[static_cast<std::size_t>(k)];
      continue;
    }
    // a replaced field keeps the spaces around the old text (the kept row's look)
    const std::string_view old = fresh ? std::string_view() : fields[static_cast<std::size_t>(k)];
    const std::size_t lead = old.find_first_not_of(" \t");
    out += old.substr(0, lead == std::string_view::npos ? 0 : lead);
    out += csv_number(row[k]);
    if (lead != std::string_view::npos) {
      const std::size_t last = old.find_last_not_of(" \t\r");
      out += old.substr(last + 1);
    }
  }
  return out;
}

}  // namespace declash::io
