#include "cli/part_option.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cstdlib>
#include <optional>

namespace declash::cli {
namespace {

constexpr long long kMaxParts = 1'000'000;

[[noreturn]] void refuse(const std::string& message) { throw CLI::ValidationError("--part", message); }

std::optional<long long> whole_number(const std::string& text) {
  long long value = 0;
  const char* end = text.data() + text.size();
  const auto [at, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || at != end) return std::nullopt;
  return value;
}

// a variable's integer value, or nullopt when unset; a set but malformed value is refused
std::optional<long long> env_number(const EnvLookup& env, const char* name) {
  const char* value = env(name);
  if (value == nullptr || *value == '\0') return std::nullopt;
  const auto n = whole_number(value);
  if (!n) refuse(std::string("--part auto: ") + name + "=" + value + " is not a whole number");
  return n;
}

PartChoice checked(long long index, long long count, std::string from) {
  if (count < 1 || count > kMaxParts)
    refuse(from + ": the number of parts must be 1 to " + std::to_string(kMaxParts) + " (got " + std::to_string(count) + ")");
  if (index < 0 || index >= count)
    refuse(from + ": part " + std::to_string(index + 1) + " is not one of 1 to " + std::to_string(count));
  return PartChoice{static_cast<int>(index), static_cast<int>(count), std::move(from)};
}

PartChoice from_environment(const std::optional<long long>& given_count, const EnvLookup& env) {
  const auto slurm_id = env_number(env, "SLURM_ARRAY_TASK_ID");
  if (slurm_id) {
    const auto min = env_number(env, "SLURM_ARRAY_TASK_MIN");
    const auto max = env_number(env, "SLURM_ARRAY_TASK_MAX");
    const auto count = env_number(env, "SLURM_ARRAY_TASK_COUNT");
    const long long base = min.value_or(0);
    std::optional<long long> n = count;
    if (!n && max) n = *max - base + 1;
    if (!n) n = given_count;
    std::string from = "--part auto: SLURM_ARRAY_TASK_ID=" + std::to_string(*slurm_id);
    if (min) from += " SLURM_ARRAY_TASK_MIN=" + std::to_string(*min);
    if (!n) refuse(from + ": the array's size is unknown (SLURM_ARRAY_TASK_COUNT and SLURM_ARRAY_TASK_MAX unset); give --part auto/N");
    if (given_count && *given_count != *n)
      refuse(from + ": the array has " + std::to_string(*n) + " tasks but --part auto/" + std::to_string(*given_count) +
             " says " + std::to_string(*given_count));
    // a stepped array (--array=0-12:4) would leave parts nobody computes
    if (max && *max - base + 1 != *n)
      refuse(from + ": SLURM_ARRAY_TASK_MIN..MAX spans " + std::to_string(*max - base + 1) + " ids but the array has " +
             std::to_string(*n) + " tasks (a stepped or sparse --array); use consecutive ids");
    return checked(*slurm_id - base, *n, from + " (part " + std::to_string(*slurm_id - base + 1) + "/" + std::to_string(*n) + ")");
  }
  const auto k8s = env_number(env, "JOB_COMPLETION_INDEX");
  if (k8s) {
    const std::string from = "--part auto: JOB_COMPLETION_INDEX=" + std::to_string(*k8s);
    if (!given_count) refuse(from + ": an Indexed Job does not tell its completions; give --part auto/N");
    return checked(*k8s, *given_count, from + " (part " + std::to_string(*k8s + 1) + "/" + std::to_string(*given_count) + ")");
  }
  refuse("--part auto: neither SLURM_ARRAY_TASK_ID (a Slurm job array) nor JOB_COMPLETION_INDEX (a Kubernetes Indexed Job) is set; give --part K/N");
}

}  // namespace

PartChoice parse_part(const std::string& text, const EnvLookup& env) {
  if (text.empty()) return {};
  const std::size_t slash = text.find('/');
  const std::string head = text.substr(0, slash);
  std::optional<long long> count;
  if (slash != std::string::npos) {
    count = whole_number(text.substr(slash + 1));
    if (!count) refuse("--part " + text + ": expected K/N, auto or auto/N (N a whole number)");
  }
  if (head == "auto") {
    if (count && (*count < 1 || *count > kMaxParts))
      refuse("--part " + text + ": the number of parts must be 1 to " + std::to_string(kMaxParts));
    return from_environment(count, env);
  }
  const auto k = whole_number(head);
  if (!k || !count) refuse("--part " + text + ": expected K/N (part K of N, 1 <= K <= N), auto or auto/N");
  return checked(*k - 1, *count, "--part " + text);
}

PartChoice parse_part(const std::string& text) {
  return parse_part(text, [](const char* name) -> const char* { return std::getenv(name); });
}

}  // namespace declash::cli
