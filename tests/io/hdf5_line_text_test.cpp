// Tests of io/hdf5_line_text: the chunks deflated on worker threads and written with H5Dwrite_chunk give
// the file libhdf5's own deflate filter writes, byte for byte (whole chunks, a padded last chunk, a text
// shorter than one chunk), and the text reads back.

#include "io/hdf5_line_text.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>

#include "io/hdf5_handle.hpp"
#include "tests/support/temp_path.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;

// lines of numbers as a BVH file has them, so deflate has real work
std::string lines_of(std::size_t bytes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> value(-180.0, 180.0);
  std::string text;
  while (text.size() < bytes) {
    for (int k = 0; k < 12; ++k) (text += std::to_string(value(rng))) += k == 11 ? "\n" : " ";
  }
  return text;
}

std::string bytes_of(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// a file holding what write(group, dcpl) writes, with the writer's dcpl (no time stamps)
std::string file_written(const fs::path& file, const std::function<void(hid_t, hid_t)>& write) {
  {
    const h5::LibraryScope library;
    const h5::Handle f(H5Fcreate(file.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT));
    const h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
    H5Pset_obj_track_times(dcpl.get(), 0);
    write(f.get(), dcpl.get());
  }
  return bytes_of(file);
}

// what write_line_text wrote before it deflated the chunks itself: H5Dwrite through libhdf5's filter
void write_through_filter(hid_t group, const std::string& text, hid_t dcpl) {
  const hsize_t size = text.size(), max_size = H5S_UNLIMITED;
  const hsize_t chunk = std::max<hsize_t>(1, std::min<hsize_t>(size, hsize_t{1} << 20));
  const h5::Handle space(H5Screate_simple(1, &size, &max_size));
  const h5::Handle plist(H5Pcopy(dcpl));
  H5Pset_chunk(plist.get(), 1, &chunk);
  H5Pset_deflate(plist.get(), 6);
  const h5::Handle dataset(H5Dcreate2(group, "frame_text", H5T_STD_U8LE, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT));
  if (size > 0) {
    ASSERT_GE(H5Dwrite(dataset.get(), H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), 0);
  }
}

TEST(Hdf5LineText, ChunksDeflatedOnWorkersAreTheFilterBytes) {
  const fs::path dir = test_support::unique_temp_path("declash_line_text");
  fs::create_directories(dir);
  // 2.6 MiB: two whole chunks and a last one padded to 1 MiB; 300 kB: one chunk of the text's size
  for (const std::size_t bytes : {std::size_t{2'700'000}, std::size_t{300'000}, std::size_t{0}}) {
    const std::string text = lines_of(bytes);
    const std::string want = file_written(dir / "filter.h5", [&](hid_t g, hid_t dcpl) { write_through_filter(g, text, dcpl); });
    for (const int threads : {1, 3}) {
      const std::string got = file_written(dir / "own.h5", [&](hid_t g, hid_t dcpl) {
        write_line_text(g, "frame_text", std::string_view(text), dcpl, "test", threads);
      });
      EXPECT_TRUE(got == want) << bytes << " bytes, " << threads << " threads: the file differs from libhdf5's";
      const h5::LibraryScope library;
      const h5::Handle f(H5Fopen((dir / "own.h5").string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
      EXPECT_TRUE(read_joined_line_text(f.get(), "frame_text", "test") == text) << bytes << " bytes";
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace declash::io
