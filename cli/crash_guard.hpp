#pragma once
// Last-resort reports for every abnormal end of a run. SIGSEGV, SIGBUS, SIGFPE, SIGILL and SIGABRT, on
// any thread, and an exception that escapes to std::terminate, end with one line on stderr, the
// temporary output removed, and a sysexits code, never a core dump:
//   65 when libhdf5 was parsing an input on the faulting thread (an io::ParsingInput span): the file
//      is corrupt;
//   74 when the writer's temporary sits at the file size limit or on a full disk (libhdf5 crashes
//      after a failed write);
//   70 anywhere else: a bug in declash ("internal error"), naming the frames of the pipeline shard that
//      thread was computing (engine/pipeline/shard_context.hpp), if any.
// Most faults of libhdf5 on a hostile file never get here: every command first reads its inputs in a
// preflight child (io/hdf5_preflight.hpp), where a crash, a hang or a memory blow-up is exit 65 before
// anything is written. SIGINT, SIGTERM and SIGHUP are cli/interrupt.cpp's, not this guard's.
// Tests drive every path through DECLASH_FAULT_INJECT (cli/fault_injection.hpp).

namespace declash::cli {

// Call first in main, before any thread starts (the main thread gets an alternate signal stack, so
// that a stack overflow is reported too).
void install_crash_guard();

}  // namespace declash::cli
