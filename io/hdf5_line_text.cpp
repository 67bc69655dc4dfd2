#include "io/hdf5_line_text.hpp"

#include <algorithm>

#include "io/error.hpp"
#include "io/hdf5_handle.hpp"

namespace declash::io {

void write_line_text(hid_t group, const char* name, const std::vector<std::string>& lines, hid_t dcpl,
                     const std::string& context) {
  constexpr ErrorKind kWrite = ErrorKind::write_failed;
  std::string text;
  std::size_t bytes = 0;
  for (const std::string& line : lines) bytes += line.size() + 1;
  text.reserve(bytes);
  for (const std::string& line : lines) (text += line) += '\n';
  const hsize_t size = text.size(), max_size = H5S_UNLIMITED;
  const hsize_t chunk = std::max<hsize_t>(1, std::min<hsize_t>(size, hsize_t{1} << 20));
  const h5::Handle space = h5::check_handle(H5Screate_simple(1, &size, &max_size), kWrite, context, "cannot create a dataspace");
  const h5::Handle plist = h5::check_handle(H5Pcopy(dcpl), kWrite, context, "cannot copy a plist");
  h5::check(H5Pset_chunk(plist.get(), 1, &chunk), kWrite, context, "cannot set the chunk shape");
  h5::check(H5Pset_deflate(plist.get(), 6), kWrite, context, "cannot set gzip");
  const h5::Handle dataset = h5::check_handle(
      H5Dcreate2(group, name, H5T_STD_U8LE, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT), kWrite, context,
      "cannot create the dataset");
  if (size > 0)
    h5::check(H5Dwrite(dataset.get(), H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data()), kWrite, context,
              "cannot write");
}

std::vector<std::string> read_line_text(hid_t group, const char* name, const std::string& context) {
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
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    const std::size_t end = text.find('\n', pos);
    lines.emplace_back(text, pos, end - pos);
    pos = end + 1;
  }
  return lines;
}

}  // namespace declash::io
