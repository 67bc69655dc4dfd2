// declash_read_bound FILE [SHARD_FRAMES]: the speed limit set by reading the input alone.
//
// Reads /frames/local_rotation [N][J][4] float32 of a declash.motion file with the HDF5 C API, in
// hyperslabs of SHARD_FRAMES frames (default 8192, the pipeline's default shard) into one buffer that is
// allocated and touched once before the clock starts, as the pipeline's reader reuses its buffers. No
// computation, one thread. Prints one JSON line with frames, seconds, frames_per_second and
// bytes_per_second, so perf/throughput.sh can set `check` beside it. A gzip file pays its inflate here too.

#include <hdf5.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

// the HDF5 handles this program opens, closed in reverse order
struct Handles {
  hid_t file = -1, dataset = -1, file_space = -1, memory_space = -1;
  ~Handles() {
    if (memory_space >= 0) H5Sclose(memory_space);
    if (file_space >= 0) H5Sclose(file_space);
    if (dataset >= 0) H5Dclose(dataset);
    if (file >= 0) H5Fclose(file);
  }
};

int fail(const char* path, const char* what) {
  std::fprintf(stderr, "declash_read_bound: %s: %s\n", path, what);
  return 66;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::fprintf(stderr, "usage: declash_read_bound FILE [SHARD_FRAMES]\n");
    return 64;
  }
  const char* path = argv[1];
  const long long shard_arg = argc == 3 ? std::atoll(argv[2]) : 8192;
  if (shard_arg <= 0) return fail(path, "SHARD_FRAMES must be positive");
  const auto shard = static_cast<hsize_t>(shard_arg);

  Handles h;
  h.file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
  if (h.file < 0) return fail(path, "cannot open");
  h.dataset = H5Dopen2(h.file, "/frames/local_rotation", H5P_DEFAULT);
  if (h.dataset < 0) return fail(path, "no /frames/local_rotation");
  h.file_space = H5Dget_space(h.dataset);
  hsize_t dims[3] = {0, 0, 0};
  if (H5Sget_simple_extent_ndims(h.file_space) != 3 || H5Sget_simple_extent_dims(h.file_space, dims, nullptr) != 3 ||
      dims[2] != 4)
    return fail(path, "/frames/local_rotation: expected [N,J,4]");
  const hsize_t frames = dims[0];
  const hsize_t frame_floats = dims[1] * 4;

  // the buffer is touched before timing: first-touch page faults are not the reader's cost (DESIGN §5)
  std::vector<float> buffer(static_cast<std::size_t>(shard * frame_floats), 0.0f);
  const hsize_t memory_dims[3] = {shard, dims[1], 4};
  h.memory_space = H5Screate_simple(3, memory_dims, nullptr);

  const auto start = std::chrono::steady_clock::now();
  double checksum = 0.0;
  for (hsize_t begin = 0; begin < frames; begin += shard) {
    const hsize_t count[3] = {begin + shard <= frames ? shard : frames - begin, dims[1], 4};
    const hsize_t offset[3] = {begin, 0, 0};
    const hsize_t zero[3] = {0, 0, 0};
    if (H5Sselect_hyperslab(h.file_space, H5S_SELECT_SET, offset, nullptr, count, nullptr) < 0 ||
        H5Sselect_hyperslab(h.memory_space, H5S_SELECT_SET, zero, nullptr, count, nullptr) < 0)
      return fail(path, "hyperslab selection failed");
    if (H5Dread(h.dataset, H5T_NATIVE_FLOAT, h.memory_space, h.file_space, H5P_DEFAULT, buffer.data()) < 0)
      return fail(path, "H5Dread failed");
    // one value per shard keeps the read observable without adding work per frame
    checksum += static_cast<double>(buffer[0]);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const double bytes = static_cast<double>(frames) * static_cast<double>(frame_floats) * 4.0;
  std::printf("{\"file\": \"%s\", \"frames\": %llu, \"joints\": %llu, \"shard_frames\": %llu, \"seconds\": %.6f, "
              "\"frames_per_second\": %.1f, \"bytes_per_second\": %.1f, \"checksum\": %.6g}\n",
              path, static_cast<unsigned long long>(frames), static_cast<unsigned long long>(dims[1]),
              static_cast<unsigned long long>(shard), seconds, static_cast<double>(frames) / seconds, bytes / seconds,
              checksum);
  return 0;
}
