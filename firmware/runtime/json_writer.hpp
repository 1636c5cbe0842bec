// SPDX-License-Identifier: MIT
// Minimal JSON emitter for summary.json and the jitter/campaign reports (objects, arrays, numbers, strings, bools).
#pragma once

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace strider::firmware {

class JsonWriter {
 public:
  JsonWriter& BeginObject(const char* key = nullptr) { return Open(key, '{'); }
  JsonWriter& EndObject() { return Close('}'); }
  JsonWriter& BeginArray(const char* key = nullptr) { return Open(key, '['); }
  JsonWriter& EndArray() { return Close(']'); }
  JsonWriter& Number(const char* key, double v) {
    Key(key);
    if (std::isfinite(v)) {
      std::ostringstream os;
      os << std::setprecision(12) << v;
      out_ += os.str();
    } else {
      out_ += "null";  // JSON has no NaN/Inf
    }
    return *this;
  }
  JsonWriter& Integer(const char* key, long long v) {
    Key(key);
    out_ += std::to_string(v);
    return *this;
  }
  JsonWriter& Bool(const char* key, bool v) {
    Key(key);
    out_ += v ? "true" : "false";
    return *this;
  }
  JsonWriter& String(const char* key, const std::string& v) {
    Key(key);
    out_ += '"';
    for (const char c : v) {
      switch (c) {
        case '"': out_ += "\\\""; break;
        case '\\': out_ += "\\\\"; break;
        case '\n': out_ += "\\n"; break;
        case '\t': out_ += "\\t"; break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
            out_ += buf;
          } else {
            out_ += c;
          }
      }
    }
    out_ += '"';
    return *this;
  }
  JsonWriter& Numbers(const char* key, const std::vector<double>& v) {
    BeginArray(key);
    for (const double x : v) Number(nullptr, x);
    return EndArray();
  }
  /// Inserts already-formatted JSON as a value.
  JsonWriter& Raw(const char* key, const std::string& json) {
    Key(key);
    out_ += json;
    return *this;
  }
  const std::string& str() const { return out_; }

 private:
  JsonWriter& Open(const char* key, char c) {
    Key(key);
    out_ += c;
    first_.push_back(true);
    return *this;
  }
  JsonWriter& Close(char c) {
    first_.pop_back();
    out_ += '\n';
    out_.append(2 * first_.size(), ' ');
    out_ += c;
    return *this;
  }
  void Key(const char* key) {
    if (!first_.empty()) {
      if (!first_.back()) out_ += ',';
      first_.back() = false;
      out_ += '\n';
      out_.append(2 * first_.size(), ' ');
    }
    if (key != nullptr) {
      out_ += '"';
      out_ += key;
      out_ += "\": ";
    }
  }
  std::string out_;
  std::vector<bool> first_;
};

}  // namespace strider::firmware
