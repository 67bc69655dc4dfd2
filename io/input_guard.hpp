#pragma once
// What the process is doing with files right now, for cli's last-resort crash reports
// (cli/crash_guard.hpp). libhdf5 (1.10.8 in Debian 12) can crash on some corrupt files; the reader
// marks the spans where the library parses an input file, and the writer registers its temporary
// output, so that a signal handler can name the file, remove the temporary and exit with 65 instead of
// dying with SIGSEGV. (Hangs and memory blow-ups are caught earlier, in the preflight child of
// io/hdf5_preflight.hpp.) Everything here is lock-free and safe to read from a signal handler.

#include <atomic>
#include <cstdint>
#include <string>

namespace declash::io {

// A test hook (fault injection, cli/fault_injection.hpp): a plain function, so a signal-safe atomic holds it.
using FaultHook = void (*)();

struct InputGuardState {
  char temporary[4096] = {};                        // the writer's temporary output, "" when none
  std::atomic<bool> has_temporary{false};
  std::atomic<FaultHook> parsing_fault{nullptr};    // called as each parsing span begins (this process)
  std::atomic<FaultHook> preflight_fault{nullptr};  // called as the preflight child begins its work
};
InputGuardState& input_guard_state();

// Marks a span in which libhdf5 parses `path` (which must outlive the scope) on the calling thread.
// Scopes do not nest. `opening` says the span is the file's open (kept for the callers; every span is
// treated alike).
class ParsingInput {
 public:
  ParsingInput(const std::string& path, bool opening);
  ~ParsingInput();
  ParsingInput(const ParsingInput&) = delete;
  ParsingInput& operator=(const ParsingInput&) = delete;
};

// The input libhdf5 is parsing on the calling thread, or null. Per thread: a crash on a worker while
// the reader thread parses the input is not the input's fault. Safe in a signal handler (a fault is
// delivered to the thread that caused it).
const char* parsing_input_on_this_thread();

void register_temporary_output(const std::string& path);
void unregister_temporary_output();

// "SIGSEGV", "SIGABRT", ... for the signals a crash report names, "a signal" for others; a static
// string, so safe in a signal handler.
const char* signal_name(int signal);

}  // namespace declash::io

namespace declash::io {

// Call once before any other HDF5 use: stops libhdf5 from running its own clean-up at exit, which
// crashes after a failed close (a full disk or a size limit); the OS reclaims everything anyway.
void prepare_hdf5_library();

}  // namespace declash::io
