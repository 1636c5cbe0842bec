// SPDX-License-Identifier: MIT
#include "firmware/loaders/yaml_fields.hpp"

#include <cmath>
#include <sstream>

#include "control/core/status.hpp"

namespace strider::config {
namespace {

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string Range(double min, double max, const char* unit) {
  std::string s = "[" + Num(min) + ", " + Num(max) + "]";
  if (unit != nullptr && unit[0] != '\0') s += std::string(" ") + unit;
  return s;
}

}  // namespace

YamlMap::YamlMap(YAML::Node node, std::string origin, std::string path)
    : node_(std::move(node)), origin_(std::move(origin)), path_(std::move(path)) {
  if (!node_.IsMap())
    throw core::ConfigError(origin_ + ": " + (path_.empty() ? std::string("the document") : path_) +
                            " must be a mapping of key: value");
}

YamlMap YamlMap::LoadFile(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw core::ConfigError("cannot open '" + file + "'");
  } catch (const YAML::Exception& e) {
    throw core::ConfigError(file + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return YamlMap(root, file);
}

YamlMap YamlMap::LoadString(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw core::ConfigError(origin + ": malformed YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  return YamlMap(root, origin);
}

std::string YamlMap::Where(const std::string& key) const {
  return origin_ + ": " + (path_.empty() ? key : path_ + "." + key);
}

void YamlMap::Fail(const std::string& key, const std::string& what) const {
  throw core::ConfigError(Where(key) + " " + what);
}

bool YamlMap::Has(const std::string& key) const { return static_cast<bool>(node_[key]); }

YAML::Node YamlMap::Get(const std::string& key) const {
  const YAML::Node n = node_[key];
  return n;
}

double YamlMap::Double(const std::string& key, double min, double max, const char* unit,
                       std::optional<double> fallback) {
  used_.insert(key);
  const YAML::Node n = Get(key);
  if (!n) {
    if (fallback) return *fallback;
    Fail(key, "is missing (a number in " + Range(min, max, unit) + ")");
  }
  double v = 0.0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    Fail(key, "must be a number in " + Range(min, max, unit));
  }
  if (!std::isfinite(v) || v < min || v > max)
    Fail(key, "= " + Num(v) + " is out of range " + Range(min, max, unit));
  return v;
}

int YamlMap::Int(const std::string& key, int min, int max, std::optional<int> fallback) {
  used_.insert(key);
  const YAML::Node n = Get(key);
  if (!n) {
    if (fallback) return *fallback;
    Fail(key, "is missing (an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "])");
  }
  long long v = 0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    v = n.as<long long>();
  } catch (const YAML::Exception&) {
    Fail(key, "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  if (v < min || v > max)
    Fail(key, "= " + std::to_string(v) + " is out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  return static_cast<int>(v);
}

bool YamlMap::Bool(const std::string& key, std::optional<bool> fallback) {
  used_.insert(key);
  const YAML::Node n = Get(key);
  if (!n) {
    if (fallback) return *fallback;
    Fail(key, "is missing (true or false)");
  }
  try {
    if (!n.IsScalar()) throw YAML::Exception(YAML::Mark(), "");
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    Fail(key, "must be true or false");
  }
}

std::string YamlMap::String(const std::string& key, std::optional<std::string> fallback) {
  used_.insert(key);
  const YAML::Node n = Get(key);
  if (!n) {
    if (fallback) return *fallback;
    Fail(key, "is missing (a string)");
  }
  if (!n.IsScalar()) Fail(key, "must be a string");
  return n.as<std::string>();
}

std::string YamlMap::Choice(const std::string& key, std::initializer_list<const char*> allowed,
                            std::optional<std::string> fallback) {
  const std::string v = String(key, std::move(fallback));
  std::string list;
  for (const char* a : allowed) {
    if (v == a) return v;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  Fail(key, "= '" + v + "' is not one of: " + list);
}

std::vector<double> YamlMap::Doubles(const std::string& key, std::size_t n, double min, double max, const char* unit,
                                     std::optional<std::vector<double>> fallback) {
  used_.insert(key);
  const YAML::Node node = Get(key);
  if (!node) {
    if (fallback) return *fallback;
    Fail(key, "is missing (a list of " + std::to_string(n) + " numbers in " + Range(min, max, unit) + ")");
  }
  if (!node.IsSequence() || node.size() != n)
    Fail(key, "must be a list of " + std::to_string(n) + " numbers, each in " + Range(min, max, unit));
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    double v = 0.0;
    try {
      v = node[i].as<double>();
    } catch (const YAML::Exception&) {
      Fail(key, "[" + std::to_string(i) + "] must be a number in " + Range(min, max, unit));
    }
    if (!std::isfinite(v) || v < min || v > max)
      Fail(key, "[" + std::to_string(i) + "] = " + Num(v) + " is out of range " + Range(min, max, unit));
    out[i] = v;
  }
  return out;
}

core::Vec3 YamlMap::Vector3(const std::string& key, double min, double max, const char* unit,
                            std::optional<core::Vec3> fallback) {
  std::optional<std::vector<double>> fb;
  if (fallback) fb = std::vector<double>{fallback->x(), fallback->y(), fallback->z()};
  const auto v = Doubles(key, 3, min, max, unit, fb);
  return core::Vec3(v[0], v[1], v[2]);
}

YamlMap YamlMap::Map(const std::string& key) {
  used_.insert(key);
  const YAML::Node n = Get(key);
  if (!n) Fail(key, "is missing (a mapping)");
  if (!n.IsMap()) Fail(key, "must be a mapping of key: value");
  return YamlMap(n, origin_, path_.empty() ? key : path_ + "." + key);
}

std::optional<YamlMap> YamlMap::OptionalMap(const std::string& key) {
  if (!Has(key)) {
    used_.insert(key);
    return std::nullopt;
  }
  return Map(key);
}

std::vector<YamlMap> YamlMap::Maps(const std::string& key, bool required) {
  used_.insert(key);
  const YAML::Node n = Get(key);
  std::vector<YamlMap> out;
  if (!n || n.IsNull()) {
    if (required) Fail(key, "is missing (a list of mappings)");
    return out;
  }
  if (!n.IsSequence()) Fail(key, "must be a list of mappings");
  const std::string base = path_.empty() ? key : path_ + "." + key;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsMap())
      throw core::ConfigError(origin_ + ": " + base + "[" + std::to_string(i) + "] must be a mapping of key: value");
    out.emplace_back(n[i], origin_, base + "[" + std::to_string(i) + "]");
  }
  return out;
}

void YamlMap::Finish() const {
  for (const auto& kv : node_) {
    // A key can be any YAML node ("[a, b]: 1", "{x: 1}: 2"); only scalar keys can name a field.
    if (!kv.first.IsScalar())
      throw core::ConfigError(origin_ + ": " + (path_.empty() ? std::string("the document") : path_) +
                              " has a key that is not a plain name (line " + std::to_string(kv.first.Mark().line + 1) +
                              ")");
    const std::string k = kv.first.as<std::string>();
    if (used_.count(k) == 0) {
      std::string allowed;
      for (const auto& u : used_) allowed += (allowed.empty() ? "" : ", ") + u;
      throw core::ConfigError(Where(k) + ": unknown key (allowed here: " + allowed + ")");
    }
  }
}

}  // namespace strider::config
