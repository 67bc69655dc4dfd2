#pragma once
// Every path a command reads or writes, checked together before any work starts, so that no output flag
// can destroy an input or another output: two paths are the same file when they name one inode (through
// symlinks and hard links) or, for outputs that do not exist yet, when they resolve to one canonical path.
// Every command builds one OutputPaths with its inputs and outputs and calls check().

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace declash::cli {

// "-" as an output means standard output (`--json -`).
inline bool is_standard_output(const std::string& path) { return path == "-"; }

class OutputPaths {
 public:
  explicit OutputPaths(bool force) : force_(force) {}

  // An input, e.g. add_input("in.h5", "the input file (the positional argument)").
  void add_input(const std::string& path, const std::string& role);
  // An output file given by `flag` ("-o", "--frames-out"); an empty path (not given) is skipped.
  void add_output(const std::string& path, const std::string& flag);
  // The --json output; "-" (standard output) is skipped.
  void add_json_output(const std::string& path);

  // Refuses (CLI::ValidationError, exit 64) an output that is an input or another output, naming both;
  // refuses (io::Error cannot_create, exit 73) an existing output unless --force, an output that is a
  // folder or lies in a missing folder; then removes stale temporaries of each output left by runs
  // whose process is gone, saying so in one log line.
  void check() const;

 private:
  struct Entry {
    std::string path;
    std::string name;  // the flag or role shown in messages
  };
  bool force_;
  std::vector<Entry> inputs_;
  std::vector<Entry> outputs_;
};

// Adds --force ("I know, do it anyway": replace existing outputs) to cmd; `also` appends what else it
// allows on that command, e.g. an implausible body height on import.
void add_force_flag(CLI::App& cmd, bool& force, const std::string& also = "");

}  // namespace declash::cli
