#pragma once
// Reading a user's input file: it must be a readable regular file below a size cap (caps.hpp),
// read whole before parsing; every failure is an InputError naming the file.
#include <yaml-cpp/yaml.h>

#include <string>

namespace freeswing::detail {

// The file's bytes; `what` names it in messages ("scenario", "robot").
std::string read_input_file(const std::string& path, const std::string& what, double max_bytes);

// A YAML document from a file; parse errors (also too-deep nesting) are InputErrors.
YAML::Node load_yaml_file(const std::string& path, const std::string& what);

}  // namespace freeswing::detail
