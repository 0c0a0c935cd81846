#pragma once
// Reading a user's input file (robot, scenario, obstacles, URDF and obstacle meshes): it must be a
// readable regular file — not a directory, FIFO, socket or device, and not on a kernel pseudo file
// system (procfs, sysfs, ...: their reads can block for ever) — below a size cap (caps.hpp), read
// whole within a deadline (caps::kReadSeconds) before parsing; every failure is an InputError
// naming the file and what the path is.
#include <yaml-cpp/yaml.h>

#include <string>

namespace freeswing::detail {

// The file's bytes into `bytes`; false with `why` ("does not exist", "is a FIFO (named pipe), not a
// regular file", "is on procfs (...)", "is N bytes, above the cap of M bytes", ...) and `missing`
// (no such file) when it cannot be read.
bool read_regular_file(const std::string& path, double max_bytes, std::string& bytes, std::string& why,
                       bool& missing);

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
