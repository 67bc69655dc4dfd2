// The registry of repair methods (engine/methods/registry.hpp) and the interface every method has
// (engine/methods/repair_method.hpp): one row per Method, names that parse back, recorded parameters that
// cannot drift from the provenance list, and each method's needs of its neighbours.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "engine/methods/registry.hpp"
#include "engine/temporal_falloff.hpp"

namespace declash::engine {
namespace {

TEST(MethodRegistry, EveryMethodHasOneRowWhoseNameParsesBack) {
  std::set<int> ids;
  for (const MethodEntry& e : method_registry()) {
    EXPECT_TRUE(ids.insert(static_cast<int>(e.id)).second) << e.name << " registered twice";
    Method parsed = e.id == Method::seed ? Method::separate : Method::seed;
    ASSERT_TRUE(parse_method(e.name, parsed)) << e.name;
    EXPECT_EQ(parsed, e.id);
    EXPECT_STREQ(method_name(e.id), e.name);
    Params p;
    p.method = e.id;
    EXPECT_EQ(make_method(p)->id(), e.id) << e.name;
  }
  EXPECT_EQ(static_cast<int>(ids.size()), kMethodCount);
  EXPECT_STREQ(method_registry().front().name, "separate") << "the default method comes first";
  Method unused = Method::seed;
  EXPECT_FALSE(parse_method("sperate", unused));
  EXPECT_EQ(find_method("nope"), nullptr);
}

// the provenance records every parameter of for_each_recorded_param; the methods' own parameters must be
// exactly its tail, in registry order, so that a method's new parameter is recorded and read back
TEST(MethodRegistry, MethodParametersAreTheTailOfTheRecordedParameters) {
  std::vector<std::string> recorded;
  Params p;
  for_each_recorded_param(p, [&](const char* name, auto&) { recorded.emplace_back(name); });
  std::vector<std::string> own;
  for (const MethodEntry& e : method_registry())
    for (const MethodParam& param : e.params) {
      own.emplace_back(param.name);
      EXPECT_TRUE((param.real == nullptr) != (param.integer == nullptr)) << param.name;
      EXPECT_EQ(std::string(param.flag).rfind("--", 0), 0u) << param.flag;
    }
  ASSERT_LE(own.size(), recorded.size());
  const std::vector<std::string> tail(recorded.end() - static_cast<std::ptrdiff_t>(own.size()), recorded.end());
  EXPECT_EQ(tail, own);
  // and each one points at the field of that name: writing through the registry changes what is recorded
  for (const MethodEntry& e : method_registry())
    for (const MethodParam& param : e.params) {
      Params changed;
      if (param.real != nullptr) changed.*param.real += 1.0f;
      else changed.*param.integer += 1;
      int differing = 0;
      std::string which;
      Params plain;
      std::vector<double> a, b;
      for_each_recorded_param(plain, [&](const char*, auto& v) { a.push_back(static_cast<double>(v)); });
      for_each_recorded_param(changed, [&](const char*, auto& v) { b.push_back(static_cast<double>(v)); });
      for (std::size_t k = 0; k < a.size(); ++k)
        if (a[k] != b[k]) ++differing, which = recorded[k];
      EXPECT_EQ(differing, 1) << param.name;
      EXPECT_EQ(which, param.name);
    }
}

TEST(MethodRegistry, NeighboursEachMethodNeeds) {
  Params p;
  p.method = Method::seed;
  EXPECT_EQ(make_method(p)->context_frames(), 0);
  EXPECT_FALSE(make_method(p)->inflation().has_value());
  EXPECT_FALSE(make_method(p)->writes_only_repairs());
  p.method = Method::separate;
  p.falloff_frames = 6;
  p.margin = 0.002f;
  const auto separate = make_method(p);
  EXPECT_EQ(separate->context_frames(), 6 + kSmoothingRadius);
  EXPECT_EQ(separate->inflation().value_or(-1.0f), 0.001f);
  EXPECT_TRUE(separate->writes_only_repairs());
  EXPECT_TRUE(separate->needs_original());
  p.falloff_frames = 0;
  EXPECT_EQ(make_method(p)->context_frames(), 0);
  EXPECT_FALSE(make_method(p)->needs_original());
}

}  // namespace
}  // namespace declash::engine
