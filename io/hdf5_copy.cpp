#include "io/hdf5_copy.hpp"

#include <hdf5.h>

#include <algorithm>

namespace declash::io::h5 {

namespace {

constexpr ErrorKind kWrite = ErrorKind::write_failed;

// names of every attribute of an object, in increasing name order (a callback that cannot throw)
std::vector<std::string> attribute_names(hid_t object, const std::string& context) {
  std::vector<std::string> names;
  hsize_t index = 0;
  auto collect = [](hid_t, const char* name, const H5A_info_t*, void* data) noexcept -> herr_t {
    try {
      static_cast<std::vector<std::string>*>(data)->emplace_back(name);
      return 0;
    } catch (...) {
      return -1;
    }
  };
  check(H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, collect, &names), kWrite, context,
            "cannot list the input's attributes");
  return names;
}

// One attribute's value in memory. Variable-length parts (strings, sequences) are allocated by H5Aread;
// the destructor frees them however the copy ends, a failed create or write included (a scope guard:
// the buffer starts zeroed, so a read that fails half way leaves only null pointers beside real ones).
class AttributeValue {
 public:
  AttributeValue(hid_t type, hid_t space, std::size_t bytes) : type_(type), space_(space), bytes_(bytes, 0) {}
  ~AttributeValue() { H5Dvlen_reclaim(type_, space_, H5P_DEFAULT, bytes_.data()); }
  AttributeValue(const AttributeValue&) = delete;
  AttributeValue& operator=(const AttributeValue&) = delete;
  void* data() { return bytes_.data(); }

 private:
  hid_t type_;
  hid_t space_;
  std::vector<unsigned char> bytes_;
};

}  // namespace

// names of every link in a group, in increasing name order (a callback that cannot throw)
std::vector<std::string> link_names(hid_t group, const std::string& context) {
  std::vector<std::string> names;
  hsize_t index = 0;
  auto collect = [](hid_t, const char* name, const H5L_info_t*, void* data) noexcept -> herr_t {
    try {
      static_cast<std::vector<std::string>*>(data)->emplace_back(name);
      return 0;
    } catch (...) {
      return -1;
    }
  };
  check(H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &index, collect, &names), kWrite, context,
            "cannot list the input's objects");
  return names;
}

// copies every attribute of source onto target, values and types unchanged: read and written in the
// attribute's own type, so no value passes through a conversion (a float64 stays float64, bit for bit)
void copy_attributes(hid_t source, hid_t target, const std::string& context) {
  for (const std::string& name : attribute_names(source, context)) {
    const std::string where = context + " attribute " + name;
    const Handle in = check_handle(H5Aopen(source, name.c_str(), H5P_DEFAULT), kWrite, where, "cannot open");
    const Handle type = check_handle(H5Aget_type(in.get()), kWrite, where, "cannot read the type");
    const Handle space = check_handle(H5Aget_space(in.get()), kWrite, where, "cannot read the dataspace");
    const hssize_t points = H5Sget_simple_extent_npoints(space.get());
    if (points < 0) fail(kWrite, where, "cannot count the elements");
    AttributeValue value(type.get(), space.get(), H5Tget_size(type.get()) * static_cast<std::size_t>(std::max<hssize_t>(points, 1)));
    check(H5Aread(in.get(), type.get(), value.data()), kWrite, where, "cannot read");
    const Handle out = check_handle(
        H5Acreate2(target, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), kWrite, where,
        "cannot create");
    check(H5Awrite(out.get(), type.get(), value.data()), kWrite, where, "cannot write");
  }
}

// copies one link of source_group into target_group: objects by H5Ocopy, soft and external links as links
void copy_link(hid_t source_group, hid_t target_group, const std::string& name, const std::string& context) {
  H5L_info_t info;
  check(H5Lget_info(source_group, name.c_str(), &info, H5P_DEFAULT), kWrite, context, "cannot inspect link");
  if (info.type == H5L_TYPE_HARD) {
    check(H5Ocopy(source_group, name.c_str(), target_group, name.c_str(), H5P_DEFAULT, H5P_DEFAULT), kWrite,
              context, "cannot copy");
    return;
  }
  std::vector<char> value(info.u.val_size + 1, '\0');
  check(H5Lget_val(source_group, name.c_str(), value.data(), value.size(), H5P_DEFAULT), kWrite, context,
            "cannot read link");
  if (info.type == H5L_TYPE_SOFT) {
    check(H5Lcreate_soft(value.data(), target_group, name.c_str(), H5P_DEFAULT, H5P_DEFAULT), kWrite, context,
              "cannot create soft link");
  } else if (info.type == H5L_TYPE_EXTERNAL) {
    const char* file = nullptr;
    const char* object = nullptr;
    unsigned flags = 0;
    check(H5Lunpack_elink_val(value.data(), value.size(), &flags, &file, &object), kWrite, context,
              "cannot read external link");
    check(H5Lcreate_external(file, object, target_group, name.c_str(), H5P_DEFAULT, H5P_DEFAULT), kWrite,
              context, "cannot create external link");
  }
}

}  // namespace declash::io::h5
