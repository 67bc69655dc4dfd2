/* Can an emulated aarch64 program start a thread and fork? tools/aarch64_check.sh cross-compiles this
 * (dynamically linked, as declash is) and runs it under qemu-aarch64 before the tests: every declash run
 * starts threads, and forks its HDF5 preflight child (io/hdf5_preflight.cpp); the tests' process helper
 * forks too.
 *
 * Found on 2026-12-18 (Debian 12, qemu-user 7.2): with QEMU_LD_PREFIX=/usr/aarch64-linux-gnu the program's
 * loader is the cross toolchain's (libc6-arm64-cross 2.36-8) while the libc.so.6 it loads is the arm64
 * multiarch one (libc6:arm64 2.36-9+deb12u15): the two builds disagree on the layout of the loader's
 * private data, and pthread_create and fork() loop forever walking the thread-stack lists (a statically
 * linked program, with one libc, was fine). QEMU_LD_PREFIX=/ (the multiarch loader) fixes it.
 * Prints what happened; exits 0 when both worked, 1 when a child had to be killed or a thread hung. */
#include <pthread.h>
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

static void* nothing(void* arg) { return arg; }

int main(void) {
  const double limit = 10.0;
  /* the thread first: if pthread_create loops, aarch64_check.sh's timeout ends this program */
  pthread_t thread;
  if (pthread_create(&thread, NULL, nothing, NULL) != 0 || pthread_join(thread, NULL) != 0) {
    printf("pthread_create failed\n");
    return 1;
  }
  printf("thread: started and joined\n");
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
      printf("fork: the child did not exit within %.0f s (killed)\n", limit);
      return 1;
    }
    usleep(2000);
  }
}
