#include "cli/flag_checks.hpp"

namespace declash::cli {

void FlagChecks::refuse(const CLI::Option* option, std::string why, std::function<bool()> applies) {
  add([option, why = std::move(why), applies = std::move(applies)] {
    if (option->count() == 0 || !applies()) return std::string();
    // get_name() is empty for a hidden option: name it by its long form
    const std::vector<std::string>& long_names = option->get_lnames();
    return (long_names.empty() ? option->get_name() : "--" + long_names.front()) + " " + why;
  });
}

void FlagChecks::refuse_because(const CLI::Option* option, std::function<std::string()> because) {
  add([option, because = std::move(because)] {
    if (option->count() == 0) return std::string();
    const std::string why = because();
    if (why.empty()) return why;
    const std::vector<std::string>& long_names = option->get_lnames();
    return (long_names.empty() ? option->get_name() : "--" + long_names.front()) + " " + why;
  });
}

void FlagChecks::run() const {
  for (const auto& check : checks_)
    if (std::string failure = check(); !failure.empty()) throw CLI::ValidationError(failure);
}

}  // namespace declash::cli
