#include "io/direct_rotations.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "io/error.hpp"
#include "io/hdf5_chunk_btree.hpp"
#include "io/hdf5_handle.hpp"
#include "io/hdf5_reader.hpp"

namespace declash::io {
namespace {

using h5::Handle;

// the file's user block size, or nonzero on any failure (then addresses could be relative to it)
hsize_t user_block(hid_t dataset) {
  const Handle file(H5Iget_file_id(dataset));
  if (!file.valid()) return 1;
  const Handle fcpl(H5Fget_create_plist(file.get()));
  hsize_t size = 1;
  if (!fcpl.valid() || H5Pget_userblock(fcpl.get(), &size) < 0) return 1;
  return size;
}

bool stored_as_float32_le(hid_t dataset) {
  const Handle type(H5Dget_type(dataset));
  return type.valid() && H5Tequal(type.get(), H5T_IEEE_F32LE) > 0;
}

// the dataset's dimensions, or empty on failure
std::vector<hsize_t> dimensions(hid_t dataset) {
  const Handle space(H5Dget_space(dataset));
  const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
  if (rank < 1 || rank > 8) return {};
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) != rank) return {};
  return dims;
}

// frames [begin, begin + count) through libhdf5, for the proof in try_open
bool read_through_hdf5(hid_t dataset, std::int64_t begin, std::int64_t count, const std::vector<hsize_t>& dims,
                       float* out) {
  std::vector<hsize_t> start(dims.size(), 0), extent = dims;
  start[0] = static_cast<hsize_t>(begin);
  extent[0] = static_cast<hsize_t>(count);
  const int rank = static_cast<int>(dims.size());
  const Handle file_space(H5Dget_space(dataset));
  const Handle memory_space(H5Screate_simple(rank, extent.data(), nullptr));
  return file_space.valid() && memory_space.valid() &&
         H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, extent.data(), nullptr) >= 0 &&
         H5Dread(dataset, H5T_NATIVE_FLOAT, memory_space.get(), file_space.get(), H5P_DEFAULT, out) >= 0;
}

// chunk k's record through libhdf5, false when it cannot say (a stored size above 4 GiB is refused too)
bool libhdf5_record(hid_t dataset, std::vector<hsize_t>& offset, std::int64_t k, std::int64_t chunk_frames,
                    IndexedChunk& record) {
  offset[0] = static_cast<hsize_t>(k * chunk_frames);
  unsigned mask = 0;
  haddr_t address = HADDR_UNDEF;
  hsize_t size = 0;
  if (H5Dget_chunk_info_by_coord(dataset, offset.data(), &mask, &address, &size) < 0 || address == HADDR_UNDEF ||
      size > UINT32_MAX)
    return false;
  record = IndexedChunk{offset[0], address, static_cast<std::uint32_t>(size), mask};
  return true;
}

// Every chunk's record, chunk k at k. libhdf5 1.10's H5Dget_chunk_info_by_coord iterates the index from
// its first chunk per call (82 us a lookup at 9,766 chunks: 0.8 s per dataset), so the index is walked
// once instead (io/hdf5_chunk_btree.hpp) and the walk trusted only when libhdf5 agrees: the first and
// the last chunk's records exactly, the stored size of every kSizeStride-th chunk
// (H5Dget_chunk_storage_size, a true index lookup, but 1-5 us each: all 9,766 chunks of a 10 M-frame
// file's two datasets were 50 ms of a check's fixed cost, twice), and the sum of all stored sizes
// (H5Dget_storage_size, one pass over the index). Otherwise, or for another index format, libhdf5 per
// chunk as before. False when a chunk is not allocated.
constexpr std::int64_t kSizeStride = 16;

bool chunk_records(int fd, std::uint64_t file_size, hid_t dataset, const std::vector<hsize_t>& chunk,
                   std::int64_t chunks, std::vector<IndexedChunk>& records) {
  const auto chunk_frames = static_cast<std::int64_t>(chunk[0]);
  std::vector<hsize_t> offset(chunk.size(), 0);
  auto agrees = [&](std::int64_t k) {
    const IndexedChunk& walked = records[static_cast<std::size_t>(k)];
    IndexedChunk theirs;
    return libhdf5_record(dataset, offset, k, chunk_frames, theirs) && theirs.first_row == walked.first_row &&
           theirs.address == walked.address && theirs.bytes == walked.bytes && theirs.mask == walked.mask;
  };
  bool walked = walk_chunk_btree(fd, file_size, dataset, chunk, static_cast<std::size_t>(chunks), records) &&
                records.size() == static_cast<std::size_t>(chunks);
  hsize_t walked_bytes = 0;
  for (std::int64_t k = 0; walked && k < chunks; ++k) {
    const IndexedChunk& r = records[static_cast<std::size_t>(k)];
    offset[0] = static_cast<hsize_t>(k * chunk_frames);
    walked = r.first_row == offset[0];
    walked_bytes += r.bytes;
    hsize_t size = 0;
    if (walked && k % kSizeStride == 0)
      walked = H5Dget_chunk_storage_size(dataset, offset.data(), &size) >= 0 && size == r.bytes;
  }
  if (walked && H5Dget_storage_size(dataset) == walked_bytes && agrees(0) && agrees(chunks - 1)) return true;
  records.resize(static_cast<std::size_t>(chunks));
  for (std::int64_t k = 0; k < chunks; ++k)
    if (!libhdf5_record(dataset, offset, k, chunk_frames, records[static_cast<std::size_t>(k)])) return false;
  return true;
}

}  // namespace

bool decodable_pipeline(hid_t dcpl, ChunkPipeline& pipeline) {
  const int filters = H5Pget_nfilters(dcpl);
  if (filters < 0 || filters > 2) return false;
  H5Z_filter_t ids[2] = {H5Z_FILTER_NONE, H5Z_FILTER_NONE};
  unsigned first_value[2] = {0, 0};
  std::size_t value_counts[2] = {0, 0};
  for (int i = 0; i < filters; ++i) {
    unsigned flags = 0, config = 0, values[8] = {0};
    std::size_t value_count = 8;
    ids[i] = H5Pget_filter2(dcpl, static_cast<unsigned>(i), &flags, &value_count, values, 0, nullptr, &config);
    first_value[i] = values[0];
    value_counts[i] = value_count;
  }
  pipeline = ChunkPipeline{};
  if (filters > 0 && ids[filters - 1] == H5Z_FILTER_DEFLATE && value_counts[filters - 1] == 1 && first_value[filters - 1] <= 9)
    pipeline.deflate_level = static_cast<int>(first_value[filters - 1]);
  if (filters == 0) return true;
  if (filters == 1 && ids[0] == H5Z_FILTER_DEFLATE) {
    pipeline.deflate = true;
    return true;
  }
  // the shuffle's element size is set from the type when the dataset is created: float32's 4
  if (filters == 2 && ids[0] == H5Z_FILTER_SHUFFLE && ids[1] == H5Z_FILTER_DEFLATE && value_counts[0] >= 1 &&
      first_value[0] == sizeof(float)) {
    pipeline.shuffle = pipeline.deflate = true;
    pipeline.element_bytes = sizeof(float);
    return true;
  }
  return false;
}

DirectRotations::DirectRotations(std::string path, std::string name, int fd, std::int64_t frames, std::size_t row_floats)
    : path_(std::move(path)), name_(std::move(name)), fd_(fd), frames_(frames), frame_bytes_(row_floats * sizeof(float)) {}

DirectRotations::~DirectRotations() { ::close(fd_); }

std::unique_ptr<DirectRotations> DirectRotations::try_open(const std::string& path, hid_t dataset, std::int64_t frames,
                                                           int joints) {
  if (joints <= 0) return nullptr;
  return try_open(path, dataset, "/frames/local_rotation", frames, static_cast<std::size_t>(joints) * 4);
}

std::unique_ptr<DirectRotations> DirectRotations::try_open(const std::string& path, hid_t dataset, const std::string& name,
                                                           std::int64_t frames, std::size_t row_floats) {
  if (frames <= 0 || row_floats == 0 || !stored_as_float32_le(dataset) || user_block(dataset) != 0) return nullptr;
  const std::vector<hsize_t> dims = dimensions(dataset);
  if (dims.empty() || dims[0] != static_cast<hsize_t>(frames)) return nullptr;
  std::size_t row = 1;
  for (std::size_t i = 1; i < dims.size(); ++i) row *= static_cast<std::size_t>(dims[i]);
  if (row != row_floats) return nullptr;
  const Handle dcpl(H5Dget_create_plist(dataset));
  ChunkPipeline pipeline;
  if (!dcpl.valid() || !decodable_pipeline(dcpl.get(), pipeline)) return nullptr;
  // decodable_pipeline accepts none, deflate, or shuffle then deflate
  const bool filtered = pipeline.deflate;
  const unsigned all_filters = (1u << ((pipeline.shuffle ? 1 : 0) + (pipeline.deflate ? 1 : 0))) - 1;

  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return nullptr;
  std::unique_ptr<DirectRotations> direct(new DirectRotations(path, name, fd, frames, row_floats));
  direct->pipeline_ = pipeline;
  struct stat st {};
  if (::fstat(fd, &st) != 0) return nullptr;
  const auto file_size = static_cast<std::uint64_t>(st.st_size);
  const std::uint64_t frame_bytes = direct->frame_bytes_;
  auto inside = [&](haddr_t address, std::uint64_t bytes) {
    return address != HADDR_UNDEF && address <= file_size && bytes <= file_size - address;
  };

  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout == H5D_CONTIGUOUS && !filtered) {
    const haddr_t address = H5Dget_offset(dataset);
    if (!inside(address, static_cast<std::uint64_t>(frames) * frame_bytes)) return nullptr;
    direct->contiguous_address_ = address;
  } else if (layout == H5D_CHUNKED) {
    std::vector<hsize_t> chunk(dims.size(), 0);
    if (H5Pget_chunk(dcpl.get(), static_cast<int>(dims.size()), chunk.data()) != static_cast<int>(dims.size()) ||
        chunk[0] == 0)
      return nullptr;
    for (std::size_t i = 1; i < dims.size(); ++i)
      if (chunk[i] != dims[i]) return nullptr;  // a chunk must hold whole rows
    const auto chunk_frames = static_cast<std::int64_t>(chunk[0]);
    const std::int64_t chunks = (frames + chunk_frames - 1) / chunk_frames;
    const std::uint64_t chunk_bytes = static_cast<std::uint64_t>(chunk_frames) * frame_bytes;
    // what a stored chunk may take: exactly its bytes unfiltered; deflated, at least 1/1032 of them
    // (deflate's best ratio) and at most a little more than them (HDF5 stores an incompressible chunk
    // without deflate; zlib's worst case is 5 bytes per 16 KiB block and 6 bytes of frame)
    if (chunk_bytes > std::uint64_t{1} << 30) return nullptr;
    const std::uint64_t least_stored = filtered ? std::max<std::uint64_t>(1, chunk_bytes / kMaxDeflateRatio) : chunk_bytes;
    const std::uint64_t most_stored = filtered ? chunk_bytes + chunk_bytes / 1024 + 64 : chunk_bytes;
    // all chunks allocated and inside the file needs at least chunks x least_stored bytes of file: a
    // hostile header claiming billions of frames is refused here, before one index lookup per chunk
    if (static_cast<std::uint64_t>(chunks) > file_size / least_stored) return nullptr;
    direct->chunk_frames_ = chunk_frames;
    direct->chunk_.resize(static_cast<std::size_t>(chunks));
    std::vector<IndexedChunk> records;
    if (!chunk_records(fd, file_size, dataset, chunk, chunks, records))
      return nullptr;  // a chunk unallocated (fill values): libhdf5 knows what to do
    for (std::int64_t k = 0; k < chunks; ++k) {
      const IndexedChunk& r = records[static_cast<std::size_t>(k)];
      if (r.bytes < least_stored || r.bytes > most_stored || !inside(r.address, r.bytes) || (r.mask & ~all_filters) != 0)
        return nullptr;  // odd or corrupt: libhdf5 knows what to do
      Chunk& c = direct->chunk_[static_cast<std::size_t>(k)];
      c.address = r.address;
      c.bytes = r.bytes;
      c.mask = r.mask;
      if (direct->stored_plain(c) && r.bytes != chunk_bytes) return nullptr;
    }
  } else {
    return nullptr;
  }

  // proof: the first and the last frame read both ways are the same bytes
  std::vector<float> mine(row_floats), theirs(row_floats);
  for (const std::int64_t f : {std::int64_t{0}, frames - 1}) {
    try {
      direct->read(f, 1, mine.data());
    } catch (const Error&) {
      return nullptr;
    }
    if (!read_through_hdf5(dataset, f, 1, dims, theirs.data()) ||
        std::memcmp(mine.data(), theirs.data(), row_floats * sizeof(float)) != 0)
      return nullptr;
  }
  return direct;
}

bool DirectRotations::stored_plain(const Chunk& c) const {
  return !pipeline_.deflate || ((c.mask & pipeline_.deflate_bit()) != 0 && (!pipeline_.shuffle || (c.mask & pipeline_.shuffle_bit()) != 0));
}

void DirectRotations::read_bytes(std::uint64_t address, std::size_t bytes, char* out, std::int64_t first_frame,
                                 std::int64_t chunk) const {
  std::size_t done = 0;
  while (done < bytes) {
    const ssize_t got = ::pread(fd_, out + done, bytes - done, static_cast<off_t>(address + done));
    if (got > 0) {
      done += static_cast<std::size_t>(got);
      continue;
    }
    if (got < 0 && errno == EINTR) continue;
    const std::string what = chunk >= 0 ? "chunk " + std::to_string(chunk) + " (frames from " + std::to_string(first_frame) + ")"
                                        : "frame " + std::to_string(first_frame + static_cast<std::int64_t>(done / frame_bytes_));
    throw Error(ErrorKind::bad_data, path_ + ":" + name_ + ": cannot read " + what +
                                         (got < 0 ? std::string(" (") + std::strerror(errno) + ")"
                                                  : std::string(" (the file ends early)")));
  }
}

void DirectRotations::read(std::int64_t begin, std::int64_t count, float* out) const {
  char* bytes = reinterpret_cast<char*>(out);
  if (chunk_frames_ == 0) {
    read_bytes(contiguous_address_ + static_cast<std::uint64_t>(begin) * frame_bytes_,
               static_cast<std::size_t>(count) * frame_bytes_, bytes, begin, -1);
    return;
  }
  // per chunk the range touches: one pread of the rows wanted, or of the stored chunk, then decoded
  const std::size_t chunk_bytes = static_cast<std::size_t>(chunk_frames_) * frame_bytes_;
  std::int64_t frame = begin;
  const std::int64_t end = begin + count;
  while (frame < end) {
    const std::int64_t k = frame / chunk_frames_;
    const std::int64_t within = frame - k * chunk_frames_;
    const std::int64_t take = std::min(end, (k + 1) * chunk_frames_) - frame;
    const Chunk& c = chunk_[static_cast<std::size_t>(k)];
    char* target = bytes + static_cast<std::size_t>(frame - begin) * frame_bytes_;
    const std::size_t first = static_cast<std::size_t>(within) * frame_bytes_;
    const std::size_t wanted = static_cast<std::size_t>(take) * frame_bytes_;
    if (stored_plain(c)) {
      read_bytes(c.address + first, wanted, target, frame, -1);
    } else {
      unsigned char* stored = stored_chunk_buffer(c.bytes);
      read_bytes(c.address, c.bytes, reinterpret_cast<char*>(stored), k * chunk_frames_, k);
      const std::string problem = decode_chunk_bytes(pipeline_, c.mask, stored, c.bytes, chunk_bytes, first, wanted,
                                                     reinterpret_cast<unsigned char*>(target));
      if (!problem.empty()) {
        const std::int64_t chunk_begin = k * chunk_frames_;
        throw Error(ErrorKind::bad_data, path_ + ":" + name_ + ": chunk " + std::to_string(k) + " (frames [" +
                                             std::to_string(chunk_begin) + ", " +
                                             std::to_string(std::min(frames_, chunk_begin + chunk_frames_)) +
                                             "), " + std::to_string(c.bytes) + " bytes at offset " +
                                             std::to_string(c.address) + ") is corrupt: " + problem);
      }
    }
    frame += take;
  }
}

}  // namespace declash::io
