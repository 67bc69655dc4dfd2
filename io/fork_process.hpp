#pragma once
// Starting child processes: the HDF5 preflight child, and the tests' spawned commands.
//
// glibc's fork() does more than the system call: it runs the atfork handlers and, in a process with
// several threads, takes and resets the locks other threads may hold (malloc, stdio). A child that only
// calls async-signal-safe functions before exec or _exit needs none of that, and neither does the child
// of a process that has one thread. glibc 2.34's _Fork() is the system call alone. Using it there also
// makes declash work under Debian 12's qemu-user, where the child of a dynamically linked aarch64
// program spins inside glibc's fork() (tools/qemu_fork_probe.c, README "Portability").
#include <sys/types.h>

namespace declash::io {

// A child that calls only async-signal-safe functions (dup2, setrlimit, execve, _exit) and then execs
// or exits: _Fork() where glibc has it, whatever the number of threads.
pid_t fork_for_exec();

// A child that runs ordinary code (malloc, libhdf5) and then _exits: _Fork() while this process has
// one thread (glibc's __libc_single_threaded, which never turns back to true), fork() otherwise.
pid_t fork_for_work();

// Which of the two fork_for_work() would use now, for tests and the preflight's debug log.
bool fork_for_work_is_plain_system_call();

}  // namespace declash::io
