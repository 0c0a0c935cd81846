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

// The fields of one input file (robot, scenario, obstacles): every error is an InputError
// "<file>: field '<field>': <why>". The file readers extend it with their own field kinds.
struct InputFields {
  std::string file;
  [[noreturn]] void fail(const std::string& field, const std::string& msg) const;
  // A finite number: "missing" for an absent node, "expected a number[, got '…']" otherwise.
  double num(const YAML::Node& v, const std::string& field) const;
};

}  // namespace freeswing::detail
