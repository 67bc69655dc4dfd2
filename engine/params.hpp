#pragma once
// Every tunable of detection and repair, with the seed method's defaults (DESIGN §1), in three parts:
// the collision model (what counts as a collision: detection, repair and compare must agree on it),
// input validation (which frames are read as rotations at all), and the solver settings (how a repair
// method moves a colliding frame: the settings every method shares, then each method's own). Params
// joins them, so `params.rho` reads as before; code that needs one part takes that part alone.
//
// Adding a method: its settings struct here (a base of Params), its file under engine/methods/ and one
// row in engine/methods/registry.cpp (name, help, factory, its parameters with flags and bounds).

#include <cstdint>
#include <string>

namespace declash::engine {

enum class Method : std::uint8_t {
  seed,      // DESIGN §1.6 exactly: fixed-step Riemannian gradient descent, 120 steps
  separate,  // margin, line search, pose prior, temporal falloff (issue 7), least-change relaxation (issue 12)
};
inline constexpr int kMethodCount = 2;

const char* method_name(Method m);
// Parses a registered method's name ("seed", "separate"); returns false on anything else.
bool parse_method(const std::string& text, Method& out);

// What counts as a collision. Kept a plain struct of fields so that other parts of the model (shapes)
// can join it as members or bases without touching the solver.
struct CollisionModel {
  float rho = 0.04f;            // sphere radius per meter of bone length
  float lambda = 1.0f;          // weight of the capsule energy
  int exclude_depth = 2;        // joint pairs at tree distance <= this are never tested; siblings too
  bool exclude_rest_overlaps = false;  // also drop pairs that already overlap in the rest pose
};

// Frame validity: a quaternion with |q| outside [1 - tol, 1 + tol], zero or non-finite makes the frame
// `invalid` (passed through untouched) unless renormalize is set and |q| is finite and nonzero.
struct InputValidation {
  float quat_norm_tolerance = 1e-3f;
  bool renormalize = false;
};

// What every repair method shares.
struct SolverSettings {
  Method method = Method::seed;
  float step_size = 0.05f;      // eta of the gradient step (seed)
  int steps = 120;              // gradient steps per colliding frame
  float tolerance = 1e-4f;      // meters: deepest penetration at or under this counts as repaired
};

// Method `separate` only (engine/methods/separate.cpp).
struct SeparateSettings {
  float margin = 1e-3f;         // meters of clearance the optimiser aims for
  float prior_weight = 0.01f;   // weight of the stay-close-to-the-original term
  int falloff_frames = 6;       // half-width of the temporal blending window
  // least change (issue 12): halvings of the bisection that moves each cleared frame back towards its
  // original pose while it stays at E = 0 (0: off, the frame keeps the descent's margin)
  int relax_steps = 12;
  // least change (issue 12): degrees any joint may turn from its original pose (0: no limit). The descent
  // then spreads a correction over more joints instead of turning one far; a frame that cannot be cleared
  // within it tries caps 1.3x larger, six levels in all, then the uncapped descent
  // (engine/methods/separate_kernel.cpp)
  float max_joint_change = 1.0f;
};

struct Params : CollisionModel, InputValidation, SolverSettings, SeparateSettings {};

// Calls visit(name, field) for every numeric parameter a run records in its provenance, in one fixed
// order (field is float&, int& or bool&, const for a const Params), so that the provenance writer and
// its reader cannot drift apart: the shared ones here, then each method's own, in registry order
// (engine/methods/registry.hpp keeps that list; this order is the same). The method is recorded
// separately, as text.
template <typename P, typename Visitor>
void for_each_recorded_param(P& p, Visitor&& visit) {
  visit("rho", p.rho);
  visit("lambda", p.lambda);
  visit("exclude_depth", p.exclude_depth);
  visit("step_size", p.step_size);
  visit("steps", p.steps);
  visit("tolerance", p.tolerance);
  visit("exclude_rest_overlaps", p.exclude_rest_overlaps);
  visit("quat_norm_tolerance", p.quat_norm_tolerance);
  visit("renormalize", p.renormalize);
  // method separate
  visit("margin", p.margin);
  visit("prior_weight", p.prior_weight);
  visit("falloff_frames", p.falloff_frames);
  visit("relax_steps", p.relax_steps);
  visit("max_joint_change", p.max_joint_change);
}

}  // namespace declash::engine
