#pragma once
// Forwarding header: the one way to spawn the binary in tests is tests/support/process.hpp; these names
// keep the reliability tests (and new ones written against this header) working unchanged.
#include "tests/support/process.hpp"

namespace declash::reliability {
namespace fs = std::filesystem;
using test::ProcessResult;
using test::ProcessOptions;
using test::timeout_after;
using test::with_env;
using test::with_file_size_limit;
using test::read_bytes;
using test::write_bytes;
using test::file_checksum;
using test::ScratchDir;
using test::files_starting_with;
using test::spawn_process;
using test::spawn_declash;
using test::wait_child;
using test::run_process;
using test::run_declash;
using test::run_known_bugs;
using test::exited_with;
}  // namespace declash::reliability
