#pragma once
// Last-resort reports for failures inside libhdf5 on corrupt input: a crash (SIGSEGV, SIGBUS) while the
// library parses an input file, or an open that never finishes, ends with a clear message naming the
// file, the temporary output removed, and exit 65, instead of a core dump or a hang. A crash anywhere
// else is a bug: the temporary is removed and the signal re-raised.

namespace declash::cli {

// seconds an HDF5 open may take before the input counts as corrupt
inline constexpr int kOpenTimeoutSeconds = 8;

void install_crash_guard();

}  // namespace declash::cli
