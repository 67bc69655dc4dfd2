#include "io/npy_header.hpp"

#include <cctype>
#include <cstring>
#include <limits>

#include "io/error.hpp"

namespace declash::io {
namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicLength = 6;

[[noreturn]] void bad(const std::string& where, const std::string& what) {
  throw Error(ErrorKind::bad_data, where + ": " + what);
}

// A tiny reader for the header's Python dict literal: {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
class DictParser {
 public:
  DictParser(std::string_view text, const std::string& where) : text_(text), where_(where) {}
  void skip_space() {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
  }
  bool consume(char c) {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!consume(c)) bad(where_, std::string("malformed .npy header: expected '") + c + "' at byte " + std::to_string(pos_));
  }
  bool peek(char c) {
    skip_space();
    return pos_ < text_.size() && text_[pos_] == c;
  }
  std::string string_literal() {
    skip_space();
    if (pos_ >= text_.size() || (text_[pos_] != '\'' && text_[pos_] != '"'))
      bad(where_, "malformed .npy header: expected a string at byte " + std::to_string(pos_));
    const char quote = text_[pos_++];
    std::string out;
    while (pos_ < text_.size() && text_[pos_] != quote) out += text_[pos_++];
    if (pos_ >= text_.size()) bad(where_, "malformed .npy header: unterminated string");
    ++pos_;
    return out;
  }
  std::string word() {
    skip_space();
    std::string out;
    while (pos_ < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[pos_])) || text_[pos_] == '_'))
      out += text_[pos_++];
    return out;
  }
  std::int64_t integer() {
    skip_space();
    std::int64_t value = 0;
    std::size_t digits = 0;
    while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) {
      if (value > (std::numeric_limits<std::int64_t>::max() - 9) / 10) bad(where_, "array dimension too large in .npy header");
      value = value * 10 + (text_[pos_++] - '0');
      ++digits;
    }
    if (pos_ < text_.size() && text_[pos_] == 'L') ++pos_;  // Python 2 longs
    if (digits == 0) bad(where_, "malformed .npy header: expected a dimension at byte " + std::to_string(pos_));
    return value;
  }
 private:
  std::string_view text_;
  const std::string& where_;
  std::size_t pos_ = 0;
};

std::uint32_t little32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return std::uint32_t(u[0]) | std::uint32_t(u[1]) << 8 | std::uint32_t(u[2]) << 16 | std::uint32_t(u[3]) << 24;
}

}  // namespace

std::int64_t NpyHeader::elements() const {
  std::int64_t n = 1;
  for (const std::int64_t d : shape) n *= d;
  return n;
}

std::string NpyHeader::shape_text() const {
  std::string text = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + "]";
}

bool parse_npy_descr(const std::string& descr, NpyHeader& out) {
  if (descr.size() < 2) return false;
  const char order = descr[0];
  if (order != '<' && order != '>' && order != '|' && order != '=') return false;
  const char kind = descr[1];
  std::size_t count = 0;
  std::size_t i = 2;
  if (i >= descr.size()) return false;
  for (; i < descr.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(descr[i])) || count > 1u << 24) return false;
    count = count * 10 + static_cast<std::size_t>(descr[i] - '0');
  }
  if (count == 0) return false;
  switch (kind) {
    case 'f': if (count != 2 && count != 4 && count != 8) return false; out.item_size = count; break;
    case 'i': case 'u': if (count != 1 && count != 2 && count != 4 && count != 8) return false; out.item_size = count; break;
    case 'b': if (count != 1) return false; out.item_size = 1; break;
    case 'c': if (count != 8 && count != 16) return false; out.item_size = count; break;
    case 'U': out.item_size = 4 * count; break;
    case 'S': out.item_size = count; break;
    default: return false;  // 'O' (pickled objects), 'V', 'M', 'm' ...
  }
  out.kind = kind;
  out.big_endian = order == '>';
  out.descr = descr;
  return true;
}

std::size_t npy_header_length(std::string_view prefix) {
  if (prefix.size() < 10) return 0;
  const int major = static_cast<unsigned char>(prefix[6]);
  if (major == 1) return 10 + (static_cast<unsigned char>(prefix[8]) | static_cast<unsigned char>(prefix[9]) << 8);
  if (prefix.size() < 12) return 0;
  return 12 + static_cast<std::size_t>(little32(prefix.data() + 8));
}

NpyHeader parse_npy_header(std::string_view bytes, const std::string& where) {
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kMagic, kMagicLength) != 0)
    bad(where, "not a .npy array (no \\x93NUMPY magic)");
  NpyHeader header;
  const int major = static_cast<unsigned char>(bytes[6]);
  if (major < 1 || major > 3) bad(where, "unsupported .npy format version " + std::to_string(major));
  header.version = major;
  std::size_t length = 0, start = 0;
  if (major == 1) {
    length = static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
    start = 10;
  } else {
    if (bytes.size() < 12) bad(where, "truncated .npy header");
    length = little32(bytes.data() + 8);
    start = 12;
  }
  if (length > bytes.size() - start) bad(where, "truncated .npy header (" + std::to_string(length) + " bytes claimed)");
  header.data_offset = start + length;
  const std::string_view text = bytes.substr(start, length);

  DictParser p(text, where);
  p.expect('{');
  bool have_descr = false, have_order = false, have_shape = false;
  while (!p.consume('}')) {
    const std::string key = p.string_literal();
    p.expect(':');
    if (key == "descr") {
      if (p.peek('[')) bad(where, "structured dtype (a list descr) is not supported");
      const std::string descr = p.string_literal();
      if (descr.size() >= 2 && descr[1] == 'O')
        bad(where, "object array (dtype " + descr + ", pickled Python objects) refused: declash never unpickles");
      if (!parse_npy_descr(descr, header)) bad(where, "unsupported dtype " + descr);
      have_descr = true;
    } else if (key == "fortran_order") {
      const std::string value = p.word();
      if (value != "True" && value != "False") bad(where, "malformed .npy header: fortran_order is '" + value + "'");
      header.fortran_order = value == "True";
      have_order = true;
    } else if (key == "shape") {
      p.expect('(');
      while (!p.consume(')')) {
        header.shape.push_back(p.integer());
        if (!p.consume(',') && !p.peek(')')) bad(where, "malformed .npy header: shape");
      }
      have_shape = true;
    } else {
      bad(where, "unexpected key '" + key + "' in .npy header");
    }
    if (!p.consume(',') && !p.peek('}')) bad(where, "malformed .npy header: expected ',' or '}'");
  }
  if (!have_descr || !have_order || !have_shape) bad(where, "malformed .npy header: descr, fortran_order or shape missing");
  // the element count and byte size must fit 63 bits
  std::uint64_t n = 1;
  for (const std::int64_t d : header.shape) {
    if (d != 0 && n > (std::uint64_t(1) << 62) / static_cast<std::uint64_t>(d)) bad(where, "array size overflows: shape " + header.shape_text());
    n *= static_cast<std::uint64_t>(d);
  }
  if (header.item_size != 0 && n > (std::uint64_t(1) << 62) / header.item_size) bad(where, "array size overflows: shape " + header.shape_text());
  return header;
}

std::string format_npy_header(const NpyHeader& header) {
  // NumPy: "(3,)" for one dimension, "(3, 4)" for two, "()" for none
  std::string shape = "(";
  for (std::size_t i = 0; i < header.shape.size(); ++i) {
    if (i) shape += ", ";
    shape += std::to_string(header.shape[i]);
  }
  if (header.shape.size() == 1) shape += ",";
  shape += ")";
  std::string dict = "{'descr': '" + header.descr + "', 'fortran_order': " + (header.fortran_order ? "True" : "False") +
                     ", 'shape': " + shape + ", }";
  // pad with spaces and a final newline so that magic + length field + header is a multiple of 64
  std::size_t prefix = 10;
  std::size_t total = prefix + dict.size() + 1;
  if ((total + 63) / 64 * 64 - prefix > 65535) prefix = 12;
  total = prefix + dict.size() + 1;
  const std::size_t padded = (total + 63) / 64 * 64;
  dict.append(padded - total, ' ');
  dict += '\n';
  std::string out(kMagic, kMagicLength);
  const std::size_t length = dict.size();
  if (prefix == 10) {
    out += '\x01';
    out += '\x00';
    out += static_cast<char>(length & 0xff);
    out += static_cast<char>((length >> 8) & 0xff);
  } else {
    out += '\x02';
    out += '\x00';
    for (int b = 0; b < 4; ++b) out += static_cast<char>((length >> (8 * b)) & 0xff);
  }
  return out + dict;
}

}  // namespace declash::io
