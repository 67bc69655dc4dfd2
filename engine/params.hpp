#pragma once
// Every tunable of detection and repair, with the seed method's defaults (DESIGN §1).

#include <cstdint>
#include <string>

namespace declash::engine {

enum class Method : std::uint8_t {
  seed,      // DESIGN §1.6 exactly: fixed-step Riemannian gradient descent, 120 steps
  separate,  // margin, line search, pose prior, temporal falloff (issue 7)
};

const char* method_name(Method m);
// Parses "seed" / "separate"; returns false on anything else.
bool parse_method(const std::string& text, Method& out);

struct Params {
  float rho = 0.04f;            // sphere radius per meter of bone length
  float lambda = 1.0f;          // weight of the capsule energy
  int exclude_depth = 2;        // joint pairs at tree distance <= this are never tested; siblings too
  float step_size = 0.05f;      // eta of the gradient step
  int steps = 120;              // gradient steps per colliding frame
  float tolerance = 1e-4f;      // meters: deepest penetration at or under this counts as repaired
  bool exclude_rest_overlaps = false;  // also drop pairs that already overlap in the rest pose
  Method method = Method::seed;

  // frame validity: a quaternion with |q| outside [1 - tol, 1 + tol], zero or non-finite makes the
  // frame `invalid` (passed through untouched) unless renormalize is set and |q| is finite and nonzero
  float quat_norm_tolerance = 1e-3f;
  bool renormalize = false;

  // method `separate` only
  float margin = 1e-3f;         // meters of clearance the optimiser aims for
  float prior_weight = 0.01f;   // weight of the stay-close-to-the-original term
  int falloff_frames = 6;       // half-width of the temporal blending window
};

// Calls visit(name, field) for every numeric parameter a run records in its provenance, in one fixed
// order (field is float&, int& or bool&, const for a const Params), so that the provenance writer and
// its reader cannot drift apart. The method is recorded separately, as text.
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
  visit("margin", p.margin);
  visit("prior_weight", p.prior_weight);
  visit("falloff_frames", p.falloff_frames);
}

}  // namespace declash::engine
