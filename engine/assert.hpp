#pragma once
// DECLASH_ASSERT: invariant checks, on unless NDEBUG is set without DECLASH_KEEP_ASSERTS.
// RelWithDebInfo keeps them (we build it without NDEBUG), Release drops them.

#include <cstdio>
#include <cstdlib>

#if !defined(NDEBUG) || defined(DECLASH_KEEP_ASSERTS)
#define DECLASH_ASSERT(cond)                                                              \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      std::fprintf(stderr, "%s:%d: assertion failed: %s\n", __FILE__, __LINE__, #cond);  \
      std::abort();                                                                       \
    }                                                                                     \
  } while (0)
#else
#define DECLASH_ASSERT(cond) ((void)0)
#endif
