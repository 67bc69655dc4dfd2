#pragma once
// The table of repair methods: name -> factory, its help, and its own parameters (the recorded name,
// the command-line flag, its help and bounds). The CLI builds --method and each method's flags from it
// (a flag of one method is refused with the others), and the provenance records every parameter it lists.

#include <memory>
#include <span>
#include <string_view>

#include "engine/methods/repair_method.hpp"
#include "engine/params.hpp"

namespace declash::engine {

// One parameter of a method: exactly one of real / integer points into Params.
struct MethodParam {
  const char* name;  // recorded in the provenance, e.g. "margin"
  const char* flag;  // e.g. "--margin"
  const char* help;
  float Params::* real = nullptr;
  int Params::* integer = nullptr;
  double low = 0.0;  // value must be >= low
  double high = 0.0; // and <= high, when high > low
};

struct MethodEntry {
  Method id;
  const char* name;  // the --method value
  const char* help;  // one line for --help
  std::unique_ptr<RepairMethod> (*make)(const Params&);
  std::span<const MethodParam> params;  // its own parameters, beyond SolverSettings
};

// Every method, the default (separate) first.
std::span<const MethodEntry> method_registry();
const MethodEntry& method_entry(Method id);
// nullptr when no method has that name
const MethodEntry* find_method(std::string_view name);

// The factories, one per method file.
std::unique_ptr<RepairMethod> make_seed_method(const Params& params);
std::unique_ptr<RepairMethod> make_separate_method(const Params& params);

}  // namespace declash::engine
