#include "io/fork_process.hpp"

#include <unistd.h>

// The sanitizers intercept fork() to hold their own locks across it, and do not know _Fork()
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DECLASH_FORK_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define DECLASH_FORK_SANITIZED 1
#endif
#endif

#if !defined(DECLASH_FORK_SANITIZED) && defined(__GLIBC__) && \
    (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 34))
#include <sys/single_threaded.h>
#define DECLASH_HAS_UNDERSCORE_FORK 1
#else
#define DECLASH_HAS_UNDERSCORE_FORK 0
#endif

namespace declash::io {

pid_t fork_for_exec() {
#if DECLASH_HAS_UNDERSCORE_FORK
  return ::_Fork();
#else
  return ::fork();
#endif
}

bool fork_for_work_is_plain_system_call() {
#if DECLASH_HAS_UNDERSCORE_FORK
  return __libc_single_threaded != 0;
#else
  return false;
#endif
}

pid_t fork_for_work() {
#if DECLASH_HAS_UNDERSCORE_FORK
  if (fork_for_work_is_plain_system_call()) return ::_Fork();
#endif
  return ::fork();
}

}  // namespace declash::io
