#pragma once
// A minimal streaming JSON writer (objects, arrays, numbers, strings, bools, null). Non-finite
// numbers are written as null, as JSON has no NaN/Inf.
#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "freeswing/core/error.hpp"

namespace freeswing {

class JsonWriter {
 public:
  JsonWriter& begin_object() { sep(); out_ += '{'; first_.push_back(true); return *this; }
  JsonWriter& end_object() { first_.pop_back(); out_ += '}'; return *this; }
  JsonWriter& begin_array() { sep(); out_ += '['; first_.push_back(true); return *this; }
  JsonWriter& end_array() { first_.pop_back(); out_ += ']'; return *this; }
  JsonWriter& key(const std::string& k) {
    sep();
    str(k);
    out_ += ':';
    pending_key_ = true;
    return *this;
  }
  JsonWriter& value(double x) {
    sep();
    if (!std::isfinite(x)) {
      out_ += "null";
    } else {
      // The shortest text that reads back as the same double: a grid angle 0.3 is "0.3", not
      // %.17g's "0.29999999999999999".
      // Beyond 1e17 in exponent form, as %.17g did: a reader must not take 1e20 for an integer.
      char b[32];
      const auto r = std::abs(x) >= 1e17 ? std::to_chars(b, b + sizeof b, x, std::chars_format::scientific)
                                         : std::to_chars(b, b + sizeof b, x);
      out_.append(b, r.ptr);
    }
    return *this;
  }
  JsonWriter& value(int x) { return value_int(x); }
  JsonWriter& value(long x) { return value_int(x); }
  JsonWriter& value(long long x) { return value_int(x); }
  JsonWriter& value(unsigned long x) { return value_int(static_cast<long long>(x)); }
  JsonWriter& value(bool b) { sep(); out_ += b ? "true" : "false"; return *this; }
  JsonWriter& value(const std::string& s) { sep(); str(s); return *this; }
  JsonWriter& value(const char* s) { return value(std::string(s)); }
  JsonWriter& null() { sep(); out_ += "null"; return *this; }
  JsonWriter& value(const Eigen::Vector3d& p) { return array(std::vector<double>{p.x(), p.y(), p.z()}); }
  template <class V>
  JsonWriter& array(const V& v) {
    begin_array();
    for (const auto& x : v) value(x);
    return end_array();
  }
  template <class T>
  JsonWriter& field(const std::string& k, const T& v) { key(k); return value(v); }
  const std::string& str() const { return out_; }

 private:
  JsonWriter& value_int(long long x) { sep(); out_ += std::to_string(x); return *this; }
  void sep() {
    if (pending_key_) { pending_key_ = false; return; }
    if (!first_.empty()) {
      if (!first_.back()) out_ += ',';
      first_.back() = false;
    }
  }
  void str(const std::string& raw) {
    const std::string s = escape_invalid_utf8(raw);  // JSON text is UTF-8
    out_ += '"';
    for (char c : s) {
      switch (c) {
        case '"': out_ += "\\\""; break;
        case '\\': out_ += "\\\\"; break;
        case '\n': out_ += "\\n"; break;
        case '\t': out_ += "\\t"; break;
        default:
          if (static_cast<unsigned char>(c) < 0x20) {
            char b[8];
            std::snprintf(b, sizeof b, "\\u%04x", c);
            out_ += b;
          } else {
            out_ += c;
          }
      }
    }
    out_ += '"';
  }
  std::string out_;
  std::vector<bool> first_;
  bool pending_key_ = false;
};

// The JSON text of anything with a serialiser `void write_json(JsonWriter&, const T&)` (one per
// result type, next to it in its stage: the app, the CLI and Python all write through it).
template <class T>
std::string to_json(const T& x) {
  JsonWriter j;
  write_json(j, x);
  return j.str();
}

// Writes `text` to `path` whole or not at all (temporary file + rename).
bool write_file_atomic(const std::string& path, const std::string& text);

}  // namespace freeswing
