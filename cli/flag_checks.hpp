#pragma once
// Checks of parsed flags that name the flag, the bound and the value ("--rho must be > 0 (got 0)"),
// instead of CLI11's PositiveNumber / Range texts (which print a 309-digit bound), and refusals of flags
// that do nothing for a command ("--steps does nothing for check: ...").

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

#include "cli/number_text.hpp"

namespace declash::cli {

class FlagChecks {
 public:
  // value must be > bound
  template <class T>
  void greater_than(const std::string& flag, const T& value, T bound) {
    add([flag, &value, bound] { return value > bound ? std::string() : message(flag, "> ", bound, value); });
  }
  // value must be >= bound
  template <class T>
  void at_least(const std::string& flag, const T& value, T bound) {
    add([flag, &value, bound] { return value >= bound ? std::string() : message(flag, ">= ", bound, value); });
  }
  // value must lie in [low, high]
  template <class T>
  void within(const std::string& flag, const T& value, T low, T high) {
    add([flag, &value, low, high] {
      if (value >= low && value <= high) return std::string();
      return flag + " must be between " + shortest_decimal(low) + " and " + shortest_decimal(high) + " (got " +
             shortest_decimal(value) + ")";
    });
  }
  // refuses `option` when it was given on the command line and `applies()` holds; the message says why
  void refuse(const CLI::Option* option, std::string why, std::function<bool()> applies = [] { return true; });
  // refuses `option` when it was given on the command line and because() gives a reason (non-empty)
  void refuse_because(const CLI::Option* option, std::function<std::string()> because);

  // Throws CLI::ValidationError with the first failed check's message.
  void run() const;

 private:
  template <class T>
  static std::string message(const std::string& flag, const char* relation, T bound, T value) {
    return flag + " must be " + relation + shortest_decimal(bound) + " (got " + shortest_decimal(value) + ")";
  }
  void add(std::function<std::string()> check) { checks_.push_back(std::move(check)); }
  std::vector<std::function<std::string()>> checks_;
};

}  // namespace declash::cli
