#pragma once
// Ctrl-C (SIGINT), SIGTERM and SIGHUP end a run cleanly: the temporary output registered with the input
// guard is removed, one line says the run was interrupted and what was written, and the process exits
// with 128 + the signal number (130, 143, 129), as shells report a signal.

namespace declash::cli {

void install_interrupt_handlers();

}  // namespace declash::cli
