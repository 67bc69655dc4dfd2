#include "io/hdf5_handle.hpp"

#include <hdf5.h>

#include <cstdlib>
#include <cstring>
#include <mutex>
#include <type_traits>

#include "engine/assert.hpp"

namespace declash::io::h5 {

static_assert(std::is_same_v<Id, hid_t>, "io::h5::Id must be hid_t");
static_assert(std::is_same_v<herr_t, int> && std::is_same_v<htri_t, int>, "herr_t and htri_t must be int");

namespace {

std::recursive_mutex& library_mutex() {
  static std::recursive_mutex mutex;
  return mutex;
}

thread_local int lock_depth = 0;  // LibraryLocks this thread holds

}  // namespace

bool library_calls_serialised() {
  static const bool serialised = [] {
    const char* forced = std::getenv("DECLASH_HDF5_LOCK");
    if (forced != nullptr && std::strcmp(forced, "1") == 0) return true;
    hbool_t thread_safe = 0;
    // unknown counts as unsafe: the lock costs little, a race costs a corrupt file
    return H5is_library_threadsafe(&thread_safe) < 0 || !thread_safe;
  }();
  return serialised;
}

LibraryLock::LibraryLock() {
  if (!library_calls_serialised()) return;
  library_mutex().lock();
  locked_ = true;
  ++lock_depth;
}

LibraryLock::~LibraryLock() {
  if (!locked_) return;
  --lock_depth;
  library_mutex().unlock();
}

bool library_lock_held() { return !library_calls_serialised() || lock_depth > 0; }

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    reset();
    id_ = other.id_;
    other.id_ = -1;
  }
  return *this;
}

bool Handle::close() {
  if (id_ < 0) return true;
  const hid_t id = id_;
  id_ = -1;
  const LibraryLock lock;  // handles also die outside entry points (a reader's members, unwinding)
  herr_t status = 0;
  // each kind of identifier has its own close; H5Idec_ref would hide a failed final flush of a file
  switch (H5Iget_type(id)) {
    case H5I_FILE: status = H5Fclose(id); break;
    case H5I_GROUP: status = H5Gclose(id); break;
    case H5I_DATASET: status = H5Dclose(id); break;
    case H5I_DATASPACE: status = H5Sclose(id); break;
    case H5I_DATATYPE: status = H5Tclose(id); break;
    case H5I_ATTR: status = H5Aclose(id); break;
    case H5I_GENPROP_LST: status = H5Pclose(id); break;
    default: status = H5Idec_ref(id) < 0 ? -1 : 0; break;
  }
  return status >= 0;
}

ErrorPrinterGuard::ErrorPrinterGuard() {
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  if (H5Eget_auto2(H5E_DEFAULT, &func, &data) >= 0) {
    saved_func_ = reinterpret_cast<void*>(func);
    saved_data_ = data;
  }
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

ErrorPrinterGuard::~ErrorPrinterGuard() {
  H5Eset_auto2(H5E_DEFAULT, reinterpret_cast<H5E_auto2_t>(saved_func_), saved_data_);
}

namespace {

// collects "function(): description" for each stack entry, outermost call first
herr_t collect_entry(unsigned n, const H5E_error2_t* entry, void* client) {
  auto* text = static_cast<std::string*>(client);
  if (n > 0) *text += "; ";
  *text += entry->func_name != nullptr ? entry->func_name : "?";
  *text += "(): ";
  *text += entry->desc != nullptr ? entry->desc : "";
  // the minor message says what went wrong when the description does not
  char minor[128] = {0};
  if (H5Eget_msg(entry->min_num, nullptr, minor, sizeof(minor)) > 0) {
    *text += " (";
    *text += minor;
    *text += ")";
  }
  return 0;
}

}  // namespace

std::string error_stack() {
  const hid_t stack = H5Eget_current_stack();
  if (stack < 0) return {};
  std::string text;
  if (H5Eget_num(stack) > 0) H5Ewalk2(stack, H5E_WALK_DOWNWARD, collect_entry, &text);
  H5Eclose_stack(stack);
  return text.empty() ? text : " [HDF5: " + text + "]";
}

void fail(ErrorKind kind, const std::string& context, const std::string& what) {
  throw Error(kind, context + ": " + what + error_stack());
}

Id check(Id id, ErrorKind kind, const std::string& context, const char* what) {
  DECLASH_ASSERT(library_lock_held());
  if (id < 0) fail(kind, context, what);
  return id;
}

int check(int value, ErrorKind kind, const std::string& context, const char* what) {
  DECLASH_ASSERT(library_lock_held());
  if (value < 0) fail(kind, context, what);
  return value;
}

}  // namespace declash::io::h5
