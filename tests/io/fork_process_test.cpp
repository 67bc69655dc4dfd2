// io/fork_process: which fork each kind of child gets, and that both children run and report back.
#include "io/fork_process.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

namespace declash::io {
namespace {

// glibc 2.34+ without a sanitizer: the build in which fork_for_work() may use _Fork()
constexpr bool kUnderscoreForkBuild =
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    false;
#elif defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 34))
    true;
#else
    false;
#endif

// The child's exit status, or -1 when it did not exit normally.
int exit_status_of(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

TEST(ForkProcess, AWorkChildMayAllocateAndReportThroughAPipe) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = fork_for_work();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    const std::string text = std::string(100000, 'x') + "done";  // malloc in the child
    const char* tail = text.c_str() + text.size() - 4;
    ::_exit(::write(fds[1], tail, 4) == 4 ? 7 : 1);
  }
  ::close(fds[1]);
  char got[8] = {};
  EXPECT_EQ(::read(fds[0], got, sizeof got), 4);
  ::close(fds[0]);
  EXPECT_STREQ(got, "done");
  EXPECT_EQ(exit_status_of(pid), 7);
}

TEST(ForkProcess, AnExecChildRunsAProgram) {
  const pid_t pid = fork_for_exec();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    char* argv[] = {const_cast<char*>("/bin/sh"), const_cast<char*>("-c"), const_cast<char*>("exit 9"), nullptr};
    ::execv(argv[0], argv);
    ::_exit(127);
  }
  EXPECT_EQ(exit_status_of(pid), 9);
}

// Once a second thread has existed, fork_for_work() is glibc's fork(): the child of a process with
// several threads needs the locks fork() resets.
TEST(ForkProcess, AProcessThatHadAThreadGetsGlibcsFork) {
  std::thread([] {}).join();
  EXPECT_FALSE(fork_for_work_is_plain_system_call());
}

// A freshly started process (the death test's re-executed child, with one thread) gets the plain
// system call where the build has it.
TEST(ForkProcess, AOneThreadProcessGetsThePlainSystemCall) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(std::exit(fork_for_work_is_plain_system_call() == kUnderscoreForkBuild ? 0 : 1),
              ::testing::ExitedWithCode(0), "");
}

}  // namespace
}  // namespace declash::io
