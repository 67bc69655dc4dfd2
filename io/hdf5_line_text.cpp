#include "io/hdf5_line_text.hpp"

#include <zlib.h>

#include <algorithm>

#include "io/error.hpp"
#include "io/hdf5_handle.hpp"
#include "io/ordered_parallel.hpp"

namespace declash::io {

namespace {

constexpr int kLevel = 6;                      // deflate level of frame_text
constexpr hsize_t kChunkBytes = hsize_t{1} << 20;

// One chunk as libhdf5's deflate filter would store it: H5Z_filter_deflate calls zlib's compress2 at the
// dataset's level into a compressBound buffer, on the chunk padded to full size with the fill value (0),
// so the bytes are the same, but made on a worker thread instead of serially inside H5Dwrite.
std::string deflate_chunk(std::string_view text, std::size_t begin, std::size_t chunk) {
  std::string padded;
  std::string_view in = text.substr(begin, chunk);
  if (in.size() < chunk) {
    padded.assign(in);
    padded.resize(chunk, '\0');
    in = padded;
  }
  uLongf size = compressBound(static_cast<uLong>(in.size()));
  std::string out(size, '\0');
  const int status = compress2(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(in.data()),
                               static_cast<uLong>(in.size()), kLevel);
  if (status != Z_OK) throw Error(ErrorKind::write_failed, "deflate failed (zlib status " + std::to_string(status) + ")");
  out.resize(size);
  return out;
}

}  // namespace

void write_line_text(hid_t group, const char* name, const std::vector<std::string>& lines, hid_t dcpl,
                     const std::string& context, int threads) {
  std::string text;
  std::size_t bytes = 0;
  for (const std::string& line : lines) bytes += line.size() + 1;
  text.reserve(bytes);
  for (const std::string& line : lines) (text += line) += '\n';
  write_line_text(group, name, std::string_view(text), dcpl, context, threads);
}

void write_line_text(hid_t group, const char* name, std::string_view text, hid_t dcpl, const std::string& context,
                     int threads) {
  constexpr ErrorKind kWrite = ErrorKind::write_failed;
  const hsize_t size = text.size(), max_size = H5S_UNLIMITED;
  const hsize_t chunk = std::max<hsize_t>(1, std::min<hsize_t>(size, kChunkBytes));
  const h5::Handle space = h5::check_handle(H5Screate_simple(1, &size, &max_size), kWrite, context, "cannot create a dataspace");
  const h5::Handle plist = h5::check_handle(H5Pcopy(dcpl), kWrite, context, "cannot copy a plist");
  // the chunks are deflated here only when deflate is the dataset's one filter
  const bool own_deflate = H5Pget_nfilters(plist.get()) == 0;
  h5::check(H5Pset_chunk(plist.get(), 1, &chunk), kWrite, context, "cannot set the chunk shape");
  h5::check(H5Pset_deflate(plist.get(), kLevel), kWrite, context, "cannot set gzip");
  const h5::Handle dataset = h5::check_handle(
      H5Dcreate2(group, name, H5T_STD_U8LE, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT), kWrite, context,
      "cannot create the dataset");
  if (size == 0) return;
  if (!own_deflate) {
    h5::check(H5Dwrite(dataset.get(), H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), kWrite, context,
              "cannot write");
    return;
  }
  const std::size_t chunks = static_cast<std::size_t>((size + chunk - 1) / chunk);
  ordered_parallel<std::string>(
      chunks, threads, 4 * static_cast<std::size_t>(std::max(threads, 1)),
      [&](std::size_t c) { return deflate_chunk(text, c * chunk, chunk); },
      [&](std::size_t c, std::string&& packed) {
        const hsize_t offset = c * chunk;
        h5::check(H5Dwrite_chunk(dataset.get(), H5P_DEFAULT, 0, &offset, packed.size(), packed.data()), kWrite,
                  context + " chunk " + std::to_string(c), "cannot write");
      });
}

std::vector<std::string> read_line_text(hid_t group, const char* name, const std::string& context) {
  const std::string text = read_joined_line_text(group, name, context);
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t end = text.find('\n', pos);
    lines.emplace_back(text, pos, end - pos);
    pos = end + 1;
  }
  return lines;
}

std::string read_joined_line_text(hid_t group, const char* name, const std::string& context) {
  constexpr ErrorKind kBad = ErrorKind::bad_data;
  const h5::Handle dataset = h5::check_handle(H5Dopen2(group, name, H5P_DEFAULT), kBad, context, "cannot open");
  const h5::Handle space = h5::check_handle(H5Dget_space(dataset.get()), kBad, context, "cannot read the dataspace");
  const hssize_t size = H5Sget_simple_extent_npoints(space.get());
  if (size < 0 || H5Sget_simple_extent_ndims(space.get()) != 1)
    throw Error(kBad, context + ": expected a one-dimensional uint8 dataset");
  std::string text(static_cast<std::size_t>(size), '\0');
  if (size > 0)
    h5::check(H5Dread(dataset.get(), H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), kBad, context,
              "cannot read");
  if (!text.empty() && text.back() != '\n') throw Error(kBad, context + ": does not end with a line end");
  return text;
}

}  // namespace declash::io
