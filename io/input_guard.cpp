#include "io/input_guard.hpp"

#include <csignal>
#include <cstring>

namespace declash::io {

InputGuardState& input_guard_state() {
  static InputGuardState state;
  return state;
}

namespace {
constinit thread_local const char* t_parsing_input = nullptr;
}  // namespace

ParsingInput::ParsingInput(const std::string& path, bool /*opening*/) {
  t_parsing_input = path.c_str();
  if (const FaultHook fault = input_guard_state().parsing_fault.load()) fault();
}

ParsingInput::~ParsingInput() { t_parsing_input = nullptr; }

const char* parsing_input_on_this_thread() { return t_parsing_input; }

void register_temporary_output(const std::string& path) {
  InputGuardState& s = input_guard_state();
  s.has_temporary.store(false);
  const std::size_t n = std::min(path.size(), sizeof(s.temporary) - 1);
  std::memcpy(s.temporary, path.data(), n);
  s.temporary[n] = '\0';
  s.has_temporary.store(true);
}

void unregister_temporary_output() { input_guard_state().has_temporary.store(false); }

const char* signal_name(int signal) {
  switch (signal) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGABRT: return "SIGABRT";
    case SIGKILL: return "SIGKILL";
    case SIGXCPU: return "SIGXCPU";
    default: return "a signal";
  }
}

}  // namespace declash::io

#include <hdf5.h>

namespace declash::io {

void prepare_hdf5_library() { H5dont_atexit(); }

}  // namespace declash::io
