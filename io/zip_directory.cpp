#include "io/zip_directory.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace declash::io {
namespace {

constexpr std::uint32_t kEndSignature = 0x06054b50;        // end of central directory
constexpr std::uint32_t kZip64LocatorSignature = 0x07064b50;
constexpr std::uint32_t kZip64EndSignature = 0x06064b50;
constexpr std::uint32_t kCentralSignature = 0x02014b50;
constexpr std::uint32_t kLocalSignature = 0x04034b50;
constexpr std::size_t kEndBytes = 22, kZip64LocatorBytes = 20, kZip64EndBytes = 56, kCentralBytes = 46, kLocalBytes = 30;

std::uint16_t le16(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return static_cast<std::uint16_t>(u[0] | u[1] << 8);
}
std::uint32_t le32(const char* p) {
  const auto* u = reinterpret_cast<const unsigned char*>(p);
  return std::uint32_t(u[0]) | std::uint32_t(u[1]) << 8 | std::uint32_t(u[2]) << 16 | std::uint32_t(u[3]) << 24;
}
std::uint64_t le64(const char* p) { return std::uint64_t(le32(p)) | std::uint64_t(le32(p + 4)) << 32; }

bool read_exact(const ZipBytes& bytes, std::uint64_t offset, std::string& out, std::size_t n) {
  if (offset > bytes.size() || n > bytes.size() - offset) return false;
  out.resize(n);
  return bytes.read_at(offset, out.data(), n) == n;
}

// the zip64 extra field (id 1) replaces, in this order, each 32-bit field that holds 0xffffffff
bool apply_zip64_extra(const char* extra, std::size_t length, ZipEntryPlace& e, bool size64, bool compressed64,
                       bool offset64) {
  for (std::size_t at = 0; at + 4 <= length;) {
    const std::uint16_t id = le16(extra + at), bytes = le16(extra + at + 2);
    if (at + 4 + bytes > length) return false;
    if (id == 1) {
      const char* p = extra + at + 4;
      std::size_t left = bytes;
      const auto take = [&](std::uint64_t& field) {
        if (left < 8) return false;
        field = le64(p);
        p += 8;
        left -= 8;
        return true;
      };
      if (size64 && !take(e.size)) return false;
      if (compressed64 && !take(e.compressed_size)) return false;
      if (offset64 && !take(e.local_header_offset)) return false;
      return true;
    }
    at += 4 + bytes;
  }
  return !size64 && !compressed64 && !offset64;
}

}  // namespace

std::size_t ZipBytes::read_at(std::uint64_t offset, char* out, std::size_t n) const {
  if (offset >= size_) return 0;
  n = static_cast<std::size_t>(std::min<std::uint64_t>(n, size_ - offset));
  if (memory_ != nullptr) {
    std::memcpy(out, memory_->data() + offset, n);
    return n;
  }
  std::size_t done = 0;
  while (done < n) {
    const ssize_t got = ::pread(fd_, out + done, n - done, static_cast<off_t>(offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;
    done += static_cast<std::size_t>(got);
  }
  return done;
}

std::optional<std::vector<ZipEntryPlace>> read_zip_directory(const ZipBytes& bytes) {
  // the end record: the last signature in the final 64 KiB + 22 bytes (a comment may follow it); the
  // last 1 KiB first, where it is without a long comment (NumPy writes none)
  std::string tail;
  std::uint64_t tail_size = 0;
  std::size_t end = std::string::npos;
  for (const std::uint64_t window : {std::uint64_t(1024), std::uint64_t(65535 + kEndBytes)}) {
    tail_size = std::min<std::uint64_t>(bytes.size(), window);
    if (tail_size < kEndBytes || !read_exact(bytes, bytes.size() - tail_size, tail, static_cast<std::size_t>(tail_size)))
      return std::nullopt;
    for (std::size_t at = tail.size() - kEndBytes + 1; at-- > 0;)
      if (le32(tail.data() + at) == kEndSignature) {
        end = at;
        break;
      }
    if (end != std::string::npos || tail_size == bytes.size()) break;
  }
  if (end == std::string::npos) return std::nullopt;
  const char* r = tail.data() + end;
  if (le16(r + 4) != 0 || le16(r + 6) != 0) return std::nullopt;  // one disk only
  std::uint64_t count = le16(r + 10), directory_size = le32(r + 12), directory_offset = le32(r + 16);
  if (count == 0xffff || directory_size == 0xffffffff || directory_offset == 0xffffffff) {
    const std::uint64_t end_offset = bytes.size() - tail_size + end;
    std::string locator, record;
    if (end_offset < kZip64LocatorBytes || !read_exact(bytes, end_offset - kZip64LocatorBytes, locator, kZip64LocatorBytes) ||
        le32(locator.data()) != kZip64LocatorSignature)
      return std::nullopt;
    if (!read_exact(bytes, le64(locator.data() + 8), record, kZip64EndBytes) || le32(record.data()) != kZip64EndSignature)
      return std::nullopt;
    count = le64(record.data() + 32);
    directory_size = le64(record.data() + 40);
    directory_offset = le64(record.data() + 48);
  }
  if (count > directory_size / kCentralBytes + 1 || directory_size > (std::uint64_t(1) << 30)) return std::nullopt;
  std::string directory;
  if (!read_exact(bytes, directory_offset, directory, static_cast<std::size_t>(directory_size))) return std::nullopt;
  std::vector<ZipEntryPlace> entries;
  std::size_t at = 0;
  for (std::uint64_t i = 0; i < count; ++i) {
    if (at + kCentralBytes > directory.size() || le32(directory.data() + at) != kCentralSignature) return std::nullopt;
    const char* h = directory.data() + at;
    ZipEntryPlace e;
    e.method = le16(h + 10);
    e.crc = le32(h + 16);
    e.compressed_size = le32(h + 20);
    e.size = le32(h + 24);
    const std::size_t name_length = le16(h + 28), extra_length = le16(h + 30), comment_length = le16(h + 32);
    e.local_header_offset = le32(h + 42);
    if (at + kCentralBytes + name_length + extra_length + comment_length > directory.size()) return std::nullopt;
    e.name.assign(h + kCentralBytes, name_length);
    if (!apply_zip64_extra(h + kCentralBytes + name_length, extra_length, e, e.size == 0xffffffff,
                           e.compressed_size == 0xffffffff, e.local_header_offset == 0xffffffff))
      return std::nullopt;
    entries.push_back(std::move(e));
    at += kCentralBytes + name_length + extra_length + comment_length;
  }
  return entries;
}

std::optional<std::uint64_t> zip_data_start(const ZipBytes& bytes, const ZipEntryPlace& entry) {
  std::string local;
  if (!read_exact(bytes, entry.local_header_offset, local, kLocalBytes) || le32(local.data()) != kLocalSignature)
    return std::nullopt;
  const std::uint64_t start = entry.local_header_offset + kLocalBytes + le16(local.data() + 26) + le16(local.data() + 28);
  if (start > bytes.size() || entry.compressed_size > bytes.size() - start) return std::nullopt;
  return start;
}

}  // namespace declash::io
