#pragma once
// Untrusted HDF5 metadata is parsed first where a libhdf5 fault cannot hurt: in a forked child process.
// libhdf5 1.10.8 (Debian 12) crashes, aborts on heap corruption it caused itself, spins forever or
// allocates without bound on some corrupt files (tests/fuzz/regressions/); in-process, that kills the
// caller, or worse, corrupts its heap silently. preflight_hdf5_input forks a child that opens the file
// with Hdf5Reader (root attributes, skeleton, clip table, frame layout, the direct reader's chunk
// lookups), walks what the run will read next (both frame datasets' chunk indexes, the first and last
// frame, and for a run that copies the input into a derived file every attribute and every copied
// dataset, io/hdf5_metadata_walk.hpp), closes it all again and reports back through a pipe:
//   - the child finished and the file is valid: returns; the caller then opens the file itself;
//   - the child finished with an io::Error: throws that error (same kind, same message) in the caller;
//   - the child crashed (any signal), aborted, exceeded its memory limit (RLIMIT_AS) or gave no answer
//     by the deadline (killed): throws io::Error(bad_data, "<file>: corrupt: the HDF5 library failed
//     while reading it (...)").
// Nothing is written anywhere. The cost is a second open of the file's metadata (perf/RESULTS.md).
//
// Any process that embeds declash calls this before opening an input (the CLI does, in every command
// that reads an HDF5 file; a Python module does, so that a hostile file raises an exception instead of
// killing the interpreter). Requirements on the caller, because the child is a fork without exec:
//   - no other thread may be inside libhdf5 during the call (hold the lock that serialises your
//     libhdf5 calls): the child inherits libhdf5's global lock in whatever state the fork found it;
//   - the child runs only libhdf5, the reader and malloc (which glibc keeps usable after fork), and
//     ends with _exit, so no atexit handler, stdio buffer or destructor of the caller runs twice.
// SIGINT, SIGTERM and SIGHUP kill the child with their default action (the caller's own handlers are
// not run there); a child ended by one of them is an interruption, not a corrupt file (std::runtime_error).

#include <cstdint>
#include <string>
#include <vector>

namespace declash::io {

// What the run will read after opening, so that the child reads the same.
enum class PreflightScope {
  reader,             // header and frames only (check, info, export, compare)
  reader_and_copies,  // also every object a derived file copies (repair, check --frames-out)
  statistics,         // /stats, /masks, skeleton and clips (io/stats_reader.hpp: the per-frame columns' chunk
                      // indexes, not their data), and the frames if any, read as reader (report)
  sampled_frames,     // header and a few frames read through libhdf5, no direct reader
};

struct PreflightLimits {
  double deadline_seconds = 0.0;       // 0: preflight_deadline_seconds(file size) * preflight_deadline_scale()
  std::int64_t memory_bytes = 0;       // extra address space for the child; 0: preflight_memory_bytes(file size)
};

// Seconds the child may take: 5 s plus 1 s per 32 MiB of file, so that a valid file with 100,000
// clips and 10 M frames opens well within it while a 35 KB file on which libhdf5 spins is refused
// after 5 s.
double preflight_deadline_seconds(std::int64_t file_bytes);
// The factor DECLASH_PREFLIGHT_DEADLINE_SCALE (a number from 1 to 1000; unset: 1) puts on that default
// deadline, for a machine far slower than the one it was sized on: under qemu-user every libhdf5 call of
// the child is translated afresh, tens of times slower than native (tools/aarch64_check.sh sets it).
// It can only lengthen the deadline; any other value is refused (std::invalid_argument).
double preflight_deadline_scale();
// Address space the child may add to what the caller had mapped at the fork: 1 GiB plus twice the
// file size (the reader's tables are far smaller than the file; libhdf5's caches are bounded).
std::int64_t preflight_memory_bytes(std::int64_t file_bytes);

// Throws io::Error as described above; returns when the file is safe to open in this process.
void preflight_hdf5_input(const std::string& path, PreflightScope scope = PreflightScope::reader,
                          const PreflightLimits& limits = {});

struct PreflightInput {
  std::string path;
  PreflightScope scope = PreflightScope::reader;
};

// The same for several files in one child, one file after the other (one fork and one libhdf5 start
// instead of one per file: the report's statistics file and its --original). The deadline and memory
// budget are the sums of each file's defaults; an error or a failure names the file the child was reading
// (the child marks it in memory shared with the caller before it opens it). Files after a failing one are
// not read.
void preflight_hdf5_inputs(const std::vector<PreflightInput>& inputs);

}  // namespace declash::io
