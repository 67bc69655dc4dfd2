#include "cli/unknown_command.hpp"

#include <algorithm>
#include <vector>

namespace declash::cli {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  // optimal string alignment: insertions, deletions, substitutions and swaps of neighbours ("bhv" -> "bvh")
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[a.size()][b.size()];
}

std::optional<std::string> unknown_command_message(const CLI::App& app, int argc, const char* const* argv) {
  const CLI::App* command = &app;
  std::string path;  // "import " for a subcommand of import
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    const std::vector<const CLI::App*> subcommands =
        command->get_subcommands([](const CLI::App*) { return true; });
    if (subcommands.empty() || word.empty() || word[0] == '-') return std::nullopt;
    const CLI::App* match = nullptr;
    const CLI::App* nearest = nullptr;
    std::size_t nearest_distance = 0;
    std::string names;
    for (const CLI::App* sub : subcommands) {
      if (sub->get_name() == word) match = sub;
      const std::size_t d = edit_distance(word, sub->get_name());
      if (nearest == nullptr || d < nearest_distance) {
        nearest = sub;
        nearest_distance = d;
      }
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (match != nullptr) {
      command = match;
      path += word + " ";
      continue;
    }
    // suggest only what is plausibly a slip: at most a third of the word's letters wrong (and at least 1 allowed)
    std::string message = "unknown command '" + path + word + "'";
    if (nearest != nullptr && nearest_distance <= std::max<std::size_t>(1, (word.size() + 2) / 3))
      message += "; did you mean '" + path + nearest->get_name() + "'?";
    else
      message += "; the commands are: " + names;
    return message;
  }
  return std::nullopt;
}

}  // namespace declash::cli
