// The registry of repair methods (engine/methods/registry.hpp). A new method adds one row here.

#include "engine/methods/registry.hpp"

#include "engine/assert.hpp"

namespace declash::engine {
namespace {

const MethodParam kSeparateParams[] = {
    {"margin", "--margin", "Method separate: meters of clearance to aim for", &Params::margin, nullptr, 0.0,
     0.0},
    {"prior_weight", "--prior-weight", "Method separate: weight of staying close to the original pose",
     &Params::prior_weight, nullptr, 0.0, 0.0},
    {"falloff_frames", "--falloff-frames", "Method separate: half-width of the temporal blending window", nullptr,
     &Params::falloff_frames, 0.0, 1000.0},
    {"relax_steps", "--relax-steps",
     "Method separate: halvings of the final move back towards the original pose while clear (0: off)", nullptr,
     &Params::relax_steps, 0.0, 60.0},
    {"max_joint_change", "--max-joint-change",
     "Method separate: degrees a joint may turn from its original pose; a frame that cannot be cleared "
     "within it tries 1.3x that, six levels, then no cap (0: no cap)",
     &Params::max_joint_change, nullptr, 0.0, 180.0},
};

const MethodEntry kMethods[] = {
    {Method::separate, "separate", "contacts separate, pose kept close, smooth in time", &make_separate_method,
     kSeparateParams},
    {Method::seed, "seed", "the paper's, exactly", &make_seed_method, {}},
};

}  // namespace

std::span<const MethodEntry> method_registry() { return kMethods; }

const MethodEntry& method_entry(Method id) {
  for (const MethodEntry& e : kMethods)
    if (e.id == id) return e;
  DECLASH_ASSERT(false && "every Method has a registry row");
  return kMethods[0];
}

const MethodEntry* find_method(std::string_view name) {
  for (const MethodEntry& e : kMethods)
    if (name == e.name) return &e;
  return nullptr;
}

std::unique_ptr<RepairMethod> make_method(const Params& params) { return method_entry(params.method).make(params); }

const char* method_name(Method m) { return method_entry(m).name; }

bool parse_method(const std::string& text, Method& out) {
  const MethodEntry* e = find_method(text);
  if (e == nullptr) return false;
  out = e->id;
  return true;
}

}  // namespace declash::engine
