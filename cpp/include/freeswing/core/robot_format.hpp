#pragma once
// Robot file formats, in the planners' and controllers' registry shape: each format declares its
// name, its file extensions and its loader in its own file (robot_yaml.cpp, robot_urdf.cpp), and
// one line of robot_format.cpp registers it. Robot::from_file picks the format by extension.
// A new format is its own file (a loader and a RobotFormat function) plus that one line, or a
// register_robot_format() call at run time (a plugin, a test).
#include <functional>
#include <string>
#include <vector>

#include "freeswing/core/robot.hpp"

namespace freeswing {

struct RobotFormat {
  std::string name;                     // "yaml", "urdf"
  std::string description;
  std::vector<std::string> extensions;  // with the dot, matched at the end of the path: ".yaml"
  // True when ChainSelection's base_link/tip_link pick a chain of a tree (URDF); a format that
  // is one chain already refuses a selection, naming the file.
  bool selects_chain = false;
  std::function<Robot(const std::string& path, const ChainSelection& chain)> load;
};

// The built-in formats' declarations (each in its format's file).
RobotFormat yaml_robot_format();
RobotFormat urdf_robot_format();

const std::vector<RobotFormat>& robot_formats();
// The format whose extension ends `path`; InputError naming the file and the known extensions.
const RobotFormat& robot_format_for(const std::string& path);
// Adds a format at run time, or replaces the one of the same name. Not thread-safe: register
// before any robot is loaded.
void register_robot_format(RobotFormat format);

}  // namespace freeswing
