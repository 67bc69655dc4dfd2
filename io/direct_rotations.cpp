#include "io/direct_rotations.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "io/error.hpp"
#include "io/hdf5_handle.hpp"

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

// frames [begin, begin + count) through libhdf5, for the proof in try_open
bool read_through_hdf5(hid_t dataset, std::int64_t begin, std::int64_t count, int joints, float* out) {
  const hsize_t start[3] = {static_cast<hsize_t>(begin), 0, 0};
  const hsize_t extent[3] = {static_cast<hsize_t>(count), static_cast<hsize_t>(joints), 4};
  const Handle file_space(H5Dget_space(dataset));
  const Handle memory_space(H5Screate_simple(3, extent, nullptr));
  return file_space.valid() && memory_space.valid() &&
         H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, extent, nullptr) >= 0 &&
         H5Dread(dataset, H5T_NATIVE_FLOAT, memory_space.get(), file_space.get(), H5P_DEFAULT, out) >= 0;
}

}  // namespace

DirectRotations::DirectRotations(std::string path, int fd, std::int64_t frames, int joints)
    : path_(std::move(path)), fd_(fd), frames_(frames), frame_bytes_(static_cast<std::size_t>(joints) * 4 * sizeof(float)) {}

DirectRotations::~DirectRotations() { ::close(fd_); }

std::unique_ptr<DirectRotations> DirectRotations::try_open(const std::string& path, hid_t dataset, std::int64_t frames,
                                                           int joints) {
  if (frames <= 0 || joints <= 0 || !stored_as_float32_le(dataset) || user_block(dataset) != 0) return nullptr;
  const Handle dcpl(H5Dget_create_plist(dataset));
  if (!dcpl.valid() || H5Pget_nfilters(dcpl.get()) != 0) return nullptr;

  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return nullptr;
  std::unique_ptr<DirectRotations> direct(new DirectRotations(path, fd, frames, joints));
  struct stat st {};
  if (::fstat(fd, &st) != 0) return nullptr;
  const auto file_size = static_cast<std::uint64_t>(st.st_size);
  const std::uint64_t frame_bytes = direct->frame_bytes_;
  auto inside = [&](haddr_t address, std::uint64_t bytes) {
    return address != HADDR_UNDEF && address <= file_size && bytes <= file_size - address;
  };

  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout == H5D_CONTIGUOUS) {
    const haddr_t address = H5Dget_offset(dataset);
    if (!inside(address, static_cast<std::uint64_t>(frames) * frame_bytes)) return nullptr;
    direct->contiguous_address_ = address;
  } else if (layout == H5D_CHUNKED) {
    hsize_t chunk[3] = {0, 0, 0};
    if (H5Pget_chunk(dcpl.get(), 3, chunk) != 3 || chunk[0] == 0 || chunk[1] != static_cast<hsize_t>(joints) ||
        chunk[2] != 4)
      return nullptr;
    const auto chunk_frames = static_cast<std::int64_t>(chunk[0]);
    const std::int64_t chunks = (frames + chunk_frames - 1) / chunk_frames;
    // all chunks allocated and inside the file needs at least chunks x chunk bytes of file: a hostile
    // header claiming billions of frames is refused here, before one index lookup per chunk
    const std::uint64_t chunk_bytes = static_cast<std::uint64_t>(chunk_frames) * frame_bytes;
    if (static_cast<std::uint64_t>(chunks) > file_size / chunk_bytes) return nullptr;
    direct->chunk_frames_ = chunk_frames;
    direct->chunk_address_.resize(static_cast<std::size_t>(chunks));
    for (std::int64_t k = 0; k < chunks; ++k) {
      const hsize_t offset[3] = {static_cast<hsize_t>(k * chunk_frames), 0, 0};
      unsigned filter_mask = 0;
      haddr_t address = HADDR_UNDEF;
      hsize_t size = 0;
      if (H5Dget_chunk_info_by_coord(dataset, offset, &filter_mask, &address, &size) < 0 ||
          size != static_cast<hsize_t>(chunk_frames) * frame_bytes || !inside(address, size))
        return nullptr;  // unallocated (fill values), odd or corrupt: libhdf5 knows what to do
      direct->chunk_address_[static_cast<std::size_t>(k)] = address;
    }
  } else {
    return nullptr;
  }

  // proof: the first and the last frame read both ways are the same bytes
  const std::size_t floats = static_cast<std::size_t>(joints) * 4;
  std::vector<float> mine(floats), theirs(floats);
  for (const std::int64_t f : {std::int64_t{0}, frames - 1}) {
    try {
      direct->read(f, 1, mine.data());
    } catch (const Error&) {
      return nullptr;
    }
    if (!read_through_hdf5(dataset, f, 1, joints, theirs.data()) ||
        std::memcmp(mine.data(), theirs.data(), floats * sizeof(float)) != 0)
      return nullptr;
  }
  return direct;
}

void DirectRotations::read_bytes(std::uint64_t address, std::size_t bytes, char* out, std::int64_t first_frame) const {
  std::size_t done = 0;
  while (done < bytes) {
    const ssize_t got = ::pread(fd_, out + done, bytes - done, static_cast<off_t>(address + done));
    if (got > 0) {
      done += static_cast<std::size_t>(got);
      continue;
    }
    if (got < 0 && errno == EINTR) continue;
    const std::int64_t frame = first_frame + static_cast<std::int64_t>(done / frame_bytes_);
    throw Error(ErrorKind::bad_data, path_ + ":/frames/local_rotation: cannot read frame " + std::to_string(frame) +
                                         (got < 0 ? std::string(" (") + std::strerror(errno) + ")"
                                                  : std::string(" (the file ends early)")));
  }
}

void DirectRotations::read(std::int64_t begin, std::int64_t count, float* out) const {
  char* bytes = reinterpret_cast<char*>(out);
  if (chunk_frames_ == 0) {
    read_bytes(contiguous_address_ + static_cast<std::uint64_t>(begin) * frame_bytes_,
               static_cast<std::size_t>(count) * frame_bytes_, bytes, begin);
    return;
  }
  // one pread per chunk the range touches; chunks hold whole frames in order
  std::int64_t frame = begin;
  const std::int64_t end = begin + count;
  while (frame < end) {
    const std::int64_t chunk = frame / chunk_frames_;
    const std::int64_t within = frame - chunk * chunk_frames_;
    const std::int64_t take = std::min(end, (chunk + 1) * chunk_frames_) - frame;
    read_bytes(chunk_address_[static_cast<std::size_t>(chunk)] + static_cast<std::uint64_t>(within) * frame_bytes_,
               static_cast<std::size_t>(take) * frame_bytes_, bytes + static_cast<std::size_t>(frame - begin) * frame_bytes_,
               frame);
    frame += take;
  }
}

}  // namespace declash::io
