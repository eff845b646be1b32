#include "sonar_nn_mapping/common/yaml_fields.h"

#include <cmath>
#include <sstream>

#include "sonar_nn_mapping/common/error.h"

namespace sonar_nn {

YAML::Node YamlFields::loadRoot(const std::string& text) const {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source_ + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(source_ + ": expected a YAML mapping at the top level");
  return root;
}

void YamlFields::fail(const YAML::Node& node, const std::string& field, const std::string& what) const {
  std::ostringstream msg;
  msg << source_;
  if (node.IsDefined() && node.Mark().line >= 0) msg << ":" << node.Mark().line + 1;
  msg << ": " << (field.empty() ? "" : field + ": ") << what;
  throw InputError(msg.str());
}

void YamlFields::checkKeys(const YAML::Node& map, const std::string& field,
                           const std::set<std::string>& allowed) const {
  if (!map.IsMap()) fail(map, field, "expected a mapping");
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) fail(kv.first, field, "a key must be a name, not a list or a mapping");
    const std::string key = kv.first.Scalar();
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(kv.first, field, "unknown key '" + key + "' (allowed: " + list + ")");
    }
  }
}

YAML::Node YamlFields::required(const YAML::Node& map, const std::string& key, const std::string& field) const {
  if (!map.IsMap()) fail(map, field, "expected a mapping with the key '" + key + "'");
  const YAML::Node n = map[key];
  if (!n) fail(map, field, "missing required key '" + key + "'");
  return n;
}

double YamlFields::number(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) fail(node, field, "expected a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(node, field, "'" + node.Scalar() + "' is not a number");
  }
  if (!std::isfinite(v)) fail(node, field, "must be finite (NaN and Inf are not allowed)");
  return v;
}

double YamlFields::numberOr(const YAML::Node& map, const std::string& key, const std::string& field,
                            double fallback) const {
  if (!map.IsMap()) fail(map, field, "expected a mapping");
  const YAML::Node n = map[key];
  return n ? number(n, field.empty() ? key : field + "." + key) : fallback;
}

long long YamlFields::integer(const YAML::Node& node, const std::string& field) const {
  const double v = number(node, field);
  if (v != std::floor(v)) fail(node, field, "expected a whole number");
  // Beyond long long's range the conversion is undefined: refuse it (2^63 is exact in double).
  if (!(v >= -9223372036854775808.0 && v < 9223372036854775808.0)) fail(node, field, "is out of range for a whole number");
  return static_cast<long long>(v);
}

std::string YamlFields::text(const YAML::Node& node, const std::string& field) const {
  if (!node.IsScalar()) fail(node, field, "expected a text value");
  return node.Scalar();
}

Vec2 YamlFields::point(const YAML::Node& node, const std::string& field) const {
  if (!node.IsSequence() || node.size() != 2) fail(node, field, "expected a point [x, y]");
  return Vec2(number(node[0], field + "[0]"), number(node[1], field + "[1]"));
}

}  // namespace sonar_nn
