#include "io/npz_reader.hpp"

#include <zip.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "io/error.hpp"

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

}  // namespace

struct NpzReader::Impl {
  std::string name;
  std::string bytes;  // the archive for open_memory (libzip reads it in place)
  zip_t* archive = nullptr;
  std::vector<NpzMember> members;
  std::vector<zip_uint64_t> index;  // libzip index of each member

  ~Impl() {
    if (archive != nullptr) zip_discard(archive);
  }
  std::string where(int member) const { return name + ":" + members[static_cast<std::size_t>(member)].key; }
  [[noreturn]] void archive_error(const std::string& where, const std::string& what) const {
    throw Error(ErrorKind::bad_data, where + ": " + what + ": " + zip_strerror(archive));
  }
  void list();
  ZipFile open(int member) const;
  // reads up to n bytes; fewer only at the member's end
  std::size_t read_some(zip_file_t* f, char* out, std::size_t n, int member) const;
  NpyHeader read_header(zip_file_t* f, int member) const;
};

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
NpyHeader NpzReader::Impl::read_header(zip_file_t* f, int member) const {
  std::string prefix(12, '\0');
  prefix.resize(read_some(f, prefix.data(), prefix.size(), member));
  const std::size_t length = npy_header_length(prefix);
  if (length == 0) throw Error(ErrorKind::bad_data, where(member) + ": truncated .npy header");
  if (length > (1u << 20)) throw Error(ErrorKind::bad_data, where(member) + ": .npy header of " + std::to_string(length) + " bytes is implausible");
  if (length < prefix.size()) throw Error(ErrorKind::bad_data, where(member) + ": malformed .npy header length");
  const std::size_t have = prefix.size();
  prefix.resize(length);
  prefix.resize(have + read_some(f, prefix.data() + have, length - have, member));
  NpyHeader header = parse_npy_header(prefix, where(member));
  const std::uint64_t size = members[static_cast<std::size_t>(member)].size;
  if (size < header.data_offset || size - header.data_offset != header.data_bytes())
    throw Error(ErrorKind::bad_data, where(member) + ": member size disagrees with its .npy header: " +
                                         std::to_string(size - std::min<std::uint64_t>(size, header.data_offset)) +
                                         " data bytes, but dtype " + header.descr + " shape " + header.shape_text() +
                                         " needs " + std::to_string(header.data_bytes()));
  return header;
}

NpyHeader NpzReader::header(int member) const {
  ZipFile f = impl_->open(member);
  return impl_->read_header(f.get(), member);
}

NpyArray NpzReader::read(int member) const {
  const Impl& impl = *impl_;
  NpyArray array;
  ZipFile f = impl.open(member);
  array.header = impl.read_header(f.get(), member);  // checks the sizes before the allocation
  array.data.resize(static_cast<std::size_t>(array.header.data_bytes()));
  const std::size_t got = impl.read_some(f.get(), array.data.data(), array.data.size(), member);
  char extra = 0;
  if (got != array.data.size() || impl.read_some(f.get(), &extra, 1, member) != 0)
    throw Error(ErrorKind::bad_data, impl.where(member) + ": member size disagrees with its zip header (" +
                                         std::to_string(got) + " data bytes read, " + std::to_string(array.data.size()) + " declared)");
  return array;
}

}  // namespace declash::io
