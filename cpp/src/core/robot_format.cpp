#include "freeswing/core/robot_format.hpp"

#include "freeswing/core/error.hpp"
#include "freeswing/core/registry.hpp"

namespace freeswing {

namespace {
Registry<RobotFormat>& registry() {
  static Registry<RobotFormat> formats{{
      yaml_robot_format(),  // robot_yaml.cpp
      urdf_robot_format(),  // robot_urdf.cpp
  }};
  return formats;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
}  // namespace

const std::vector<RobotFormat>& robot_formats() { return registry().entries(); }

// By extension, not by name: the registry's own lookup is by name.
const RobotFormat& robot_format_for(const std::string& path) {
  std::vector<std::string> known;
  for (const RobotFormat& f : robot_formats())
    for (const std::string& e : f.extensions) {
      if (ends_with(path, e)) return f;
      known.push_back(e);
    }
  throw InputError(path + ": unknown robot file type (expected " + join_names(known) + ")");
}

void register_robot_format(RobotFormat format) {
  if (format.name.empty() || format.extensions.empty() || !format.load)
    throw InputError("register_robot_format: a format needs a name, its extensions and a loader");
  registry().add(std::move(format));
}

Robot Robot::from_file(const std::string& path, const ChainSelection& chain) {
  const RobotFormat& f = robot_format_for(path);
  if (!f.selects_chain && (!chain.base_link.empty() || !chain.tip_link.empty()))
    throw InputError(path + ": base_link/tip_link select links of a URDF tree; a " + f.name +
                     " file is one chain already");
  return f.load(path, chain);
}

}  // namespace freeswing
