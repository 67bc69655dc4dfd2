#pragma once
// Runs programs for the end-to-end tests (the CLI and reliability suites), above all the real `declash`
// binary: fork + exec with stdout and stderr captured to files, an optional file size limit set in the
// child before exec (simulated full disk), extra environment variables, and a deadline after which the
// child is killed so that a hang fails the test instead of blocking CI. Also small file helpers (scratch
// folders, bytes, checksums, leftovers). spawn_declash / run_declash need DECLASH_EXE, the binary's path.
//
// Header-only; POSIX only.

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace declash::test {

namespace fs = std::filesystem;

// What one run of the binary did.
struct ProcessResult {
  int exit_code = -1;      // exit status when the child exited normally, else -1
  int term_signal = 0;     // signal that ended the child (0 when it exited)
  bool timed_out = false;  // killed by us at the deadline
  std::string out;         // captured stdout
  std::string err;         // captured stderr

  // one line for failure messages
  std::string describe() const {
    std::ostringstream s;
    s << "exit " << exit_code << ", signal " << term_signal << (timed_out ? ", TIMED OUT" : "") << "\n--- stderr:\n"
      << err << "--- stdout (first 2000 chars):\n"
      << out.substr(0, 2000);
    return s.str();
  }
};

struct ProcessOptions {
  double timeout_seconds = 120.0;       // generous: sanitizer builds are several times slower
  std::int64_t file_size_limit = -1;    // bytes, RLIMIT_FSIZE in the child; -1: unlimited
  std::vector<std::string> env;         // extra "NAME=value" entries, added to (or replacing) the inherited ones
};

inline ProcessOptions timeout_after(double seconds) {
  ProcessOptions o;
  o.timeout_seconds = seconds;
  return o;
}
inline ProcessOptions with_env(std::vector<std::string> env) {
  ProcessOptions o;
  o.env = std::move(env);
  return o;
}
inline ProcessOptions with_file_size_limit(std::int64_t bytes) {
  ProcessOptions o;
  o.file_size_limit = bytes;
  return o;
}

inline std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

inline void write_bytes(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

// FNV-1a 64 of a file's bytes: enough to see that a file did not change.
inline std::uint64_t file_checksum(const fs::path& file) {
  std::uint64_t h = 1469598103934665603ull;
  for (const char c : read_bytes(file)) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

// A fresh scratch folder under the system temporary folder, removed by the destructor.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& label) {
    std::string pattern = (fs::temp_directory_path() / ("declash-test-" + label + "-XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return path_; }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// Files in folder whose name starts with prefix (e.g. "out.h5" finds "out.h5" and "out.h5.tmp-123").
inline std::vector<std::string> files_starting_with(const fs::path& folder, const std::string& prefix) {
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec))
    if (entry.path().filename().string().rfind(prefix, 0) == 0) found.push_back(entry.path().filename().string());
  return found;
}

// Starts argv[0] with arguments argv[1..] (argv[0] a path), output redirected to out_file / err_file;
// returns the child's pid.
inline pid_t spawn_process(const std::vector<std::string>& command, const ProcessOptions& options,
                           const fs::path& out_file, const fs::path& err_file) {
  // everything the child needs is prepared before fork: only async-signal-safe calls after it
  std::vector<std::string> argv_text = command;
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);

  std::vector<std::string> env_text;
  // an extra entry replaces an inherited one of the same name (getenv would find the inherited one first)
  auto overridden = [&](const std::string& entry) {
    const std::string name = entry.substr(0, entry.find('=') + 1);
    for (const std::string& extra : options.env)
      if (extra.compare(0, name.size(), name) == 0) return true;
    return false;
  };
  for (char** e = environ; *e != nullptr; ++e)
    if (!overridden(*e)) env_text.emplace_back(*e);
  env_text.insert(env_text.end(), options.env.begin(), options.env.end());
  std::vector<char*> envp;
  for (std::string& e : env_text) envp.push_back(e.data());
  envp.push_back(nullptr);

  const std::string out_path = out_file.string();
  const std::string err_path = err_file.string();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null_fd = ::open("/dev/null", O_RDONLY);
    if (out_fd < 0 || err_fd < 0 || null_fd < 0) ::_exit(127);
    ::dup2(null_fd, 0);
    ::dup2(out_fd, 1);
    ::dup2(err_fd, 2);
    if (options.file_size_limit >= 0) {
      const rlimit limit{static_cast<rlim_t>(options.file_size_limit), static_cast<rlim_t>(options.file_size_limit)};
      if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(127);
    }
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  return pid;
}

// Waits for pid until the deadline; kills it (SIGKILL) when the deadline passes.
inline void wait_child(pid_t pid, double timeout_seconds, ProcessResult& result) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0) throw std::runtime_error("waitpid failed");
    if (std::chrono::steady_clock::now() > deadline) {
      result.timed_out = true;
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.term_signal = WTERMSIG(status);
}

// Runs argv[0] with arguments argv[1..] to completion (or to the deadline), capturing its output.
inline ProcessResult run_process(const std::vector<std::string>& command, const ProcessOptions& options = {}) {
  const ScratchDir logs("log");
  ProcessResult result;
  const pid_t pid = spawn_process(command, options, logs / "stdout", logs / "stderr");
  wait_child(pid, options.timeout_seconds, result);
  result.out = read_bytes(logs / "stdout");
  result.err = read_bytes(logs / "stderr");
  return result;
}

#ifdef DECLASH_EXE
inline std::vector<std::string> declash_command(const std::vector<std::string>& args) {
  std::vector<std::string> command{DECLASH_EXE};
  command.insert(command.end(), args.begin(), args.end());
  return command;
}

// Starts `declash args...` with output redirected to out_file / err_file; returns the child's pid.
inline pid_t spawn_declash(const std::vector<std::string>& args, const ProcessOptions& options,
                           const fs::path& out_file, const fs::path& err_file) {
  return spawn_process(declash_command(args), options, out_file, err_file);
}

// Runs declash to completion (or to the deadline), capturing its output.
inline ProcessResult run_declash(const std::vector<std::string>& args, const ProcessOptions& options = {}) {
  return run_process(declash_command(args), options);
}
#endif

// The bugs these tests found are fixed, so they are enforced; DECLASH_RUN_KNOWN_BUGS=0 turns them back
// into skips that name the bug (for bisecting an older tree).
inline bool run_known_bugs() {
  const char* value = std::getenv("DECLASH_RUN_KNOWN_BUGS");
  return value == nullptr || std::string(value) != "0";
}

// True when the child exited by itself (no signal, no timeout) with one of the given codes.
inline bool exited_with(const ProcessResult& r, std::initializer_list<int> codes) {
  if (r.timed_out || r.term_signal != 0) return false;
  for (const int c : codes)
    if (r.exit_code == c) return true;
  return false;
}

}  // namespace declash::test
