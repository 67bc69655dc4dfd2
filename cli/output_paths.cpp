#include "cli/output_paths.hpp"

#include <sys/stat.h>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <filesystem>

#include "cli/common_options.hpp"
#include "io/atomic_file.hpp"
#include "io/error.hpp"

namespace declash::cli {
namespace {

namespace fs = std::filesystem;

// what a path names: an inode when the file exists (stat follows symlinks, and hard links share it),
// else the canonical path a write would create (the end of a dangling symlink chain included)
struct FileIdentity {
  bool exists = false;
  dev_t device = 0;
  ino_t inode = 0;
  std::string canonical;
};

FileIdentity identify(const std::string& path) {
  FileIdentity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.device = st.st_dev;
    id.inode = st.st_ino;
    return id;
  }
  std::error_code error;
  const fs::path target = io::write_target(path);
  id.canonical = fs::weakly_canonical(fs::absolute(target, error), error).string();
  if (error) id.canonical = fs::absolute(target).lexically_normal().string();
  return id;
}

bool same_file(const FileIdentity& a, const FileIdentity& b) {
  if (a.exists != b.exists) return false;
  return a.exists ? a.device == b.device && a.inode == b.inode : a.canonical == b.canonical;
}

}  // namespace

void OutputPaths::add_input(const std::string& path, const std::string& role) { inputs_.push_back({path, role}); }

void OutputPaths::add_output(const std::string& path, const std::string& flag) {
  if (!path.empty()) outputs_.push_back({path, flag});
}

void OutputPaths::add_json_output(const std::string& path) {
  if (!is_standard_output(path)) add_output(path, "--json");
}

void OutputPaths::check() const {
  std::vector<FileIdentity> input_ids, output_ids;
  for (const Entry& e : inputs_) input_ids.push_back(identify(e.path));
  for (const Entry& e : outputs_) output_ids.push_back(identify(e.path));

  // an output over an input or over an earlier output is a usage error, whatever --force says
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    const std::string shown = outputs_[o].name + " " + outputs_[o].path;
    for (std::size_t i = 0; i < inputs_.size(); ++i)
      if (same_file(output_ids[o], input_ids[i])) throw CLI::ValidationError(shown + ": is " + inputs_[i].name);
    for (std::size_t p = 0; p < o; ++p)
      if (same_file(output_ids[o], output_ids[p]))
        throw CLI::ValidationError(shown + ": is the same file as " + outputs_[p].name + " " + outputs_[p].path);
  }
  for (std::size_t o = 0; o < outputs_.size(); ++o) {
    check_output_path(outputs_[o].path);
    if (output_ids[o].exists && !force_)
      throw io::Error(io::ErrorKind::cannot_create,
                      outputs_[o].name + " " + outputs_[o].path + ": the file exists; give --force to replace it");
  }

  // runs of this output that were killed left their temporaries; their process is gone, so they go too
  for (const Entry& e : outputs_) {
    const std::vector<std::string> removed = io::remove_stale_temporaries(io::write_target(e.path));
    if (removed.empty()) continue;
    std::string names;
    for (const std::string& r : removed) names += (names.empty() ? "" : ", ") + r;
    spdlog::info("removed {} stale temporar{} of {} left by runs that no longer exist: {}", removed.size(),
                 removed.size() == 1 ? "y" : "ies", e.path, names);
  }
}

void add_force_flag(CLI::App& cmd, bool& force, const std::string& also) {
  cmd.add_flag("--force", force,
               "I know, do it anyway: replace outputs that already exist (never an input: that is always refused)" + also);
}

}  // namespace declash::cli
