#pragma once
// Every user-caused failure is an InputError whose message names the bad field or argument.
// The bindings map it to freeswing.InputError (a ValueError subclass); the apps exit with code 2.
#include <stdexcept>
#include <string>

namespace freeswing {

class InputError : public std::invalid_argument {
 public:
  explicit InputError(const std::string& what) : std::invalid_argument(what) {}
};

// Throws InputError(what) unless cond holds.
inline void require(bool cond, const std::string& what) {
  if (!cond) throw InputError(what);
}
// The same for a literal message: no string is built unless it fails (allocation-free checks).
inline void require(bool cond, const char* what) {
  if (!cond) throw InputError(what);
}

}  // namespace freeswing
