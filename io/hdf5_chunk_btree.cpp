#include "io/hdf5_chunk_btree.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <tuple>
#include <utility>

#include "io/hdf5_handle.hpp"

// Formats read here (HDF5 file format specification, version 0 superblock layouts):
//   object header v1: version 1, reserved, message count (2), reference count (4), header size (4),
//     padding to 16; then messages: type (2), size (2), flags (1), reserved (3), data (size bytes);
//     message 0x10 (continuation) = address, length of a further block of messages
//   layout message (0x08) v3, class 2 (chunked): dimensionality D (1) = rank + 1, B-tree address, D x 4
//     bytes of chunk dimensions (the last is the element size)
//   B-tree v1 node: "TREE", type (1) = 1 for chunks, level (1), entries n (2), left and right sibling;
//     then key 0, child 0, ..., key n-1, child n-1, key n; a key is chunk size (4), filter mask (4), D x 8
//     bytes of logical offset; a child is a subtree at level > 0 and the chunk's address at level 0

namespace declash::io {
namespace {

constexpr std::uint64_t kUndefined = ~std::uint64_t{0};
constexpr int kMaxLevels = 32;                 // far above any real tree (64^32 chunks)
constexpr std::uint32_t kMaxEntries = 1024;    // per node; libhdf5 writes at most 2 x 32 by default
constexpr std::uint64_t kMaxHeaderBlock = std::uint64_t{1} << 20;
constexpr int kMaxHeaderBlocks = 64;

std::uint64_t le(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

class Walk {
 public:
  Walk(int fd, std::uint64_t file_size, std::size_t max_chunks, std::vector<IndexedChunk>& out)
      : fd_(fd), file_size_(file_size), max_chunks_(max_chunks), out_(out) {}

  // bytes [address, address + size) of the file, or false when they are not all inside it
  bool read(std::uint64_t address, std::size_t size, std::vector<unsigned char>& into) const {
    if (address == kUndefined || address > file_size_ || size > file_size_ - address) return false;
    into.resize(size);
    std::size_t done = 0;
    while (done < size) {
      const ssize_t got = ::pread(fd_, into.data() + done, size - done, static_cast<off_t>(address + done));
      if (got > 0) {
        done += static_cast<std::size_t>(got);
      } else if (got < 0 && errno == EINTR) {
        continue;
      } else {
        return false;
      }
    }
    return true;
  }

  // the layout message's data, from the object header at `address`
  bool layout_message(std::uint64_t address, std::vector<unsigned char>& layout) const {
    std::vector<unsigned char> bytes;
    if (!read(address, 16, bytes) || bytes[0] != 1) return false;
    std::uint64_t block_address = address + 16, block_size = le(&bytes[8], 4);
    std::vector<std::pair<std::uint64_t, std::uint64_t>> more;  // continuation blocks still to read
    for (int blocks = 0; blocks < kMaxHeaderBlocks; ++blocks) {
      if (block_size > kMaxHeaderBlock || !read(block_address, static_cast<std::size_t>(block_size), bytes)) return false;
      for (std::size_t at = 0; at + 8 <= bytes.size();) {
        const std::uint64_t type = le(&bytes[at], 2), size = le(&bytes[at + 2], 2);
        const unsigned flags = bytes[at + 4];
        if (size > bytes.size() - at - 8) return false;
        const unsigned char* data = &bytes[at + 8];
        if (type == 0x08) {
          if ((flags & 0x02) != 0) return false;  // shared: stored elsewhere
          layout.assign(data, data + size);
          return true;
        }
        if (type == 0x10) {
          if (size < 16 || more.size() >= kMaxHeaderBlocks) return false;
          more.emplace_back(le(data, 8), le(data + 8, 8));
        }
        at += 8 + static_cast<std::size_t>(size);
      }
      if (more.empty()) return false;
      std::tie(block_address, block_size) = more.back();
      more.pop_back();
    }
    return false;
  }

  // appends the records under the node at `address`, expected at `level` (-1: the root, any level)
  bool node(std::uint64_t address, int level, std::size_t dimensionality) {
    if (++nodes_ > 2 * max_chunks_ + kMaxLevels) return false;  // more nodes than a tree of max_chunks has
    std::vector<unsigned char> bytes;
    if (!read(address, 24, bytes) || std::memcmp(bytes.data(), "TREE", 4) != 0 || bytes[4] != 1) return false;
    const int node_level = bytes[5];
    const auto entries = static_cast<std::uint32_t>(le(&bytes[6], 2));
    if (node_level >= kMaxLevels || (level >= 0 && node_level != level) || entries == 0 || entries > kMaxEntries)
      return false;
    const std::size_t key = 8 + 8 * dimensionality;
    if (!read(address + 24, entries * (key + 8) + key, bytes)) return false;
    for (std::uint32_t i = 0; i < entries; ++i) {
      const unsigned char* k = &bytes[i * (key + 8)];
      const std::uint64_t child = le(k + key, 8);
      if (node_level > 0) {
        if (!node(child, node_level - 1, dimensionality)) return false;
        continue;
      }
      for (std::size_t d = 1; d < dimensionality; ++d)
        if (le(k + 8 + 8 * d, 8) != 0) return false;  // not a chunk of whole rows
      if (out_.size() >= max_chunks_) return false;
      out_.push_back(IndexedChunk{le(k + 8, 8), child, static_cast<std::uint32_t>(le(k, 4)),
                                  static_cast<std::uint32_t>(le(k + 4, 4))});
    }
    return true;
  }

 private:
  int fd_;
  std::uint64_t file_size_;
  std::size_t max_chunks_;
  std::vector<IndexedChunk>& out_;
  std::size_t nodes_ = 0;
};

}  // namespace

bool walk_chunk_btree(int fd, std::uint64_t file_size, hid_t dataset, const std::vector<hsize_t>& chunk,
                      std::size_t max_chunks, std::vector<IndexedChunk>& out) {
  out.clear();
  const h5::Handle file(H5Iget_file_id(dataset));
  const h5::Handle fcpl(file.valid() ? H5Fget_create_plist(file.get()) : H5I_INVALID_HID);
  std::size_t address_bytes = 0, length_bytes = 0;
  if (!fcpl.valid() || H5Pget_sizes(fcpl.get(), &address_bytes, &length_bytes) < 0 || address_bytes != 8 ||
      length_bytes != 8)
    return false;
  H5O_info_t info;
  if (H5Oget_info2(dataset, &info, H5O_INFO_BASIC) < 0) return false;

  Walk walk(fd, file_size, max_chunks, out);
  std::vector<unsigned char> layout;
  if (!walk.layout_message(info.addr, layout)) return false;
  const std::size_t dimensionality = chunk.size() + 1;
  if (layout.size() < 11 + 4 * dimensionality || layout[0] != 3 || layout[1] != 2 || layout[2] != dimensionality)
    return false;
  for (std::size_t d = 0; d < chunk.size(); ++d)
    if (le(&layout[11 + 4 * d], 4) != chunk[d]) return false;
  return walk.node(le(&layout[3], 8), -1, dimensionality);
}

}  // namespace declash::io
