#pragma once
// "unknown command 'chek'; did you mean 'check'?": a check of the command words before CLI11 parses,
// which would only say "A subcommand is required" or "The following arguments were not expected".

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace declash::cli {

// The message for the first command word of argv (after the program and any parent command) that names
// no subcommand, or nothing when every command word is known. Stops at the first option or at a
// command that takes no subcommands.
std::optional<std::string> unknown_command_message(const CLI::App& app, int argc, const char* const* argv);

// Edit distance (insertions, deletions, substitutions, swapped neighbours), for suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace declash::cli
