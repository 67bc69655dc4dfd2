/* Does fork() work under this qemu-user? tools/aarch64_check.sh cross-compiles this (dynamically linked,
 * as declash is) and runs it under qemu-aarch64 before the tests that fork.
 *
 *   qemu_fork_probe fork    glibc's fork()
 *   qemu_fork_probe _Fork   glibc 2.34's _Fork(), the system call alone (the default)
 *
 * Measured on Debian 12's qemu-user 7.2 (2026-12-18, x86-64 host): in some periods, for hours, every
 * child of glibc's fork() in a dynamically linked aarch64 program spins in guest code (100 % CPU) before
 * fork() returns in the child, even when the child only makes raw system calls; a statically linked
 * program forks fine. _Fork(), vfork(), posix_spawn() and a raw clone system call all work in those
 * periods, so the hang is in what glibc's fork() adds (atfork handlers, lock resets). declash's children
 * use _Fork() where that is safe (io/fork_process.hpp), so only the _Fork probe gates the emulated tests.
 * Prints what happened; exits 0 when the child exited on its own, 1 when it had to be killed. */
#define _GNU_SOURCE
#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

int main(int argc, char** argv) {
  const int plain = argc < 2 || strcmp(argv[1], "fork") != 0;
  const char* name = plain ? "_Fork" : "fork";
  const double limit = 10.0;
  const double start = now();
  const pid_t pid = plain ? _Fork() : fork();
  if (pid == 0) _exit(0);
  if (pid < 0) {
    perror(name);
    return 2;
  }
  int status = 0;
  for (;;) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      printf("%s: the child exited after %.3f s\n", name, now() - start);
      return 0;
    }
    if (now() - start > limit) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      printf("%s: the child did not exit within %.0f s (killed): qemu-user's fork hang\n", name, limit);
      return 1;
    }
    usleep(2000);
  }
}
