#pragma once
// One XML file of a robot description, parsed by pugixml, with what the readers need for their error
// messages: the file and line of any element, and strict number lists (no NaN, no trailing garbage,
// the expected count). Shared by io/robot/urdf_reader.* and io/robot/mjcf_reader.*.

#include <filesystem>
#include <memory>
#include <pugixml.hpp>
#include <string>
#include <vector>

namespace declash::io {

class XmlSource {
 public:
  // Parses `text` as the contents of `path` (used in messages and to resolve relative includes).
  // Throws io::Error bad_data naming the file and line when the XML is malformed.
  XmlSource(std::string text, std::filesystem::path path);
  // Reads and parses the file; io::Error missing_input when it cannot be read.
  static std::unique_ptr<XmlSource> load(const std::filesystem::path& path);

  const pugi::xml_document& document() const { return doc_; }
  const std::filesystem::path& path() const { return path_; }
  // 1-based line of the node's start tag
  int line(const pugi::xml_node& node) const;
  // "file:line: <tag name="...">": the prefix of every message about `node`
  std::string where(const pugi::xml_node& node) const;
  // throws io::Error bad_data: where(node) + ": " + message
  [[noreturn]] void fail(const pugi::xml_node& node, const std::string& message) const;
  // The numbers of attribute `attr` whose text is `value` (the node's own, or a default class's), between
  // min_count and max_count of them; fails naming node and attribute otherwise.
  std::vector<double> numbers(const pugi::xml_node& node, const char* attr, const char* value, std::size_t min_count,
                              std::size_t max_count) const;
  // the node's own attribute: exactly `count` numbers, or `fallback` when the attribute is absent
  std::vector<double> numbers_or(const pugi::xml_node& node, const char* attr, std::size_t count,
                                 std::vector<double> fallback) const;

 private:
  std::string text_;
  std::filesystem::path path_;
  pugi::xml_document doc_;
  std::vector<std::size_t> line_start_;  // byte offset of each line
};

// Parses a whitespace-separated list of finite numbers; false on anything else (empty entries, NaN,
// inf, trailing text).
bool parse_numbers(const char* text, std::vector<double>& out);

}  // namespace declash::io
