// What looking up the address of every chunk of /frames/local_rotation costs, four ways (CPU time of
// this thread, so a loaded machine does not inflate it): libhdf5's H5Dget_chunk_info by index and
// H5Dget_chunk_info_by_coord (what io/direct_rotations did before; both iterate the index from its first
// chunk on every call in libhdf5 1.10.8), H5Dget_chunk_storage_size (a true index lookup, but no
// address), and one walk of the B-tree by io/hdf5_chunk_btree. Also counts the chunks whose walked record
// differs from by_coord's (must be 0).
//   declash_chunk_lookup_cost FILE.h5 [--skip-quadratic]

#include <fcntl.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "io/hdf5_chunk_btree.hpp"

namespace {

double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// CPU seconds of one call of f
double timed(const std::function<void()>& f) {
  const double start = thread_seconds();
  f();
  return thread_seconds() - start;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE.h5 [--skip-quadratic]\n", argv[0]);
    return 64;
  }
  const bool skip_quadratic = argc > 2 && std::strcmp(argv[2], "--skip-quadratic") == 0;
  const hid_t file = H5Fopen(argv[1], H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t dataset = file < 0 ? -1 : H5Dopen2(file, "/frames/local_rotation", H5P_DEFAULT);
  if (dataset < 0) return 66;
  const hid_t space = H5Dget_space(dataset);
  const hid_t dcpl = H5Dget_create_plist(dataset);
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank)), chunk(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  if (H5Pget_chunk(dcpl, rank, chunk.data()) != rank) return 65;
  const std::size_t chunks = static_cast<std::size_t>((dims[0] + chunk[0] - 1) / chunk[0]);
  std::printf("%s: %llu frames, chunks of %llu, %zu chunks\n", argv[1], static_cast<unsigned long long>(dims[0]),
              static_cast<unsigned long long>(chunk[0]), chunks);

  struct Record {
    haddr_t address = 0;
    hsize_t size = 0;
    unsigned mask = 0;
  };
  std::vector<Record> by_index(chunks), by_coord(chunks);
  std::vector<hsize_t> offset(dims.size(), 0);
  const auto report = [&](const char* what, double seconds) {
    std::printf("  %-44s %9.3f ms total %9.3f us/chunk\n", what, 1e3 * seconds, 1e6 * seconds / static_cast<double>(chunks));
  };
  if (!skip_quadratic) {
    report("H5Dget_chunk_info (by index)", timed([&] {
             for (std::size_t k = 0; k < chunks; ++k) {
               Record& r = by_index[k];
               H5Dget_chunk_info(dataset, space, k, offset.data(), &r.mask, &r.address, &r.size);
             }
           }));
    report("H5Dget_chunk_info_by_coord (before)", timed([&] {
             for (std::size_t k = 0; k < chunks; ++k) {
               offset[0] = k * chunk[0];
               Record& r = by_coord[k];
               H5Dget_chunk_info_by_coord(dataset, offset.data(), &r.mask, &r.address, &r.size);
             }
           }));
  }
  std::vector<hsize_t> sizes(chunks);
  report("H5Dget_chunk_storage_size (no address)", timed([&] {
           for (std::size_t k = 0; k < chunks; ++k) {
             offset[0] = k * chunk[0];
             H5Dget_chunk_storage_size(dataset, offset.data(), &sizes[k]);
           }
         }));
  std::vector<declash::io::IndexedChunk> walked;
  bool ok = false;
  report("io/hdf5_chunk_btree walk (after)", timed([&] {
           const int fd = ::open(argv[1], O_RDONLY | O_CLOEXEC);
           struct stat st {};
           ok = fd >= 0 && ::fstat(fd, &st) == 0 &&
                declash::io::walk_chunk_btree(fd, static_cast<std::uint64_t>(st.st_size), dataset, chunk, chunks, walked);
           if (fd >= 0) ::close(fd);
         }));
  if (!ok || walked.size() != chunks) {
    std::printf("  walk failed (%zu records)\n", walked.size());
    return 1;
  }
  std::size_t differ = 0;
  for (std::size_t k = 0; k < chunks; ++k) {
    const declash::io::IndexedChunk& w = walked[k];
    bool same = w.first_row == k * chunk[0] && w.bytes == sizes[k];
    if (!skip_quadratic) {
      same = same && w.address == by_coord[k].address && w.bytes == by_coord[k].size && w.mask == by_coord[k].mask &&
             w.address == by_index[k].address;
    }
    differ += same ? 0 : 1;
  }
  std::printf("  chunks whose walked record differs from libhdf5's: %zu\n", differ);
  H5Pclose(dcpl);
  H5Sclose(space);
  H5Dclose(dataset);
  H5Fclose(file);
  return differ == 0 ? 0 : 1;
}
