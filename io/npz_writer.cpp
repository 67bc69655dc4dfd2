#include "io/npz_writer.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <limits>

#include "io/error.hpp"

namespace declash::io {
namespace {

constexpr std::uint32_t kLocalSignature = 0x04034b50, kCentralSignature = 0x02014b50, kEndSignature = 0x06054b50;
constexpr std::uint32_t kZip64EndSignature = 0x06064b50, kZip64LocatorSignature = 0x07064b50;
constexpr std::uint64_t kMax32 = 0xffffffffu;
constexpr std::uint16_t kDosDate1980 = (0 << 9) | (1 << 5) | 1;  // 1980-01-01

void put16(std::string& out, std::uint32_t v) {
  out += static_cast<char>(v & 0xff);
  out += static_cast<char>((v >> 8) & 0xff);
}
void put32(std::string& out, std::uint32_t v) {
  put16(out, v & 0xffff);
  put16(out, v >> 16);
}
void put64(std::string& out, std::uint64_t v) {
  put32(out, static_cast<std::uint32_t>(v & kMax32));
  put32(out, static_cast<std::uint32_t>(v >> 32));
}

std::uint32_t crc_of(const std::string& a, const std::string& b) {
  uLong crc = crc32(0L, Z_NULL, 0);
  for (const std::string* s : {&a, &b}) {
    const auto* p = reinterpret_cast<const Bytef*>(s->data());
    std::size_t left = s->size();
    while (left > 0) {
      const auto n = static_cast<uInt>(std::min<std::size_t>(left, 1u << 30));
      crc = crc32(crc, p, n);
      p += n;
      left -= n;
    }
  }
  return static_cast<std::uint32_t>(crc);
}

// raw deflate (no zlib wrapper), as zip stores it
std::string deflate_raw(const std::string& a, const std::string& b) {
  z_stream z{};
  if (deflateInit2(&z, 6, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw Error(ErrorKind::write_failed, "zlib: cannot start deflate");
  std::string out;
  std::string chunk(1 << 16, '\0');
  const std::string* parts[2] = {&a, &b};
  for (int part = 0; part < 2; ++part) {
    const std::string& s = *parts[part];
    std::size_t offset = 0;
    do {
      const std::size_t n = std::min<std::size_t>(s.size() - offset, 1u << 30);
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(s.data() + offset));
      z.avail_in = static_cast<uInt>(n);
      offset += n;
      const int flush = part == 1 && offset == s.size() ? Z_FINISH : Z_NO_FLUSH;
      int rc = Z_OK;
      do {
        z.next_out = reinterpret_cast<Bytef*>(chunk.data());
        z.avail_out = static_cast<uInt>(chunk.size());
        rc = deflate(&z, flush);
        out.append(chunk.data(), chunk.size() - z.avail_out);
      } while (z.avail_out == 0 || (flush == Z_FINISH && rc != Z_STREAM_END));
    } while (offset < s.size());
  }
  deflateEnd(&z);
  return out;
}

}  // namespace

std::string write_npz(const std::vector<NpzEntry>& entries, const NpzWriteOptions& options) {
  std::string out, central;
  std::uint64_t count = 0;
  for (const NpzEntry& e : entries) {
    if (e.data.size() != e.header.data_bytes())
      throw Error(ErrorKind::bad_data, e.key + ": " + std::to_string(e.data.size()) + " data bytes for dtype " +
                                           e.header.descr + " shape " + e.header.shape_text());
    const std::string name = e.key + ".npy";
    const std::string head = format_npy_header(e.header);
    const std::uint64_t size = head.size() + e.data.size();
    const std::uint32_t crc = crc_of(head, e.data);
    std::string packed;
    if (e.compressed) packed = deflate_raw(head, e.data);
    const std::uint64_t stored = e.compressed ? packed.size() : size;
    const std::uint64_t offset = out.size();
    const bool zip64 = options.force_zip64 || size >= kMax32 || stored >= kMax32 || offset >= kMax32;
    const std::uint16_t version = zip64 ? 45 : 20;
    const std::uint16_t method = e.compressed ? 8 : 0;

    put32(out, kLocalSignature);
    put16(out, version);
    put16(out, 0);  // flags
    put16(out, method);
    put16(out, 0);  // time 00:00
    put16(out, kDosDate1980);
    put32(out, crc);
    put32(out, zip64 ? static_cast<std::uint32_t>(kMax32) : static_cast<std::uint32_t>(stored));
    put32(out, zip64 ? static_cast<std::uint32_t>(kMax32) : static_cast<std::uint32_t>(size));
    put16(out, static_cast<std::uint32_t>(name.size()));
    put16(out, zip64 ? 20 : 0);
    out += name;
    if (zip64) {
      put16(out, 0x0001);
      put16(out, 16);
      put64(out, size);
      put64(out, stored);
    }
    if (e.compressed) out += packed;
    else {
      out += head;
      out += e.data;
    }

    put32(central, kCentralSignature);
    put16(central, (3 << 8) | version);  // made by: Unix
    put16(central, version);
    put16(central, 0);
    put16(central, method);
    put16(central, 0);
    put16(central, kDosDate1980);
    put32(central, crc);
    put32(central, zip64 ? static_cast<std::uint32_t>(kMax32) : static_cast<std::uint32_t>(stored));
    put32(central, zip64 ? static_cast<std::uint32_t>(kMax32) : static_cast<std::uint32_t>(size));
    put16(central, static_cast<std::uint32_t>(name.size()));
    put16(central, zip64 ? 28 : 0);
    put16(central, 0);  // comment
    put16(central, 0);  // disk
    put16(central, 0);  // internal attributes
    put32(central, 0600u << 16);  // external: rw------- as NumPy's zipfile writes
    put32(central, zip64 ? static_cast<std::uint32_t>(kMax32) : static_cast<std::uint32_t>(offset));
    central += name;
    if (zip64) {
      put16(central, 0x0001);
      put16(central, 24);
      put64(central, size);
      put64(central, stored);
      put64(central, offset);
    }
    ++count;
  }
  const std::uint64_t central_offset = out.size();
  out += central;
  const bool zip64_end = options.force_zip64 || count >= 0xffff || central_offset >= kMax32 || central.size() >= kMax32;
  if (zip64_end) {
    const std::uint64_t end_offset = out.size();
    put32(out, kZip64EndSignature);
    put64(out, 44);  // size of the rest of this record
    put16(out, (3 << 8) | 45);
    put16(out, 45);
    put32(out, 0);
    put32(out, 0);
    put64(out, count);
    put64(out, count);
    put64(out, central.size());
    put64(out, central_offset);
    put32(out, kZip64LocatorSignature);
    put32(out, 0);
    put64(out, end_offset);
    put32(out, 1);
  }
  put32(out, kEndSignature);
  put16(out, 0);
  put16(out, 0);
  put16(out, zip64_end ? 0xffff : static_cast<std::uint32_t>(count));
  put16(out, zip64_end ? 0xffff : static_cast<std::uint32_t>(count));
  put32(out, zip64_end ? static_cast<std::uint32_t>(kMax32) : static_cast<std::uint32_t>(central.size()));
  put32(out, zip64_end ? static_cast<std::uint32_t>(kMax32) : static_cast<std::uint32_t>(central_offset));
  put16(out, 0);
  return out;
}

}  // namespace declash::io
