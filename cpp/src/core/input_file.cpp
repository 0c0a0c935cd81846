#include "detail/input_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"

namespace freeswing::detail {

std::string read_input_file(const std::string& path, const std::string& what, double max_bytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path + ": cannot open " + what + " file (no such file)");
  if (fs::is_directory(st)) throw InputError(path + ": is a directory, not a " + what + " file");
  if (!fs::is_regular_file(st)) throw InputError(path + ": not a regular file (" + what + " file expected)");
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read " + what + " file");
  if (static_cast<double>(size) > max_bytes)
    throw InputError(path + ": " + what + " file of " + std::to_string(size) + " bytes, above the cap of " +
                     std::to_string(static_cast<long long>(max_bytes)) + " bytes");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open " + what + " file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

YAML::Node load_yaml_file(const std::string& path, const std::string& what) {
  const std::string text = read_input_file(path, what, caps::kYamlBytes);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": not valid YAML: " + e.what());
  }
}

void InputFields::fail(const std::string& field, const std::string& msg) const {
  throw InputError(file + ": field '" + field + "': " + msg);
}

double InputFields::num(const YAML::Node& v, const std::string& field) const {
  if (!v || !v.IsScalar()) fail(field, v ? "expected a number" : "missing");
  double x;
  try {
    x = v.as<double>();
  } catch (const YAML::Exception&) {
    fail(field, "expected a number, got '" + v.Scalar() + "'");
  }
  if (!std::isfinite(x)) fail(field, "must be finite");
  return x;
}

}  // namespace freeswing::detail
