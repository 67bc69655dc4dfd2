// Method seed (DESIGN §1.6): every colliding frame on its own, fixed-step gradient descent
// (engine/methods/seed_kernel.cpp); whatever the descent reached is written, also when it is not clear.

#include "engine/methods/registry.hpp"

namespace declash::engine {
namespace {

class SeedMethod final : public RepairMethod {
 public:
  Method id() const override { return Method::seed; }
};

}  // namespace

std::unique_ptr<RepairMethod> make_seed_method(const Params&) { return std::make_unique<SeedMethod>(); }

}  // namespace declash::engine
