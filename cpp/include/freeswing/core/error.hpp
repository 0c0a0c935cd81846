#pragma once
// Every user-caused failure is an InputError whose message names the bad field or argument.
// The bindings map it to freeswing.InputError (a ValueError subclass); the apps exit with code 2.
// Messages are valid UTF-8: bytes of a user's file that are not (a non-UTF-8 key, say) are shown
// as \xNN escapes.
#include <stdexcept>
#include <string>

namespace freeswing {

// `s` with every byte that is not part of a well-formed UTF-8 sequence written as \xNN.
inline std::string escape_invalid_utf8(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  const auto* p = reinterpret_cast<const unsigned char*>(s.data());
  const size_t n = s.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && i + len <= n;
    for (size_t k = 1; ok && k < len; ++k) ok = (p[i + k] & 0xC0) == 0x80;
    if (ok && len > 1) {  // no overlong forms, surrogates or code points above U+10FFFF
      unsigned cp = c & (0x7F >> len);
      for (size_t k = 1; k < len; ++k) cp = (cp << 6) | (p[i + k] & 0x3F);
      static const unsigned min_cp[5] = {0, 0, 0x80, 0x800, 0x10000};
      ok = cp >= min_cp[len] && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    }
    if (ok) {
      out.append(s, i, len);
      i += len;
    } else {
      static const char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 0xF];
      ++i;
    }
  }
  return out;
}

class InputError : public std::invalid_argument {
 public:
  explicit InputError(const std::string& what) : std::invalid_argument(escape_invalid_utf8(what)) {}
};

// A well-formed request the arm cannot carry out is not an error: it is an outcome, said by the
// stage's result (PassiveResult::refusal, HealthyResult::refusal, DwwikpMap::infeasible,
// PlanResult::infeasible) and gathered by treat() into TreatmentResult::outcome.

// Throws InputError(what) unless cond holds.
inline void require(bool cond, const std::string& what) {
  if (!cond) throw InputError(what);
}
// The same for a literal message: no string is built unless it fails (allocation-free checks).
inline void require(bool cond, const char* what) {
  if (!cond) throw InputError(what);
}

}  // namespace freeswing
