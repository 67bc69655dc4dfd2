#pragma once
// Faults on demand, so that the reliability tests can drive every path of the crash guard
// (cli/crash_guard.hpp) and of the preflight child (io/hdf5_preflight.hpp) through the real binary
// (tests/reliability/crash_guard_test.cpp). Read once from the environment:
//
//   DECLASH_FAULT_INJECT=<fault>-in-shard[:FRAME]  in the pipeline's compute stage, in the shard that
//                                                   holds frame FRAME (default: the first one computed)
//   DECLASH_FAULT_INJECT=<fault>-in-hdf5[:N]       in this process, as the N-th span in which libhdf5
//                                                   parses the input begins (default 1: the open)
//   DECLASH_FAULT_INJECT=<fault>-in-preflight      in the preflight child, before it reads the file
//
// <fault> is segv, bus, fpe, ill or abort (that signal, raised on the spot), hang (sleeps forever) or
// oom (allocates until refused). An unknown value is ignored. Never set it outside tests.

namespace declash::cli {

void install_fault_injection();

}  // namespace declash::cli
