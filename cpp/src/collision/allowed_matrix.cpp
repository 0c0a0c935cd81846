// The allowed-collision matrix's files: SRDF <disable_collisions> and the sampled matrix's cache.
#include "collision/allowed_matrix.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/input_file.hpp"
#include "freeswing/core/error.hpp"

namespace freeswing::detail {

namespace {
constexpr double kSrdfBytes = 64.0 * 1024 * 1024;
constexpr const char* kCacheHeader = "# freeswing allowed-collision matrix v1 key ";
}  // namespace

std::vector<AllowedPair> read_srdf_disabled(const std::string& path) {
  std::string text = read_input_file(path, "robot.srdf", kSrdfBytes);
  // Comments out first: a commented-out pair is not a pair.
  for (size_t a = text.find("<!--"); a != std::string::npos; a = text.find("<!--", a)) {
    const size_t e = text.find("-->", a + 4);
    text.erase(a, e == std::string::npos ? std::string::npos : e + 3 - a);
  }
  static const std::regex elem("<\\s*disable_collisions\\b([^>]*)>");
  static const std::regex attr("([A-Za-z_0-9]+)\\s*=\\s*(\"([^\"]*)\"|'([^']*)')");
  std::vector<AllowedPair> out;
  for (std::sregex_iterator it(text.begin(), text.end(), elem), end; it != end; ++it) {
    const std::string attrs = (*it)[1];
    AllowedPair p;
    for (std::sregex_iterator a(attrs.begin(), attrs.end(), attr); a != end; ++a) {
      const std::string k = (*a)[1], v = (*a)[3].matched ? (*a)[3].str() : (*a)[4].str();
      if (k == "link1") p.link1 = v;
      else if (k == "link2") p.link2 = v;
      else if (k == "reason") p.reason = v;
    }
    if (p.link1.empty() || p.link2.empty())
      throw InputError(path + ": field 'robot.srdf': a <disable_collisions> without link1 and link2");
    p.reason = "srdf: " + (p.reason.empty() ? std::string("disabled") : p.reason);
    out.push_back(p);
  }
  if (out.empty()) throw InputError(path + ": field 'robot.srdf': no <disable_collisions> element in the file");
  return out;
}

std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h) {
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

std::string matrix_cache_path(std::uint64_t key) {
  namespace fs = std::filesystem;
  fs::path dir;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) dir = fs::path(x);
  else if (const char* h = std::getenv("HOME"); h && *h) dir = fs::path(h) / ".cache";
  else return "";
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.tsv", static_cast<unsigned long long>(key));
  return (dir / "freeswing" / "allowed_matrix" / name).string();
}

bool read_cached_matrix(const std::string& path, std::uint64_t key, std::vector<AllowedPair>& out) {
  if (path.empty()) return false;
  std::ifstream f(path);
  if (!f) return false;
  std::string line;
  char want[64];
  std::snprintf(want, sizeof want, "%016llx", static_cast<unsigned long long>(key));
  if (!std::getline(f, line) || line != std::string(kCacheHeader) + want) return false;
  std::vector<AllowedPair> v;
  while (std::getline(f, line)) {
    if (line == "# end") {
      out = std::move(v);
      return true;  // only a complete file counts
    }
    std::istringstream s(line);
    AllowedPair p;
    if (!std::getline(s, p.link1, '\t') || !std::getline(s, p.link2, '\t') || !std::getline(s, p.reason)) return false;
    v.push_back(p);
  }
  return false;
}

void write_cached_matrix(const std::string& path, std::uint64_t key, const std::vector<AllowedPair>& pairs) {
  namespace fs = std::filesystem;
  if (path.empty()) return;
  std::error_code ec;
  fs::create_directories(fs::path(path).parent_path(), ec);
  if (ec) return;
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::trunc);
    if (!f) return;
    char k[64];
    std::snprintf(k, sizeof k, "%016llx", static_cast<unsigned long long>(key));
    f << kCacheHeader << k << "\n";
    for (const auto& p : pairs) f << p.link1 << '\t' << p.link2 << '\t' << p.reason << '\n';
    f << "# end\n";
    if (!f.flush()) {
      fs::remove(tmp, ec);
      return;
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) fs::remove(tmp, ec);
}

}  // namespace freeswing::detail
