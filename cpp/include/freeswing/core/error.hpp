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

// A well-formed request the arm cannot carry out (a finding, not a malformed input): e.g. the
// branch the arm is on cannot be mapped from its configuration. An InputError to callers that
// do not distinguish; the treatment reports it as infeasible (exit 3).
class InfeasibleError : public InputError {
 public:
  explicit InfeasibleError(const std::string& what) : InputError(what) {}
};

// Throws InputError(what) unless cond holds.
inline void require(bool cond, const std::string& what) {
  if (!cond) throw InputError(what);
}

}  // namespace freeswing
