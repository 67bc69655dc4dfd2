#include "cli/crash_guard.hpp"

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <thread>

#include "cli/exit_codes.hpp"
#include "io/input_guard.hpp"

namespace declash::cli {
namespace {

// async-signal-safe pieces only: write, unlink, _exit
void say(const char* text) {
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

void remove_temporary() {
  io::InputGuardState& s = io::input_guard_state();
  if (s.has_temporary.load()) ::unlink(s.temporary);
}

[[noreturn]] void fail_on_corrupt_input(const char* path, const char* what) {
  remove_temporary();
  say("declash: error: ");
  say(path);
  say(": ");
  say(what);
  say(" (the file is corrupt; libhdf5 cannot read it safely)\n");
  ::_exit(kExitDataError);
}

// libhdf5 also crashes after a failed write; a temporary at the file size limit or on a full disk
// tells that case apart from a corrupt input
bool output_write_failed() {
  io::InputGuardState& s = io::input_guard_state();
  if (!s.has_temporary.load()) return false;
  struct stat st {};
  if (::stat(s.temporary, &st) != 0) return false;
  struct rlimit limit {};
  if (::getrlimit(RLIMIT_FSIZE, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY &&
      static_cast<rlim_t>(st.st_size) + 65536 >= limit.rlim_cur)
    return true;
  struct statvfs fs {};
  return ::statvfs(s.temporary, &fs) == 0 && fs.f_bavail == 0;
}

void on_fatal_signal(int signal) {
  if (output_write_failed()) {
    say("declash: error: ");
    say(io::input_guard_state().temporary);
    say(": writing the output failed (file size limit or disk full)\n");
    remove_temporary();
    ::_exit(kExitIoError);
  }
  const char* path = io::input_guard_state().parsing_path.load();
  if (path != nullptr) fail_on_corrupt_input(path, "the HDF5 library crashed while reading this file");
  remove_temporary();
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

// watches HDF5 opens: libhdf5 can spin forever on a corrupt metadata cache
void watch_opens() {
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    const io::InputGuardState& s = io::input_guard_state();
    const std::int64_t since = s.opening_since_ms.load();
    if (since == 0) continue;
    const auto now = std::chrono::duration_cast<std::chrono::milliseconds>(
        std::chrono::steady_clock::now().time_since_epoch()).count();
    const char* path = s.parsing_path.load();
    if (path != nullptr && now - since > kOpenTimeoutSeconds * 1000)
      fail_on_corrupt_input(path, "the HDF5 library did not finish opening this file in 8 s");
  }
}

}  // namespace

void install_crash_guard() {
  io::prepare_hdf5_library();
  struct sigaction action {};
  action.sa_handler = on_fatal_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGSEGV, &action, nullptr);
  sigaction(SIGBUS, &action, nullptr);
  std::thread(watch_opens).detach();
}

}  // namespace declash::cli
