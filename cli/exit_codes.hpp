#pragma once
// BSD sysexits codes, as listed in `declash --help` and the README.

namespace declash::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 64,        // EX_USAGE: bad command line
  kExitDataError = 65,    // EX_DATAERR: the input data is malformed
  kExitNoInput = 66,      // EX_NOINPUT: input missing or unreadable
  kExitSoftware = 70,     // EX_SOFTWARE: internal error (a bug, never bad input)
  kExitCantCreate = 73,   // EX_CANTCREAT: the output cannot be created
  kExitIoError = 74,      // EX_IOERR: I/O error while writing
};

inline constexpr const char* kExitCodeHelp =
    "Exit codes: 0 success, 64 usage error, 65 bad input data, 66 input missing or unreadable,\n"
    "70 internal error, 73 output cannot be created (or exists: give --force), 74 I/O error while writing,\n"
    "130 / 143 / 129 interrupted by SIGINT / SIGTERM / SIGHUP (the unfinished output is removed).";

}  // namespace declash::cli
