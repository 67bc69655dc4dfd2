#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "io/error.hpp"
#include "io/input_guard.hpp"

namespace declash::io {
namespace {

namespace fs = std::filesystem;

constexpr int kMaxSymlinkHops = 40;  // as the kernel's ELOOP limit

std::string folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

// fsync of a file or folder opened read-only (Linux allows it on both)
bool sync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | flags);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

[[noreturn]] void fail_commit(const std::string& temporary, const std::string& shown, const std::string& what) {
  const std::string reason = std::strerror(errno);
  std::remove(temporary.c_str());
  throw Error(ErrorKind::write_failed, shown + ": " + what + ": " + reason);
}

}  // namespace

std::string write_target(const std::string& path) {
  std::string current = path;
  for (int hop = 0; hop < kMaxSymlinkHops; ++hop) {
    std::error_code error;
    if (!fs::is_symlink(fs::symlink_status(current, error))) return current;
    const fs::path link = fs::read_symlink(current, error);
    if (error) return current;
    current = link.is_absolute() ? link.string() : (fs::path(current).parent_path() / link).string();
  }
  return current;
}

std::string temporary_path(const std::string& target) {
  return target + ".tmp-" + std::to_string(static_cast<long long>(::getpid()));
}

void commit_temporary(const std::string& temporary, const std::string& target, const std::string& shown) {
  // the data must be on disk before the name points at it, and the new name on disk before we return
  if (!sync_path(temporary, 0)) fail_commit(temporary, shown, "cannot fsync " + temporary);
  if (std::rename(temporary.c_str(), target.c_str()) != 0)
    fail_commit(temporary, shown, "cannot rename " + temporary + " into place");
  committed_outputs().fetch_add(1);
  if (!sync_path(folder_of(target), O_DIRECTORY))
    throw Error(ErrorKind::write_failed, shown + ": cannot fsync the folder " + folder_of(target) + ": " +
                                             std::strerror(errno));
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string target = write_target(path);
  const std::string temporary = temporary_path(target);
  register_temporary_output(temporary);
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) {
    unregister_temporary_output();
    throw Error(ErrorKind::cannot_create, path + ": cannot create " + temporary + ": " + std::strerror(errno));
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) {
    unregister_temporary_output();
    fail_commit(temporary, path, "write failed");
  }
  try {
    commit_temporary(temporary, target, path);
  } catch (...) {
    unregister_temporary_output();
    throw;
  }
  unregister_temporary_output();
}

std::vector<std::string> remove_stale_temporaries(const std::string& target) {
  std::vector<std::string> removed;
  const fs::path folder = folder_of(target);
  const std::string prefix = fs::path(target).filename().string() + ".tmp-";
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, error)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto pid = static_cast<pid_t>(std::stol(digits));
    // only a process that is gone: a live one (or one we may not signal) may still be writing
    if (pid <= 0 || pid == ::getpid() || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    std::error_code remove_error;
    if (fs::remove(entry.path(), remove_error)) removed.push_back(entry.path().string());
  }
  return removed;
}

std::atomic<int>& committed_outputs() {
  static std::atomic<int> count{0};
  return count;
}

}  // namespace declash::io
