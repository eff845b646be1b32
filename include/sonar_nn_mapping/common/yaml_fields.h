// Reading YAML fields with errors that name the file, the line and the field.
#pragma once

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "sonar_nn_mapping/common/geometry.h"

namespace sonar_nn {

/// Wraps field access for one source file: every failure throws InputError with
/// "file:line: field: what".
class YamlFields {
 public:
  explicit YamlFields(std::string source) : source_(std::move(source)) {}

  /// Parses text into a root mapping, or throws (syntax error with its line).
  YAML::Node loadRoot(const std::string& text) const;

  [[noreturn]] void fail(const YAML::Node& node, const std::string& field, const std::string& what) const;
  void checkKeys(const YAML::Node& map, const std::string& field, const std::set<std::string>& allowed) const;
  YAML::Node required(const YAML::Node& map, const std::string& key, const std::string& field) const;
  double number(const YAML::Node& node, const std::string& field) const;
  /// `map[key]` as a number, or `fallback` when absent.
  double numberOr(const YAML::Node& map, const std::string& key, const std::string& field, double fallback) const;
  /// A whole number (no fraction).
  long long integer(const YAML::Node& node, const std::string& field) const;
  std::string text(const YAML::Node& node, const std::string& field) const;
  Vec2 point(const YAML::Node& node, const std::string& field) const;
  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

/// "list[i]" for field names.
inline std::string indexedField(const std::string& list, size_t i) { return list + "[" + std::to_string(i) + "]"; }

}  // namespace sonar_nn
