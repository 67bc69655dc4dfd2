#include "io/precompressed_chunks.hpp"

#include <dlfcn.h>
#include <zlib.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <unordered_map>

namespace declash::io {
namespace {

using Compress2 = int (*)(Bytef*, uLongf*, const Bytef*, uLong, int);

// zlib's own compress2, the next definition after declash's in the lookup order
Compress2 zlib_compress2() {
  static const Compress2 real = reinterpret_cast<Compress2>(dlsym(RTLD_NEXT, "compress2"));
  return real;
}

// at most this many input + output bytes wait (about 110 chunks of 24-joint quaternions); a writer's
// chunk cache hands its chunks to the filter within a few blocks
constexpr std::size_t kStoreBytes = std::size_t{64} << 20;

struct Precompressed {
  std::uint64_t owner = 0;
  int level = 0;
  std::vector<unsigned char> input;
  std::vector<unsigned char> output;  // compress2's bytes
};

// tells most different inputs apart cheaply (the size and every 256th word); a match is then confirmed
// byte by byte
std::uint64_t sample_key(const unsigned char* bytes, std::size_t size) {
  std::uint64_t h = 0xcbf29ce484222325ULL ^ size;
  for (std::size_t at = 0; at + 8 <= size; at += 2048) {
    std::uint64_t w;
    std::memcpy(&w, bytes + at, sizeof w);
    h = (h ^ w) * 0x100000001b3ULL;
  }
  return h;
}

class Store {
 public:
  void put(Precompressed entry) {
    const std::uint64_t key = sample_key(entry.input.data(), entry.input.size());
    const std::size_t bytes = entry.input.size() + entry.output.size();
    const std::lock_guard<std::mutex> lock(mutex_);
    if (bytes_ + bytes > kStoreBytes) return;  // compress2 compresses this one when asked
    bytes_ += bytes;
    entries_.emplace(key, std::move(entry));
  }
  // moves the result for exactly these bytes at this level into output; false when no worker made it
  bool take(const unsigned char* input, std::size_t size, int level, std::vector<unsigned char>& output) {
    const std::uint64_t key = sample_key(input, size);
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto [first, last] = entries_.equal_range(key);
    for (auto it = first; it != last; ++it) {
      Precompressed& e = it->second;
      if (e.level != level || e.input.size() != size || std::memcmp(e.input.data(), input, size) != 0) continue;
      output = std::move(e.output);
      bytes_ -= e.input.size() + output.size();
      entries_.erase(it);
      ++counts_.found;
      return true;
    }
    ++counts_.compressed;
    return false;
  }
  void forget(std::uint64_t owner) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (auto it = entries_.begin(); it != entries_.end();) {
      if (it->second.owner != owner) {
        ++it;
        continue;
      }
      bytes_ -= it->second.input.size() + it->second.output.size();
      it = entries_.erase(it);
    }
  }
  PrecompressionCounts counts() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return counts_;
  }

 private:
  std::mutex mutex_;
  std::unordered_multimap<std::uint64_t, Precompressed> entries_;
  std::size_t bytes_ = 0;
  PrecompressionCounts counts_;
};

Store& store() {
  static Store s;
  return s;
}

}  // namespace

bool precompression_reaches_libhdf5() {
  return zlib_compress2() != nullptr &&
         dlsym(RTLD_DEFAULT, "compress2") == reinterpret_cast<void*>(static_cast<Compress2>(&::compress2));
}

void precompress_chunk(std::uint64_t owner, int level, std::vector<unsigned char> filter_input) {
  const Compress2 real = zlib_compress2();
  if (real == nullptr) return;
  uLongf size = compressBound(static_cast<uLong>(filter_input.size()));
  Precompressed entry{owner, level, {}, std::vector<unsigned char>(size)};
  if (real(entry.output.data(), &size, filter_input.data(), static_cast<uLong>(filter_input.size()), level) != Z_OK)
    return;  // compress2 will fail on it again when libhdf5 asks, as it would have
  entry.output.resize(size);
  entry.input = std::move(filter_input);
  store().put(std::move(entry));
}

void forget_precompressed(std::uint64_t owner) { store().forget(owner); }

PrecompressionCounts precompression_counts() { return store().counts(); }

std::vector<unsigned char> hdf5_shuffled(const unsigned char* bytes, std::size_t size, std::size_t element_bytes) {
  std::vector<unsigned char> out(bytes, bytes + size);
  const std::size_t n = element_bytes > 0 ? size / element_bytes : 0;
  if (element_bytes <= 1 || n <= 1) return out;  // H5Z_filter_shuffle leaves these as they are
  for (std::size_t b = 0; b < element_bytes; ++b)
    for (std::size_t i = 0; i < n; ++i) out[b * n + i] = bytes[i * element_bytes + b];
  return out;
}

}  // namespace declash::io

// zlib's compress2, as every caller in the process (libhdf5's deflate filter above all) reaches it: the
// result a worker made for these exact bytes and level when there is one, else zlib's. Same contract:
// Z_BUF_ERROR when the result does not fit *dest_len.
extern "C" int compress2(Bytef* dest, uLongf* dest_len, const Bytef* source, uLong source_len, int level) {
  std::vector<unsigned char> made;
  if (declash::io::store().take(source, source_len, level, made)) {
    if (made.size() > *dest_len) return Z_BUF_ERROR;
    std::memcpy(dest, made.data(), made.size());
    *dest_len = static_cast<uLongf>(made.size());
    return Z_OK;
  }
  const declash::io::Compress2 real = declash::io::zlib_compress2();
  if (real == nullptr) {  // failing instead would make libhdf5 store chunks undeflated, silently
    std::fputs("declash: zlib's compress2 is not found behind declash's own (dlsym RTLD_NEXT)\n", stderr);
    std::abort();
  }
  return real(dest, dest_len, source, source_len, level);
}
