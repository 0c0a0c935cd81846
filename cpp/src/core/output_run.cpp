#include "freeswing/core/output_run.hpp"

#include <fcntl.h>
#include <openssl/evp.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <stdexcept>

#include "freeswing/core/error.hpp"
#include "freeswing/core/json_writer.hpp"

#ifndef FREESWING_VERSION
#define FREESWING_VERSION "unknown"
#endif

namespace freeswing {

namespace fs = std::filesystem;

namespace {

std::atomic<int> g_counter{0};

// Tests: FREESWING_TEST_KILL_AT=<step> makes commit() SIGKILL its own process at that step
// (manifest, exchange, aside, moved, cleaned), to check what a kill there leaves;
// FREESWING_TEST_NO_EXCHANGE=1 takes the two-rename path.
void test_kill_point(const char* step) {
  const char* at = std::getenv("FREESWING_TEST_KILL_AT");
  if (at && std::strcmp(at, step) == 0) kill(getpid(), SIGKILL);
}

bool pid_alive(long pid) { return pid > 0 && (kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

// ".<name>.<kind>-<pid>-<n>" → pid, or -1 if `entry` is not such a name.
long owner_pid(const std::string& entry, const std::string& prefix) {
  if (entry.compare(0, prefix.size(), prefix) != 0) return -1;
  const std::string rest = entry.substr(prefix.size());
  char* end = nullptr;
  const long pid = std::strtol(rest.c_str(), &end, 10);
  return end && *end == '-' ? pid : -1;
}

fs::path normal(const std::string& target) {
  fs::path p = fs::path(target).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "out/" → "out"
  return p;
}

// Files (not folders) under `run` that its manifest.json does not list, '/'-separated; `ok` is
// false if the manifest cannot be read. Those are a user's files: the swap would delete them.
std::vector<std::string> unlisted_files(const fs::path& run, bool& ok) {
  std::set<std::string> listed;
  ok = true;
  try {
    const YAML::Node m = YAML::LoadFile((run / "manifest.json").string());  // JSON is YAML
    for (const auto& f : m["files"]) listed.insert(f["name"].as<std::string>());
  } catch (const std::exception&) {
    ok = false;
  }
  std::vector<std::string> extra;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(run, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it->is_directory(ec) && !it->is_symlink(ec)) continue;
    const std::string rel = fs::relative(it->path(), run, ec).generic_string();
    if (rel != "manifest.json" && !listed.count(rel)) extra.push_back(rel);
  }
  std::sort(extra.begin(), extra.end());
  return extra;
}

std::string some(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size() && i < 5; ++i) s += (i ? ", " : "") + v[i];
  if (v.size() > 5) s += ", ... (" + std::to_string(v.size()) + " files)";
  return s;
}

// The folder that receives the run must be writable, and the target itself (if it exists) must
// be on the same file system as its parent: the run is swapped in by renaming folders, which a
// read-only file system or a mount point refuses — found here, before any work, not at commit.
void check_writable(const fs::path& t, const fs::path& parent, const std::string& argname,
                    const std::string& target) {
  struct stat ps {}, ts {};
  if (::stat(parent.c_str(), &ps) == 0 && ::access(parent.c_str(), W_OK) != 0)
    throw InputError(argname + ": cannot write beside '" + target + "' (the folder '" + parent.string() +
                     "' is " + (errno == EROFS ? "on a read-only file system" : "not writable") + ")");
  if (::stat(t.c_str(), &ts) != 0) return;
  if (ts.st_dev != ps.st_dev)
    throw InputError(argname + ": '" + target + "' is a mount point (another file system than its parent "
                     "folder): a run is swapped into place by renaming the folder, which a mount point "
                     "cannot be; give a folder inside it");
  if (::access(t.c_str(), W_OK) != 0)
    throw InputError(argname + ": '" + target + "' is " +
                     (errno == EROFS ? "on a read-only file system" : "not writable"));
}

}  // namespace

const char* freeswing_version() { return FREESWING_VERSION; }

std::string sha256_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot read for its checksum");
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("sha256: OpenSSL could not start a digest");
  std::vector<char> buf(1 << 16);
  while (f) {
    f.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    if (f.gcount() > 0) EVP_DigestUpdate(ctx.get(), buf.data(), static_cast<size_t>(f.gcount()));
  }
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_DigestFinal_ex(ctx.get(), md, &len);
  static const char hex[] = "0123456789abcdef";
  std::string out;
  for (unsigned i = 0; i < len; ++i) out += hex[md[i] >> 4], out += hex[md[i] & 0xF];
  return out;
}

OutputRun::OutputRun(const std::string& target, const std::string& tool, const std::string& argname,
                     bool amend)
    : tool_(tool), amend_(amend) {
  fs::path t = normal(target);
  if (t.empty() || t.filename() == "." || t.filename() == "..")
    throw InputError(argname + ": '" + target + "' is not a folder name a run can be written to");
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(t, ec))) {
    // A symbolic link is written through: the run goes to the folder it points to (replacing the
    // link by a folder would leave its target behind, empty or with an old run).
    const fs::path real = fs::canonical(t, ec);
    if (ec || !fs::is_directory(real, ec))
      throw InputError(argname + ": '" + target + "' is a symbolic link to '" + fs::read_symlink(t, ec).string() +
                       "', which is not an existing folder: create that folder, or give another --out");
    t = real;
  }
  target_ = t.string();
  const fs::path parent = t.has_parent_path() ? t.parent_path() : fs::path(".");
  const std::string name = t.filename().string();
  const auto st = fs::symlink_status(t, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(fs::status(t, ec)))
      throw InputError(argname + ": '" + target + "' exists and is not a folder");
    if (!fs::is_empty(t, ec) && !fs::exists(t / "manifest.json", ec))
      throw InputError(argname + ": '" + target + "' is a folder holding other files (no manifest.json "
                       "of a freeswing run): give a new or an empty folder");
    if (!amend && fs::exists(t / "manifest.json", ec)) {
      bool ok = true;
      const std::vector<std::string> extra = unlisted_files(t, ok);
      if (!ok)
        throw InputError(argname + ": '" + target + "' has a manifest.json that cannot be read: it is not "
                         "replaced (give another folder, or delete it yourself)");
      if (!extra.empty())
        throw InputError(argname + ": '" + target + "' holds files that are not part of its previous run (" +
                         some(extra) + "): replacing the run would delete them; move them away, or give "
                         "another folder");
    }
  }
  if (fs::exists(parent, ec)) check_writable(t, parent, argname, target);
  if (amend && !fs::exists(t / "manifest.json", ec))
    throw InputError(argname + ": '" + target + "' is not a freeswing run (no manifest.json)");
  fs::create_directories(parent, ec);
  if (ec) throw InputError(argname + ": cannot create the folder '" + parent.string() + "': " + ec.message());

  // Leftovers of runs that were killed: staging folders (deleted), and a previous run moved
  // aside by the two-rename swap (put back if the new one never arrived, else deleted).
  const std::string staging_prefix = "." + name + ".staging-", old_prefix = "." + name + ".old-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string entry = e.path().filename().string();
    const long sp = owner_pid(entry, staging_prefix), op = owner_pid(entry, old_prefix);
    std::error_code ec2;
    if (sp >= 0 && !pid_alive(sp)) {
      fs::remove_all(e.path(), ec2);
    } else if (op >= 0 && !pid_alive(op)) {
      if (!fs::exists(t, ec2) && fs::exists(e.path() / "manifest.json", ec2)) fs::rename(e.path(), t, ec2);
      else fs::remove_all(e.path(), ec2);
    }
  }
  staging_ = (parent / (staging_prefix + std::to_string(getpid()) + "-" + std::to_string(g_counter++))).string();
  fs::remove_all(staging_, ec);
  if (!fs::create_directory(staging_, ec) || ec)
    throw InputError(argname + ": cannot create a folder beside '" + target + "': " + ec.message());
  open_ = true;
  if (amend) {
    // Copies, not hard links: a writer may rewrite a file in place.
    fs::copy(t, staging_, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
    if (ec) {
      abort();
      throw InputError(argname + ": cannot copy the run '" + target + "': " + ec.message());
    }
  }
}

OutputRun::~OutputRun() {
  if (open_ && !committed_) abort();
}

void OutputRun::abort() {
  std::error_code ec;
  if (open_) fs::remove_all(staging_, ec);
  open_ = false;
}

std::string OutputRun::path(const std::string& name) const {
  require(open_ && !committed_, "output run: already committed or aborted");
  const fs::path rel = fs::path(name).lexically_normal();
  require(!name.empty() && rel.is_relative() && !rel.empty() && *rel.begin() != "..",
          "output run: '" + name + "' is not a file name inside the run");
  const fs::path p = fs::path(staging_) / rel;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw std::runtime_error(p.parent_path().string() + ": " + ec.message());
  return p.string();
}

void OutputRun::write(const std::string& name, const std::string& bytes) const {
  if (!write_file_atomic(path(name), bytes))
    throw std::runtime_error("cannot write " + name + " into the run for " + target_);
}

void OutputRun::set_scenario(const std::string& scenario_path) {
  scenario_path_ = scenario_path;
  scenario_sha256_ = sha256_file(scenario_path);
}

std::vector<ManifestEntry> OutputRun::commit() {
  require(open_ && !committed_, "output run: already committed or aborted");
  const fs::path root(staging_);
  std::vector<ManifestEntry> files;
  std::vector<fs::path> temporaries;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    const std::string leaf = it->path().filename().string();
    if (!leaf.empty() && leaf[0] == '.') {  // a writer's temporary: not part of the run
      temporaries.push_back(it->path());
      if (it->is_directory()) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file()) continue;
    const std::string rel = fs::relative(it->path(), root).generic_string();
    if (rel == "manifest.json") continue;
    files.push_back({rel, static_cast<long long>(it->file_size()), sha256_file(it->path().string())});
  }
  for (const auto& p : temporaries) {
    std::error_code ec;
    fs::remove_all(p, ec);
  }
  std::sort(files.begin(), files.end(), [](const ManifestEntry& a, const ManifestEntry& b) { return a.name < b.name; });
  JsonWriter j;
  j.begin_object().field("format", "freeswing-run-manifest/1").field("tool", tool_).field("version", freeswing_version());
  j.key("scenario");
  if (scenario_path_.empty()) j.null();
  else j.begin_object().field("path", scenario_path_).field("sha256", scenario_sha256_).end_object();
  j.key("files").begin_array();
  for (const auto& f : files) j.begin_object().field("name", f.name).field("size", f.size).field("sha256", f.sha256).end_object();
  j.end_array().end_object();
  write(std::string("manifest.json"), j.str() + "\n");
  test_kill_point("manifest");

  const fs::path t(target_);
  std::error_code ec;
  if (!amend_ && fs::exists(t / "manifest.json", ec)) {
    // Files added to the previous run while this one ran: refused, not deleted with it.
    bool ok = true;
    const std::vector<std::string> extra = unlisted_files(t, ok);
    if (!extra.empty())
      throw std::runtime_error("files were added to " + target_ + " during the run (" + some(extra) +
                               "): the new run is not swapped in, so that they are not deleted");
  }
  if (!fs::exists(fs::symlink_status(t, ec))) {
    fs::rename(staging_, t, ec);
    if (ec) throw std::runtime_error("cannot move the run into place at " + target_ + ": " + ec.message());
  } else if (!std::getenv("FREESWING_TEST_NO_EXCHANGE") &&
             renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
    test_kill_point("exchange");
    fs::remove_all(staging_, ec);  // now the previous run
  } else {
    // No atomic exchange on this file system: move the previous run aside, then the new one in;
    // a kill between the two renames is repaired by the next OutputRun on this target.
    const fs::path old = t.parent_path().empty() ? fs::path(".") : t.parent_path();
    const fs::path aside = old / ("." + t.filename().string() + ".old-" + std::to_string(getpid()) + "-" +
                                  std::to_string(g_counter++));
    fs::rename(t, aside, ec);
    if (ec) throw std::runtime_error("cannot move the previous run at " + target_ + " aside: " + ec.message());
    test_kill_point("aside");
    fs::rename(staging_, t, ec);
    if (ec) {
      std::error_code ec2;
      fs::rename(aside, t, ec2);
      throw std::runtime_error("cannot move the run into place at " + target_ + ": " + ec.message());
    }
    test_kill_point("moved");
    fs::remove_all(aside, ec);
  }
  test_kill_point("cleaned");
  committed_ = true;
  open_ = false;
  return files;
}

}  // namespace freeswing
