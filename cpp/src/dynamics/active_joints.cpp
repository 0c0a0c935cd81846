#include "freeswing/dynamics/active_joints.hpp"
#include "freeswing/dynamics/controller.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "freeswing/core/error.hpp"

namespace freeswing {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

int joint_of(const std::string& t, const std::string& field) {
  std::string s = lower(trim(t));
  if (!s.empty() && s[0] == 'j') s = s.substr(1);
  char* end = nullptr;
  const long k = s.empty() ? 0 : std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || k < 1 || k > 1000)
    throw InputError(field + ": expected auto, front, back, all, a joint J<k> or a list [J<k>, ...], got '" +
                     trim(t) + "'");
  return static_cast<int>(k - 1);
}

}  // namespace

std::string ActiveSpec::text() const {
  switch (kind) {
    case Kind::Auto: return "auto";
    case Kind::Side: return side == ActiveSide::Front ? "front" : "back";
    case Kind::Joint: return "J" + std::to_string(joints.at(0) + 1);
    default: {
      if (joints.empty()) return "all";
      std::string s = "[";
      for (size_t i = 0; i < joints.size(); ++i) s += (i ? ", J" : "J") + std::to_string(joints[i] + 1);
      return s + "]";
    }
  }
}

ActiveSpec parse_active_spec(const std::string& text, const std::string& field) {
  ActiveSpec a;
  std::string s = lower(trim(text));
  if (s == "auto") return a;
  if (s == "front" || s == "back") {
    a.kind = ActiveSpec::Kind::Side;
    a.side = s == "front" ? ActiveSide::Front : ActiveSide::Back;
    return a;
  }
  if (s == "all") {
    a.kind = ActiveSpec::Kind::Several;
    return a;
  }
  if (!s.empty() && s.front() == '[') {
    if (s.back() != ']') throw InputError(field + ": unbalanced list '" + trim(text) + "'");
    s = s.substr(1, s.size() - 2);
  }
  size_t start = 0;
  while (true) {
    const size_t comma = s.find(',', start);
    a.joints.push_back(joint_of(s.substr(start, comma == std::string::npos ? std::string::npos : comma - start), field));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  std::vector<int> u = a.joints;
  std::sort(u.begin(), u.end());
  if (std::adjacent_find(u.begin(), u.end()) != u.end())
    throw InputError(field + ": a joint is listed twice in '" + trim(text) + "'");
  a.kind = a.joints.size() == 1 ? ActiveSpec::Kind::Joint : ActiveSpec::Kind::Several;
  return a;
}

std::vector<int> active_candidates(int n, int failed, const ActiveSpec& spec, const std::string& field) {
  require(failed >= 0 && failed < n, "failed_joint: out of range J1..J" + std::to_string(n));
  auto check = [&](int j) {
    if (j < 0 || j >= n) throw InputError(field + ": J" + std::to_string(j + 1) + " is not a joint of this arm (J1..J" + std::to_string(n) + ")");
    if (j == failed) throw InputError(field + ": J" + std::to_string(j + 1) + " is the failed joint; the active joint must be a healthy one");
  };
  switch (spec.kind) {
    case ActiveSpec::Kind::Side: return {side_joint(n, failed, spec.side)};
    case ActiveSpec::Kind::Joint: check(spec.joints.at(0)); return {spec.joints[0]};
    case ActiveSpec::Kind::Several: {
      for (int j : spec.joints) check(j);
      bool several = false;
      for (const auto& c : controller_registry()) several = several || c.spec.several_joints;
      if (!several)
        throw InputError(field + ": '" + spec.text() + "' asks for several active joints at once, which needs a "
                         "multi-joint controller; none is registered in this build (give one joint, or auto to "
                         "try every single one)");
      return {};  // no single joint: several_active_joints() gives the set
    }
    default: break;
  }
  std::vector<int> c{side_joint(n, failed, ActiveSide::Front)};
  for (int d = 1; d < n; ++d)
    for (int j : {failed - d, failed + d})
      if (j >= 0 && j < n && std::find(c.begin(), c.end(), j) == c.end()) c.push_back(j);
  return c;
}

}  // namespace freeswing

namespace freeswing {

std::vector<int> several_active_joints(int n, int failed, const ActiveSpec& spec, const std::string& field) {
  if (spec.kind == ActiveSpec::Kind::Several && !spec.joints.empty()) {
    (void)active_candidates(n, failed, spec, field);  // range and failed-joint checks
    std::vector<int> v = spec.joints;
    std::sort(v.begin(), v.end());
    return v;
  }
  std::vector<int> v;
  for (int j = 0; j < n; ++j)
    if (j != failed) v.push_back(j);
  return v;
}

}  // namespace freeswing
