#pragma once
// Where each member's bytes sit in a zip archive, from its central directory (zip64 records and extra
// fields included) and each member's local header: what lets io/npz_reader read a stored member with one
// pread into its final buffer and inflate a deflated one in one libdeflate call, instead of through
// libzip's stream. libzip stays the archive's validator (ZIP_CHECKCONS); the places found here are used
// only for members whose every field agrees with libzip's listing.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace declash::io {

// An archive's bytes: an open file (pread) or a buffer in memory (the fuzzer).
class ZipBytes {
 public:
  ZipBytes() = default;
  static ZipBytes file(int fd, std::uint64_t size) { return ZipBytes(fd, nullptr, size); }
  static ZipBytes memory(const std::string& bytes) { return ZipBytes(-1, &bytes, bytes.size()); }
  std::uint64_t size() const { return size_; }
  // Copies up to n bytes from offset into out; fewer only at the archive's end or on a read error.
  std::size_t read_at(std::uint64_t offset, char* out, std::size_t n) const;

 private:
  ZipBytes(int fd, const std::string* memory, std::uint64_t size) : fd_(fd), memory_(memory), size_(size) {}
  int fd_ = -1;
  const std::string* memory_ = nullptr;
  std::uint64_t size_ = 0;
};

// One central directory entry.
struct ZipEntryPlace {
  std::string name;
  std::uint16_t method = 0;
  std::uint32_t crc = 0;
  std::uint64_t compressed_size = 0;
  std::uint64_t size = 0;
  std::uint64_t local_header_offset = 0;
};

// The central directory's entries in order, or nullopt when it cannot be parsed here (multi-disk,
// out-of-range fields): the reader then uses libzip's stream for every member.
std::optional<std::vector<ZipEntryPlace>> read_zip_directory(const ZipBytes& bytes);

// Offset of the member's first data byte (after its local header's name and extra field), or nullopt
// when the local header is missing or its data would pass the archive's end.
std::optional<std::uint64_t> zip_data_start(const ZipBytes& bytes, const ZipEntryPlace& entry);

}  // namespace declash::io
