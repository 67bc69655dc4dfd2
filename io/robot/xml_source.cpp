#include "io/robot/xml_source.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "io/error.hpp"

namespace declash::io {

XmlSource::XmlSource(std::string text, std::filesystem::path path) : text_(std::move(text)), path_(std::move(path)) {
  line_start_.push_back(0);
  for (std::size_t i = 0; i < text_.size(); ++i)
    if (text_[i] == '\n') line_start_.push_back(i + 1);
  // parse a copy so that offsets refer to text_ as read
  const pugi::xml_parse_result parsed =
      doc_.load_buffer(text_.data(), text_.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!parsed) {
    const auto at = std::upper_bound(line_start_.begin(), line_start_.end(), static_cast<std::size_t>(parsed.offset));
    throw Error(ErrorKind::bad_data, path_.string() + ":" + std::to_string(at - line_start_.begin()) +
                                         ": not valid XML: " + parsed.description());
  }
}

std::unique_ptr<XmlSource> XmlSource::load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::missing_input, path.string() + ": cannot open the robot description");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(ErrorKind::missing_input, path.string() + ": cannot read the robot description");
  return std::make_unique<XmlSource>(text.str(), path);
}

int XmlSource::line(const pugi::xml_node& node) const {
  const std::ptrdiff_t offset = node.offset_debug();
  if (offset < 0) return 0;
  const auto at = std::upper_bound(line_start_.begin(), line_start_.end(), static_cast<std::size_t>(offset));
  return static_cast<int>(at - line_start_.begin());
}

std::string XmlSource::where(const pugi::xml_node& node) const {
  std::string text = path_.string();
  if (const int l = line(node); l > 0) text += ":" + std::to_string(l);
  text += ": <" + std::string(node.name());
  if (const pugi::xml_attribute name = node.attribute("name")) text += " name=\"" + std::string(name.value()) + "\"";
  return text + ">";
}

void XmlSource::fail(const pugi::xml_node& node, const std::string& message) const {
  throw Error(ErrorKind::bad_data, where(node) + ": " + message);
}

std::vector<double> XmlSource::numbers(const pugi::xml_node& node, const char* attr, const char* value,
                                       std::size_t min_count, std::size_t max_count) const {
  std::vector<double> out;
  const std::string expected = min_count == max_count ? std::to_string(min_count)
                                                      : std::to_string(min_count) + " to " + std::to_string(max_count);
  if (!parse_numbers(value, out))
    fail(node, std::string("attribute ") + attr + "=\"" + value + "\": expected " + expected + " finite numbers");
  if (out.size() < min_count || out.size() > max_count)
    fail(node, std::string("attribute ") + attr + "=\"" + value + "\": expected " + expected + " numbers, got " +
                   std::to_string(out.size()));
  return out;
}

std::vector<double> XmlSource::numbers_or(const pugi::xml_node& node, const char* attr, std::size_t count,
                                          std::vector<double> fallback) const {
  const pugi::xml_attribute a = node.attribute(attr);
  if (!a) return fallback;
  return numbers(node, attr, a.value(), count, count);
}

bool parse_numbers(const char* text, std::vector<double>& out) {
  out.clear();
  const char* p = text;
  const char* end = text + std::char_traits<char>::length(text);
  auto space = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
  while (true) {
    while (p < end && space(*p)) ++p;
    if (p == end) return true;
    if (*p == '+') ++p;  // from_chars takes no leading '+'; XML writers sometimes emit one
    double v = 0.0;
    const std::from_chars_result r = std::from_chars(p, end, v);
    if (r.ec != std::errc() || !std::isfinite(v)) return false;
    p = r.ptr;
    if (p < end && !space(*p)) return false;
    out.push_back(v);
  }
}

}  // namespace declash::io
