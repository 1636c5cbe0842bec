// SPDX-License-Identifier: MIT
// Validated access to YAML maps: every read names its full path, checks type and range, and unknown keys are errors.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "control/core/robot_dims.hpp"

namespace strider::config {

/// A YAML mapping being read. Each accessor marks its key as used; Finish() rejects keys nobody read.
/// Messages look like "scenario.yaml: walk.step_length_m = 1.5 is out of range [0, 0.6] m".
/// @rt init-only
class YamlMap {
 public:
  /// `origin` is the file name used in messages, `path` the dotted path of this map ("" at the top).
  YamlMap(YAML::Node node, std::string origin, std::string path = "");

  /// Parses a file whose top level must be a mapping. @throws core::ConfigError
  static YamlMap LoadFile(const std::string& file);
  static YamlMap LoadString(const std::string& text, const std::string& origin);

  bool Has(const std::string& key) const;
  double Double(const std::string& key, double min, double max, const char* unit,
                std::optional<double> fallback = std::nullopt);
  int Int(const std::string& key, int min, int max, std::optional<int> fallback = std::nullopt);
  bool Bool(const std::string& key, std::optional<bool> fallback = std::nullopt);
  std::string String(const std::string& key, std::optional<std::string> fallback = std::nullopt);
  /// A string that must be one of `allowed`.
  std::string Choice(const std::string& key, std::initializer_list<const char*> allowed,
                     std::optional<std::string> fallback = std::nullopt);
  /// A 3-vector [x, y, z] with each component in [min, max].
  core::Vec3 Vector3(const std::string& key, double min, double max, const char* unit,
                     std::optional<core::Vec3> fallback = std::nullopt);
  /// A list of N numbers, each in [min, max].
  std::vector<double> Doubles(const std::string& key, std::size_t n, double min, double max, const char* unit,
                              std::optional<std::vector<double>> fallback = std::nullopt);
  YamlMap Map(const std::string& key);
  /// Optional sub-map: nullopt when absent.
  std::optional<YamlMap> OptionalMap(const std::string& key);
  /// A sequence of mappings (empty when absent and `required` is false).
  std::vector<YamlMap> Maps(const std::string& key, bool required = false);

  /// Throws if a key was never read ("unknown key 'x' (allowed: a, b, c)").
  void Finish() const;

  std::string Where(const std::string& key) const;  ///< "file: path.key"
  const std::string& origin() const { return origin_; }
  /// Throws ConfigError "file: path.key what" (also for checks across fields, after they were read).
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;

 private:
  YAML::Node Get(const std::string& key) const;

  YAML::Node node_;
  std::string origin_;
  std::string path_;
  std::set<std::string> used_;
};

}  // namespace strider::config
