#include "io/npz_reader.hpp"

#include <fcntl.h>
#include <libdeflate.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zip.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "io/error.hpp"
#include "io/zip_directory.hpp"

namespace declash::io {
namespace {

std::string zip_message(zip_error_t* error) {
  const char* text = zip_error_strerror(error);
  return text != nullptr ? text : "unknown zip error";
}

struct FileCloser {
  void operator()(zip_file_t* f) const { zip_fclose(f); }
};
using ZipFile = std::unique_ptr<zip_file_t, FileCloser>;

// deflate's largest ratio is about 1032:1; a member claiming more is left to libzip's stream, so the
// one-call inflate never allocates more than the archive's bytes can fill
constexpr std::uint64_t kMaxDeflateRatio = 1032;

// each thread's decompressor and buffers (a deflated member's packed and inflated bytes), grown to the
// largest member seen and then reused
struct InflateScratch {
  struct Free {
    void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
  };
  std::unique_ptr<libdeflate_decompressor, Free> decompressor{libdeflate_alloc_decompressor()};
  std::string packed, plain;
};
InflateScratch& inflate_scratch() {
  thread_local InflateScratch scratch;
  return scratch;
}

// a scratch string at least n bytes long (grown, never shrunk: only new bytes are zero-filled)
char* sized(std::string& s, std::size_t n) {
  if (s.size() < n) s.resize(n);
  return s.data();
}
// `data` exactly n bytes long, to be overwritten: a recycled buffer of the same size is not zero-filled
char* exactly(std::string& data, std::size_t n) {
  data.resize(n);
  return data.data();
}

}  // namespace

struct NpzReader::Impl {
  std::string name;
  std::string bytes;  // the archive for open_memory (libzip reads it in place)
  zip_t* archive = nullptr;
  std::vector<NpzMember> members;
  std::vector<zip_uint64_t> index;  // libzip index of each member
  // where a member's bytes start when they can be read without libzip's stream
  struct Place {
    bool direct = false;
    std::uint64_t data_start = 0;
    std::uint64_t compressed_size = 0;
    std::uint32_t crc = 0;
  };
  std::vector<Place> places;
  int fd = -1;  // open_file: the archive again, for pread
  ZipBytes bytes_at;

  ~Impl() {
    if (archive != nullptr) zip_discard(archive);
    if (fd >= 0) ::close(fd);
  }
  std::string where(int member) const { return name + ":" + members[static_cast<std::size_t>(member)].key; }
  [[noreturn]] void archive_error(const std::string& where, const std::string& what) const {
    throw Error(ErrorKind::bad_data, where + ": " + what + ": " + zip_strerror(archive));
  }
  void list();
  ZipFile open(int member) const;
  // reads up to n bytes; fewer only at the member's end
  std::size_t read_some(zip_file_t* f, char* out, std::size_t n, int member) const;
  template <class ReadSome>
  NpyHeader read_header(ReadSome&& read_some, int member) const;
  void locate();
  [[noreturn]] void corrupt(int member, const std::string& why) const {
    throw Error(ErrorKind::bad_data, where(member) + ": cannot read the zip member (truncated or corrupt?): " + why);
  }
  NpyHeader read_stored(int member, std::string* data) const;
  NpyHeader read_deflated(int member, std::string& data) const;
};

// the places of the members whose central directory entry agrees with libzip's listing in every field
void NpzReader::Impl::locate() {
  places.assign(members.size(), Place{});
  const std::optional<std::vector<ZipEntryPlace>> directory = read_zip_directory(bytes_at);
  if (!directory || directory->size() != static_cast<std::size_t>(zip_get_num_entries(archive, 0))) return;
  for (std::size_t m = 0; m < members.size(); ++m) {
    const ZipEntryPlace& e = (*directory)[static_cast<std::size_t>(index[m])];
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(archive, index[m], 0, &st) != 0) continue;
    const zip_uint64_t needed = ZIP_STAT_NAME | ZIP_STAT_SIZE | ZIP_STAT_COMP_SIZE | ZIP_STAT_CRC | ZIP_STAT_COMP_METHOD;
    if ((st.valid & needed) != needed || st.name == nullptr || e.name != st.name || e.size != st.size ||
        e.compressed_size != st.comp_size || e.crc != st.crc || e.method != st.comp_method)
      continue;
    if (e.method == ZIP_CM_STORE ? e.compressed_size != e.size : e.size > kMaxDeflateRatio * e.compressed_size + 64) continue;
    const std::optional<std::uint64_t> start = zip_data_start(bytes_at, e);
    if (!start) continue;
    places[m] = {true, *start, e.compressed_size, e.crc};
  }
}

void NpzReader::Impl::list() {
  const zip_int64_t count = zip_get_num_entries(archive, 0);
  if (count < 0) throw Error(ErrorKind::bad_data, name + ": cannot list the zip archive");
  for (zip_int64_t i = 0; i < count; ++i) {
    zip_stat_t st;
    zip_stat_init(&st);
    if (zip_stat_index(archive, static_cast<zip_uint64_t>(i), 0, &st) != 0)
      archive_error(name + ": member " + std::to_string(i), "cannot read its zip entry");
    const std::string member = st.name != nullptr ? st.name : "";
    if (!member.empty() && member.back() == '/') continue;  // a folder entry holds nothing
    if (member.size() < 5 || member.compare(member.size() - 4, 4, ".npy") != 0)
      throw Error(ErrorKind::bad_data, name + ": member '" + member + "' (index " + std::to_string(i) +
                                           ") is not a .npy array; an .npz holds only .npy members");
    if (st.comp_method != ZIP_CM_STORE && st.comp_method != ZIP_CM_DEFLATE)
      throw Error(ErrorKind::bad_data, name + ":" + member + ": compression method " + std::to_string(st.comp_method) +
                                           " is not supported (only stored and deflated, as NumPy writes)");
    if (st.encryption_method != ZIP_EM_NONE)
      throw Error(ErrorKind::bad_data, name + ":" + member + ": encrypted members are not supported");
    NpzMember m;
    m.key = member.substr(0, member.size() - 4);
    m.size = st.size;
    m.compressed = st.comp_method == ZIP_CM_DEFLATE;
    for (const NpzMember& other : members)
      if (other.key == m.key) throw Error(ErrorKind::bad_data, name + ": key '" + m.key + "' appears twice");
    members.push_back(m);
    index.push_back(static_cast<zip_uint64_t>(i));
  }
}

ZipFile NpzReader::Impl::open(int member) const {
  zip_file_t* f = zip_fopen_index(archive, index[static_cast<std::size_t>(member)], 0);
  if (f == nullptr) archive_error(where(member), "cannot open the zip member");
  return ZipFile(f);
}

std::size_t NpzReader::Impl::read_some(zip_file_t* f, char* out, std::size_t n, int member) const {
  std::size_t done = 0;
  while (done < n) {
    const zip_int64_t got = zip_fread(f, out + done, n - done);
    if (got < 0) {
      const char* why = zip_file_strerror(f);
      throw Error(ErrorKind::bad_data, where(member) + ": cannot read the zip member (truncated or corrupt?): " +
                                           std::string(why != nullptr ? why : "read error"));
    }
    if (got == 0) break;
    done += static_cast<std::size_t>(got);
  }
  return done;
}

NpzReader::NpzReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
NpzReader::NpzReader(NpzReader&&) noexcept = default;
NpzReader& NpzReader::operator=(NpzReader&&) noexcept = default;
NpzReader::~NpzReader() = default;

NpzReader NpzReader::open_file(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->name = path;
  int code = 0;
  impl->archive = zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code);
  if (impl->archive == nullptr) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    const std::string what = zip_message(&error);
    zip_error_fini(&error);
    const ErrorKind kind = code == ZIP_ER_NOENT || code == ZIP_ER_OPEN || code == ZIP_ER_READ ? ErrorKind::missing_input
                                                                                              : ErrorKind::bad_data;
    throw Error(kind, path + ": " + (kind == ErrorKind::bad_data ? "not a valid .npz (zip) archive: " : "cannot open: ") + what);
  }
  impl->list();
  impl->fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  struct stat st {};
  if (impl->fd >= 0 && ::fstat(impl->fd, &st) == 0) impl->bytes_at = ZipBytes::file(impl->fd, static_cast<std::uint64_t>(st.st_size));
  impl->locate();  // an empty ZipBytes (open failed) finds no directory: libzip's stream then reads
  return NpzReader(std::move(impl));
}

NpzReader NpzReader::open_memory(std::string bytes, const std::string& name) {
  auto impl = std::make_unique<Impl>();
  impl->name = name;
  impl->bytes = std::move(bytes);
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* source = zip_source_buffer_create(impl->bytes.data(), impl->bytes.size(), 0, &error);
  if (source != nullptr) impl->archive = zip_open_from_source(source, ZIP_RDONLY | ZIP_CHECKCONS, &error);
  if (impl->archive == nullptr) {
    if (source != nullptr) zip_source_free(source);
    const std::string what = zip_message(&error);
    zip_error_fini(&error);
    throw Error(ErrorKind::bad_data, name + ": not a valid .npz (zip) archive: " + what);
  }
  zip_error_fini(&error);
  impl->list();
  impl->bytes_at = ZipBytes::memory(impl->bytes);
  impl->locate();
  return NpzReader(std::move(impl));
}

const std::string& NpzReader::name() const { return impl_->name; }
const std::vector<NpzMember>& NpzReader::members() const { return impl_->members; }

int NpzReader::find(const std::string& key) const {
  for (std::size_t i = 0; i < impl_->members.size(); ++i)
    if (impl_->members[i].key == key) return static_cast<int>(i);
  return -1;
}

// the member's .npy header from an open member, its size checked against the zip entry's
template <class ReadSome>
NpyHeader NpzReader::Impl::read_header(ReadSome&& read_some, int member) const {
  std::string prefix(12, '\0');
  prefix.resize(read_some(prefix.data(), prefix.size()));
  const std::size_t length = npy_header_length(prefix);
  if (length == 0) throw Error(ErrorKind::bad_data, where(member) + ": truncated .npy header");
  if (length > (1u << 20)) throw Error(ErrorKind::bad_data, where(member) + ": .npy header of " + std::to_string(length) + " bytes is implausible");
  if (length < prefix.size()) throw Error(ErrorKind::bad_data, where(member) + ": malformed .npy header length");
  const std::size_t have = prefix.size();
  prefix.resize(length);
  prefix.resize(have + read_some(prefix.data() + have, length - have));
  NpyHeader header = parse_npy_header(prefix, where(member));
  const std::uint64_t size = members[static_cast<std::size_t>(member)].size;
  if (size < header.data_offset || size - header.data_offset != header.data_bytes())
    throw Error(ErrorKind::bad_data, where(member) + ": member size disagrees with its .npy header: " +
                                         std::to_string(size - std::min<std::uint64_t>(size, header.data_offset)) +
                                         " data bytes, but dtype " + header.descr + " shape " + header.shape_text() +
                                         " needs " + std::to_string(header.data_bytes()));
  return header;
}

// a stored member straight from the archive: the header, then (data given) the data with one read into
// *data and the CRC-32 of both checked
NpyHeader NpzReader::Impl::read_stored(int member, std::string* data) const {
  const Place& place = places[static_cast<std::size_t>(member)];
  std::uint64_t at = 0;
  std::uint32_t crc = 0;
  const auto read_some = [&](char* out, std::size_t n) {
    n = static_cast<std::size_t>(std::min<std::uint64_t>(n, place.compressed_size - at));
    const std::size_t got = bytes_at.read_at(place.data_start + at, out, n);
    if (got != n) corrupt(member, "the file ends inside the member");
    crc = static_cast<std::uint32_t>(libdeflate_crc32(crc, out, got));
    at += got;
    return got;
  };
  const NpyHeader header = read_header(read_some, member);
  if (data == nullptr) return header;
  const auto n = static_cast<std::size_t>(header.data_bytes());
  const std::size_t got = read_some(exactly(*data, n), n);
  if (got != n || at != place.compressed_size)
    throw Error(ErrorKind::bad_data, where(member) + ": member size disagrees with its zip header (" + std::to_string(got) +
                                         " data bytes read, " + std::to_string(n) + " declared)");
  if (crc != place.crc) corrupt(member, "CRC error");
  return header;
}

// a deflated member inflated whole in one libdeflate call into the thread's buffer, its CRC-32 checked,
// then the data copied out
NpyHeader NpzReader::Impl::read_deflated(int member, std::string& data) const {
  const Place& place = places[static_cast<std::size_t>(member)];
  const std::uint64_t size = members[static_cast<std::size_t>(member)].size;
  InflateScratch& s = inflate_scratch();
  if (s.decompressor == nullptr) throw Error(ErrorKind::bad_data, where(member) + ": libdeflate could not allocate a decompressor");
  const auto packed_bytes = static_cast<std::size_t>(place.compressed_size);
  if (bytes_at.read_at(place.data_start, sized(s.packed, packed_bytes), packed_bytes) != packed_bytes)
    corrupt(member, "the file ends inside the member");
  char* plain = sized(s.plain, static_cast<std::size_t>(size));
  // no actual-size pointer: libdeflate then insists on exactly `size` bytes (LIBDEFLATE_SHORT_OUTPUT)
  const libdeflate_result r =
      libdeflate_deflate_decompress(s.decompressor.get(), s.packed.data(), packed_bytes, plain, static_cast<std::size_t>(size), nullptr);
  if (r != LIBDEFLATE_SUCCESS)
    corrupt(member, r == LIBDEFLATE_BAD_DATA ? "invalid deflate stream"
                    : r == LIBDEFLATE_SHORT_OUTPUT ? "inflates to fewer bytes than its zip entry declares"
                                                   : "inflates to more bytes than its zip entry declares");
  if (static_cast<std::uint32_t>(libdeflate_crc32(0, plain, static_cast<std::size_t>(size))) != place.crc) corrupt(member, "CRC error");
  std::uint64_t at = 0;
  const NpyHeader header = read_header(
      [&](char* out, std::size_t n) {
        n = static_cast<std::size_t>(std::min<std::uint64_t>(n, size - at));
        std::memcpy(out, plain + at, n);
        at += n;
        return n;
      },
      member);  // checks size - data_offset == data_bytes
  data.assign(plain + header.data_offset, static_cast<std::size_t>(header.data_bytes()));
  return header;
}

NpyHeader NpzReader::header(int member) const {
  const Impl& impl = *impl_;
  if (impl.places[static_cast<std::size_t>(member)].direct && !impl.members[static_cast<std::size_t>(member)].compressed)
    return impl.read_stored(member, nullptr);
  ZipFile f = impl.open(member);
  return impl.read_header([&](char* out, std::size_t n) { return impl.read_some(f.get(), out, n, member); }, member);
}

bool NpzReader::reads_directly(int member) const { return impl_->places[static_cast<std::size_t>(member)].direct; }

NpyArray NpzReader::read(int member) const {
  NpyArray array;
  array.header = read_into(member, array.data);
  return array;
}

NpyHeader NpzReader::read_into(int member, std::string& data) const {
  const Impl& impl = *impl_;
  if (impl.places[static_cast<std::size_t>(member)].direct)
    return impl.members[static_cast<std::size_t>(member)].compressed ? impl.read_deflated(member, data)
                                                                     : impl.read_stored(member, &data);
  ZipFile f = impl.open(member);
  const NpyHeader header = impl.read_header([&](char* out, std::size_t n) { return impl.read_some(f.get(), out, n, member); },
                                            member);  // checks the sizes before the allocation
  const auto n = static_cast<std::size_t>(header.data_bytes());
  const std::size_t got = impl.read_some(f.get(), exactly(data, n), n, member);
  char extra = 0;
  if (got != n || impl.read_some(f.get(), &extra, 1, member) != 0)
    throw Error(ErrorKind::bad_data, impl.where(member) + ": member size disagrees with its zip header (" +
                                         std::to_string(got) + " data bytes read, " + std::to_string(n) + " declared)");
  return header;
}

}  // namespace declash::io
