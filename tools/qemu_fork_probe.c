/* Does fork() work under this qemu-user? tools/aarch64_check.sh cross-compiles this (dynamically linked,
 * as declash is) and runs it under qemu-aarch64 before the tests that fork: declash's HDF5 preflight
 * (io/hdf5_preflight.cpp) and the test harness that spawns declash both do.
 *
 * Measured on Debian 12's qemu-user 7.2 (2026-12-18, x86-64 host at load 20): in some periods every fork
 * child of a dynamically linked aarch64 program spins in guest code (100 % CPU) before fork() returns
 * in the child, even when the child only makes raw system calls; a statically linked program forks
 * fine, and so did every dynamically linked one in other periods. Prints what happened; exits 0 when the
 * child exited on its own, 1 when it had to be killed. */
#include <signal.h>
#include <stdio.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + (double)t.tv_nsec * 1e-9;
}

int main(void) {
  const double limit = 10.0;
  const double start = now();
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  if (pid < 0) {
    perror("fork");
    return 2;
  }
  int status = 0;
  for (;;) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      printf("fork: the child exited after %.3f s\n", now() - start);
      return 0;
    }
    if (now() - start > limit) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      printf("fork: the child did not exit within %.0f s (killed): qemu-user's fork hang\n", limit);
      return 1;
    }
    usleep(2000);
  }
}
