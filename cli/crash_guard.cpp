#include "cli/crash_guard.hpp"

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>

#include "cli/exit_codes.hpp"
#include "cli/fault_injection.hpp"
#include "engine/pipeline/shard_context.hpp"
#include "io/input_guard.hpp"

namespace declash::cli {
namespace {

constexpr int kFatalSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};

// async-signal-safe pieces only from here to on_fatal_signal: write, unlink, _exit, pause
void say(const char* text) {
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

void say_number(std::int64_t value) {
  char digits[24];
  char* p = digits + sizeof digits;
  *--p = '\0';
  const bool negative = value < 0;
  auto magnitude = negative ? static_cast<std::uint64_t>(-(value + 1)) + 1 : static_cast<std::uint64_t>(value);
  do {
    *--p = static_cast<char>('0' + magnitude % 10);
    magnitude /= 10;
  } while (magnitude != 0);
  if (negative) *--p = '-';
  say(p);
}

// removes the writer's unfinished output, if any, and says so
void remove_temporary_and_say() {
  io::InputGuardState& s = io::input_guard_state();
  if (!s.has_temporary.load()) return;
  ::unlink(s.temporary);
  say("; the unfinished output was removed");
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

// " while computing frames [a, b)" when this thread is in the pipeline's compute stage
void say_shard() {
  const engine::ShardMarker& shard = engine::current_shard;
  if (!shard.active) return;
  say(" while computing the shard of frames [");
  say_number(shard.begin);
  say(", ");
  say_number(shard.begin + shard.count);
  say(")");
}

[[noreturn]] void report_internal_error(const char* what) {
  say("declash: error: internal error: ");
  say(what);
  say_shard();
  say(" (a bug in declash, not in the input");
  remove_temporary_and_say();
  say(")\n");
  ::_exit(kExitSoftware);
}

std::atomic<bool> g_reporting{false};

void on_fatal_signal(int signal) {
  // one report: a second thread that faults meanwhile waits for the first one's _exit
  if (g_reporting.exchange(true))
    for (;;) ::pause();
  if (output_write_failed()) {
    say("declash: error: ");
    say(io::input_guard_state().temporary);
    say(": writing the output failed (file size limit or disk full)");
    remove_temporary_and_say();
    say("\n");
    ::_exit(kExitIoError);
  }
  if (const char* path = io::parsing_input_on_this_thread()) {
    say("declash: error: ");
    say(path);
    say(": corrupt: the HDF5 library failed while reading it (");
    say(io::signal_name(signal));
    remove_temporary_and_say();
    say(")\n");
    ::_exit(kExitDataError);
  }
  report_internal_error(io::signal_name(signal));
}

// an exception nobody caught (thrown from a noexcept function or a destructor, say): the same report,
// with what the exception said instead of glibc's two-line abort
void on_terminate() {
  if (g_reporting.exchange(true))
    for (;;) ::pause();
  std::string what = "uncaught exception";
  try {
    if (const std::exception_ptr current = std::current_exception()) std::rethrow_exception(current);
  } catch (const std::exception& e) {
    what += ": ";
    what += e.what();
  } catch (...) {
  }
  report_internal_error(what.c_str());
}

alignas(16) char g_alternate_stack[64 * 1024];

}  // namespace

void install_crash_guard() {
  io::prepare_hdf5_library();
  install_fault_injection();
  stack_t alternate{};
  alternate.ss_sp = g_alternate_stack;
  alternate.ss_size = sizeof g_alternate_stack;
  ::sigaltstack(&alternate, nullptr);
  struct sigaction action {};
  action.sa_handler = on_fatal_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_ONSTACK;
  for (const int signal : kFatalSignals) ::sigaction(signal, &action, nullptr);
  std::set_terminate(on_terminate);
}

}  // namespace declash::cli
