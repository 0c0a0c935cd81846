#pragma once
// Which healthy joint(s) drive the free-swinging one in the underactuated stage (docs/dynamics.md,
// "Choosing the active joint"): the scenario's `adjustment: {active: ...}`, the CLI's
// `freeswing adjust --active ...` and Python's `active=` all parse the same text here.
//   auto        the paper's neighbour first (front: J(k−1), J2 when J1 fails), then every other
//               single healthy joint; the default
//   front, back the paper's neighbour J(k−1) / J(k+1)
//   J3          that joint
//   [J3, J5], all  several joints at once by the multi-joint controller ocp (controller_ocp.cpp;
//               refused with a message saying so where the build has no CasADi)
#include <string>
#include <vector>

#include "freeswing/dynamics/reduced_model.hpp"

namespace freeswing {

struct ActiveSpec {
  enum class Kind { Auto, Side, Joint, Several };
  Kind kind = Kind::Auto;
  ActiveSide side = ActiveSide::Front;  // Kind::Side
  std::vector<int> joints;              // 0-based: Kind::Joint (one) and Kind::Several; Several with none = all
  std::string text() const;             // as written: "auto", "front", "J3", "[J3, J5]", "all"
};

// Parses "auto" | "front" | "back" | "J<k>" | "<k>" | "[J3, J5]" | "J3,J5" | "all" (case-insensitive
// joint names). Joint range and the failed joint are checked by active_candidates.
ActiveSpec parse_active_spec(const std::string& text, const std::string& field = "active");

// The single active joints to try, in order (0-based): Side and Joint give one; Auto gives the
// paper's neighbour, then the other neighbour, then the remaining healthy joints from the nearest
// outward (nearer first, proximal before distal at equal distance). InputError naming `field` for
// an out-of-range or failed joint, and for Several (no multi-joint controller is registered).
std::vector<int> active_candidates(int n, int failed, const ActiveSpec& spec, const std::string& field = "active");
// The joints a several-joint controller (ocp) moves at once: Several's list (checked), else every
// healthy joint (all, and auto once every single joint has failed); sorted, 0-based.
std::vector<int> several_active_joints(int n, int failed, const ActiveSpec& spec, const std::string& field = "active");

}  // namespace freeswing
