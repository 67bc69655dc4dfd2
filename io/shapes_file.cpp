#include "io/shapes_file.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/error.hpp"

namespace declash::io {
namespace {

[[noreturn]] void reject(const std::string& name, const std::string& where, const std::string& problem) {
  throw Error(ErrorKind::bad_data, name + (where.empty() ? "" : ":" + where) + ": " + problem);
}

// a radius in meters, or "none"; sets radius (or none) and returns true when the key is present
bool read_radius(const nlohmann::json& entry, const char* key, const std::string& name, const std::string& where,
                 float& radius, bool& none) {
  if (!entry.contains(key)) return false;
  const nlohmann::json& v = entry.at(key);
  const std::string at = where + "." + key;
  if (v.is_string()) {
    if (v.get<std::string>() != "none") reject(name, at, "expected a radius in meters or \"none\", got \"" + v.get<std::string>() + "\"");
    none = true;
    return true;
  }
  if (!v.is_number()) reject(name, at, "expected a radius in meters or \"none\", got " + v.dump());
  const double r = v.get<double>();
  if (!std::isfinite(r) || r < 0.0 || r > 10.0)
    reject(name, at, "a radius must be finite, >= 0 and at most 10 m, got " + v.dump());
  radius = static_cast<float>(r);
  return true;
}

}  // namespace

engine::CollisionShapes parse_shapes_json(const std::string& text, const std::string& name) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    reject(name, "", std::string("not valid JSON: ") + e.what());
  }
  if (!doc.is_object()) reject(name, "", "expected a JSON object with a \"shapes\" list");
  for (const auto& [key, value] : doc.items())
    if (key != "format" && key != "version" && key != "base" && key != "shapes")
      reject(name, key, "unknown key (expected format, version, base, shapes)");
  if (doc.contains("format") && doc["format"] != "declash.shapes")
    reject(name, "format", "expected \"declash.shapes\", got " + doc["format"].dump());
  if (doc.contains("version") && doc["version"] != 1) reject(name, "version", "expected 1, got " + doc["version"].dump());

  engine::CollisionShapes shapes;
  shapes.source = engine::ShapeSource::file;
  shapes.file = name;
  if (doc.contains("base")) {
    const nlohmann::json& base = doc["base"];
    if (base == "seed") shapes.base = engine::ShapeSource::seed;
    else if (base == "body") shapes.base = engine::ShapeSource::body;
    else reject(name, "base", "expected \"seed\" or \"body\", got " + base.dump());
  }
  if (!doc.contains("shapes") || !doc["shapes"].is_array()) reject(name, "shapes", "expected a list of rules");
  std::size_t index = 0;
  for (const nlohmann::json& entry : doc["shapes"]) {
    const std::string where = "shapes[" + std::to_string(index++) + "]";
    if (!entry.is_object()) reject(name, where, "expected an object {\"joint\": NAME or GLOB, \"sphere\": R, \"capsule\": R}");
    for (const auto& [key, value] : entry.items())
      if (key != "joint" && key != "sphere" && key != "capsule")
        reject(name, where + "." + key, "unknown key (expected joint, sphere, capsule)");
    if (!entry.contains("joint") || !entry["joint"].is_string() || entry["joint"].get<std::string>().empty())
      reject(name, where + ".joint", "expected a joint name or glob pattern");
    engine::ShapeRule rule;
    rule.pattern = entry["joint"].get<std::string>();
    const bool sphere = read_radius(entry, "sphere", name, where, rule.sphere, rule.sphere_none);
    const bool capsule = read_radius(entry, "capsule", name, where, rule.capsule, rule.capsule_none);
    if (!sphere && !capsule) reject(name, where, "sets neither \"sphere\" nor \"capsule\"");
    shapes.rules.push_back(std::move(rule));
  }
  return shapes;
}

engine::CollisionShapes read_shapes_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::missing_input, path + ": cannot open the shapes file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw Error(ErrorKind::missing_input, path + ": cannot read the shapes file");
  return parse_shapes_json(text.str(), path);
}

}  // namespace declash::io
