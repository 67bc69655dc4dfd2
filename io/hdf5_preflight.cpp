#include "io/hdf5_preflight.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <new>
#include <stdexcept>

#include "io/error.hpp"
#include "io/hdf5_metadata_walk.hpp"
#include "io/stats_reader.hpp"
#include "io/hdf5_reader.hpp"
#include "io/input_guard.hpp"

// RLIMIT_AS cannot work under the sanitizers, which reserve terabytes of shadow memory up front
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DECLASH_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define DECLASH_SANITIZED 1
#endif
#endif
#ifndef DECLASH_SANITIZED
#define DECLASH_SANITIZED 0
#endif

namespace declash::io {
namespace {

// what the child sends back: one byte of outcome, the error kind, the message length, the message
enum class Outcome : char { valid = 'v', error = 'e', out_of_memory = 'm', internal = 'i' };

struct ChildReport {
  Outcome outcome = Outcome::valid;
  int kind = 0;
  std::string message;
};

std::string encode(const ChildReport& r) {
  std::string bytes(1, static_cast<char>(r.outcome));
  const std::uint32_t fields[2] = {static_cast<std::uint32_t>(r.kind), static_cast<std::uint32_t>(r.message.size())};
  bytes.append(reinterpret_cast<const char*>(fields), sizeof fields);
  return bytes + r.message;
}

// false when the bytes are not one whole report (the child died while writing, or never wrote)
bool decode(const std::string& bytes, ChildReport& r) {
  constexpr std::size_t kHead = 1 + 2 * sizeof(std::uint32_t);
  if (bytes.size() < kHead) return false;
  std::uint32_t fields[2];
  std::memcpy(fields, bytes.data() + 1, sizeof fields);
  if (bytes.size() != kHead + fields[1]) return false;
  r.outcome = static_cast<Outcome>(bytes[0]);
  r.kind = static_cast<int>(fields[0]);
  r.message = bytes.substr(kHead);
  return true;
}

void write_all(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

// bytes of address space mapped now (the first field of /proc/self/statm, in pages)
std::int64_t mapped_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::int64_t pages = 0;
  statm >> pages;
  return pages * static_cast<std::int64_t>(::sysconf(_SC_PAGESIZE));
}

// The child: open, validate, walk and close the file, report, _exit. Runs in a fork of a process that
// may have had other threads, so it uses libhdf5, the reader and malloc only.
[[noreturn]] void run_child(const std::vector<PreflightInput>& inputs, volatile std::uint32_t* reading, int report_fd,
                            int stderr_fd, pid_t parent, std::int64_t address_limit) {
  // default actions, so that the parent sees the signal that ended the child; no core files
  for (const int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGXCPU})
    ::signal(s, SIG_DFL);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  // the child dies with the thread that forked it, so a killed caller leaves no spinning child behind
  ::prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (::getppid() != parent) ::_exit(1);
  const rlimit no_core{0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
  if (address_limit > 0) {
    const rlimit limit{static_cast<rlim_t>(address_limit), static_cast<rlim_t>(address_limit)};
    ::setrlimit(RLIMIT_AS, &limit);
  }
  ::dup2(stderr_fd, STDERR_FILENO);

  // the caller's temporary output is not the child's to remove; the caller's fault hooks are not the child's
  InputGuardState& guard = input_guard_state();
  guard.has_temporary.store(false);
  guard.parsing_fault.store(nullptr);

  ChildReport report;
  try {
    if (const FaultHook fault = guard.preflight_fault.load()) fault();
    // closed again before reporting: libhdf5 frees what it parsed, which is where heap corruption it
    // caused while parsing is detected (glibc aborts in free)
    // a check --frames-out file has no /frames: then the statistics reader alone validates what it holds
    // the report reads the per-frame statistics (their chunk indexes are walked, not their data) and
    // sampled frames through the direct reader (one inflate by libdeflate per sampled chunk)
    for (std::uint32_t i = 0; i < inputs.size(); ++i) {
      *reading = i;  // the caller blames this file if the child dies from here on
      const std::string& path = inputs[i].path;
      const PreflightScope scope = inputs[i].scope;
      if (scope != PreflightScope::statistics || read_stored_stats(path, FrameColumns::chunk_index).has_frames) {
        const bool sampled = scope == PreflightScope::sampled_frames;
        Hdf5Reader reader(path, !sampled);
        walk_input_metadata(reader, scope == PreflightScope::reader_and_copies);
      }
    }
  } catch (const Error& e) {
    report = {Outcome::error, static_cast<int>(e.kind()), e.what()};
  } catch (const std::bad_alloc&) {
    report = {Outcome::out_of_memory, 0, ""};
  } catch (const std::exception& e) {
    report = {Outcome::internal, 0, e.what()};
  } catch (...) {
    report = {Outcome::internal, 0, "unknown exception"};
  }
  write_all(report_fd, encode(report));
  ::_exit(0);
}

// the child's last line on stderr (glibc's "munmap_chunk(): invalid pointer", a sanitizer's summary)
std::string last_line(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size == 0) return "";
  const off_t from = st.st_size > 4096 ? st.st_size - 4096 : 0;
  std::string text(static_cast<std::size_t>(st.st_size - from), '\0');
  const ssize_t got = ::pread(fd, text.data(), text.size(), from);
  text.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  const std::size_t start = text.find_last_of('\n');
  if (start != std::string::npos) text = text.substr(start + 1);
  return text.size() > 200 ? text.substr(0, 200) + "..." : text;
}

// in sanitizer builds the child's whole report is worth seeing: it may be a bug in the reader
void forward_stderr(int fd) {
  if (!DECLASH_SANITIZED) return;
  char buffer[4096];
  off_t offset = 0;
  for (ssize_t n; (n = ::pread(fd, buffer, sizeof buffer, offset)) > 0; offset += n) {
    const ssize_t ignored = ::write(STDERR_FILENO, buffer, static_cast<std::size_t>(n));
    (void)ignored;
  }
}

[[noreturn]] void fail_corrupt(const std::string& path, const std::string& detail) {
  throw Error(ErrorKind::bad_data, path + ": corrupt: the HDF5 library failed while reading it (" + detail +
                                       "); declash read it in a separate process, so nothing was harmed");
}

class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() { reset(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

// reads the child's report until it closes the pipe or the deadline passes; false on the deadline
bool read_report(int fd, double deadline_seconds, std::string& bytes) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(deadline_seconds);
  char buffer[4096];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return false;
    pollfd p{fd, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<std::int64_t>(left.count() + 1, 1 << 30)));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;  // the loop's deadline check decides
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return true;
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
}

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return status;
}

}  // namespace

double preflight_deadline_scale() {
  const char* text = std::getenv("DECLASH_PREFLIGHT_DEADLINE_SCALE");
  if (text == nullptr || *text == '\0') return 1.0;
  char* end = nullptr;
  errno = 0;
  const double scale = std::strtod(text, &end);
  if (errno != 0 || *end != '\0' || !(scale >= 1.0 && scale <= 1000.0))
    throw std::invalid_argument(std::string("DECLASH_PREFLIGHT_DEADLINE_SCALE: expected a number from 1 to 1000, got \"") +
                                text + "\"");
  return scale;
}

double preflight_deadline_seconds(std::int64_t file_bytes) {
  return 5.0 + static_cast<double>(std::max<std::int64_t>(file_bytes, 0)) / double(32 << 20);
}

std::int64_t preflight_memory_bytes(std::int64_t file_bytes) {
  return (std::int64_t{1} << 30) + 2 * std::max<std::int64_t>(file_bytes, 0);
}

namespace {

// one child for all of inputs (preflight_hdf5_input is the case of one)
void preflight_files(const std::vector<PreflightInput>& inputs, const PreflightLimits& limits) {
  if (inputs.empty()) return;
  double deadline = 0.0;
  std::int64_t budget = 0;
  for (const PreflightInput& input : inputs) {
    struct stat st {};
    const std::int64_t file_bytes = ::stat(input.path.c_str(), &st) == 0 ? static_cast<std::int64_t>(st.st_size) : 0;
    deadline += preflight_deadline_seconds(file_bytes);
    budget += preflight_memory_bytes(file_bytes);
  }
  deadline = limits.deadline_seconds > 0 ? limits.deadline_seconds : deadline * preflight_deadline_scale();
  if (limits.memory_bytes > 0) budget = limits.memory_bytes;
  const std::int64_t address_limit = DECLASH_SANITIZED ? 0 : mapped_bytes() + budget;
  // which input the child is reading: a word of memory the fork shares with this process
  const std::string& first = inputs.front().path;
  void* shared = ::mmap(nullptr, sizeof(std::uint32_t), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  if (shared == MAP_FAILED)
    throw std::runtime_error(first + ": cannot start the preflight process (mmap: " + std::strerror(errno) + ")");
  const std::unique_ptr<void, void (*)(void*)> unmap(shared, [](void* p) { ::munmap(p, sizeof(std::uint32_t)); });
  auto* reading = static_cast<volatile std::uint32_t*>(shared);
  *reading = 0;

  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0)
    throw std::runtime_error(first + ": cannot start the preflight process (pipe: " + std::strerror(errno) + ")");
  Fd report_in(pipe_fds[0]), report_out(pipe_fds[1]);
  const Fd child_stderr(::memfd_create("declash-preflight-stderr", MFD_CLOEXEC));
  if (child_stderr.get() < 0)
    throw std::runtime_error(first + ": cannot start the preflight process (memfd: " + std::strerror(errno) + ")");

  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(first + ": cannot start the preflight process (fork: " + std::strerror(errno) + ")");
  if (pid == 0) run_child(inputs, reading, report_out.get(), child_stderr.get(), parent, address_limit);
  report_out.reset();

  std::string bytes;
  const bool answered = read_report(report_in.get(), deadline, bytes);
  if (!answered) ::kill(pid, SIGKILL);
  const int status = wait_for(pid);
  const std::string& path = inputs[std::min<std::size_t>(*reading, inputs.size() - 1)].path;

  if (!answered) {
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.0f s", deadline);
    fail_corrupt(path, std::string("no answer after ") + seconds + "; libhdf5 spins forever on some corrupt files");
  }
  ChildReport report;
  const bool whole = decode(bytes, report);
  if (WIFSIGNALED(status) || !WIFEXITED(status) || WEXITSTATUS(status) != 0 || !whole) {
    forward_stderr(child_stderr.get());
    const int signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    if (signal == SIGINT || signal == SIGTERM || signal == SIGHUP)
      throw std::runtime_error(path + ": interrupted while being read in the preflight process");
    const std::string said = last_line(child_stderr.get());
    std::string detail = signal != 0 ? std::string("killed by ") + signal_name(signal)
                                     : "the reading process exited with " + std::to_string(WEXITSTATUS(status));
    if (signal == SIGKILL) detail += ", perhaps for using too much memory";
    if (!said.empty()) detail += ": " + said;
    fail_corrupt(path, detail);
  }
  switch (report.outcome) {
    case Outcome::valid: return;
    case Outcome::error: throw Error(static_cast<ErrorKind>(report.kind), report.message);
    case Outcome::out_of_memory:
      fail_corrupt(path, "it needed more than " + std::to_string(budget >> 20) + " MiB of memory");
    case Outcome::internal: throw std::runtime_error(report.message);
  }
  throw std::runtime_error(path + ": the preflight process sent an unknown report");
}

}  // namespace

void preflight_hdf5_input(const std::string& path, PreflightScope scope, const PreflightLimits& limits) {
  preflight_files({{path, scope}}, limits);
}

void preflight_hdf5_inputs(const std::vector<PreflightInput>& inputs) { preflight_files(inputs, {}); }

}  // namespace declash::io
