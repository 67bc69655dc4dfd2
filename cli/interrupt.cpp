#include "cli/interrupt.hpp"

#include <unistd.h>

#include <csignal>
#include <cstring>

#include "io/atomic_file.hpp"
#include "io/input_guard.hpp"

namespace declash::cli {
namespace {

// async-signal-safe pieces only: write, unlink, isatty, _exit
void say(const char* text) {
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

const char* signal_label(int signal) {
  switch (signal) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    case SIGHUP: return "SIGHUP";
    default: return "a signal";
  }
}

void on_interrupt(int signal) {
  io::InputGuardState& s = io::input_guard_state();
  if (s.has_temporary.load()) ::unlink(s.temporary);
  if (::isatty(STDERR_FILENO)) say("\n");  // end a progress bar's line
  say("declash: interrupted by ");
  say(signal_label(signal));
  // outputs already renamed into place are complete; only the one being written is dropped
  say(io::committed_outputs().load() == 0 ? ": nothing was written\n"
                                          : ": the unfinished output was removed; earlier outputs are complete\n");
  ::_exit(128 + signal);
}

}  // namespace

void install_interrupt_handlers() {
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  // one handler at a time: a second Ctrl-C while the first is handled waits, then finds us gone
  sigaddset(&action.sa_mask, SIGINT);
  sigaddset(&action.sa_mask, SIGTERM);
  sigaddset(&action.sa_mask, SIGHUP);
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) {
    // a signal ignored by whoever started us (nohup, a background job) stays ignored
    struct sigaction previous {};
    if (sigaction(signal, nullptr, &previous) == 0 && previous.sa_handler == SIG_IGN) continue;
    sigaction(signal, &action, nullptr);
  }
}

}  // namespace declash::cli
