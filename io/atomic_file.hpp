#pragma once
// Committing an output into place so that nothing half-written ever carries the final name, and a power
// loss after the rename still finds the whole file: write to "<target>.tmp-<pid>" beside the target,
// fsync it, rename it onto the target, fsync the folder. A symlinked output is written through: the
// temporary sits next to the link's final target and replaces it, so the link stays.

#include <atomic>
#include <string>
#include <vector>

namespace declash::io {

// The file a write to `path` replaces: `path` itself, or the end of its symlink chain (relative links
// resolved against their own folder; the end need not exist yet).
std::string write_target(const std::string& path);

// "<target>.tmp-<pid of this process>"
std::string temporary_path(const std::string& target);

// fsyncs `temporary`, renames it onto `target`, fsyncs the target's folder. Throws Error(write_failed)
// naming `shown` (the path the user gave) and removes the temporary when any step fails.
void commit_temporary(const std::string& temporary, const std::string& target, const std::string& shown);

// Writes `text` to `path` (through a symlink) by a temporary committed as above. The temporary is
// registered with the input guard while it exists, so an interrupt removes it.
void write_file_atomically(const std::string& path, const std::string& text);

// Removes "<target>.tmp-<pid>" files beside `target` whose process is gone (kill(pid, 0) fails with
// ESRCH): what interrupted or killed runs of the same output left behind. Returns the removed paths.
std::vector<std::string> remove_stale_temporaries(const std::string& target);

// Outputs committed so far by this process (read from signal handlers: lock-free).
std::atomic<int>& committed_outputs();

}  // namespace declash::io
