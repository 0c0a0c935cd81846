#include "core/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "freeswing/core/caps.hpp"
#include "freeswing/core/error.hpp"

namespace freeswing::detail {

namespace {

// What a path that is not a regular file is, for the message.
const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

// Kernel pseudo file systems: their "regular files" have no real size and a read can block for
// ever (/proc/kmsg) or never end. Magic numbers of <linux/magic.h>.
const char* pseudo_fs(long type) {
  switch (static_cast<unsigned long>(type)) {
    case 0x9fa0: return "procfs";
    case 0x62656572: return "sysfs";
    case 0x64626720: return "debugfs";
    case 0x74726163: return "tracefs";
    case 0x73636673: return "securityfs";
    case 0x27e0eb: return "cgroupfs";
    case 0x63677270: return "cgroup2fs";
    case 0x62656570: return "configfs";
    case 0xde5e81e4: return "efivarfs";
    case 0xcafe4a11: return "bpffs";
    case 0x1cd1: return "devpts";
    default: return nullptr;
  }
}

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

bool read_regular_file(const std::string& path, double max_bytes, std::string& bytes, std::string& why,
                       bool& missing) {
  missing = false;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    missing = errno == ENOENT || errno == ENOTDIR;
    why = missing ? "does not exist" : std::string("cannot be read (") + std::strerror(errno) + ")";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    why = std::string("is ") + kind_of(st.st_mode) + ", not a regular file";
    return false;
  }
  struct statfs sf {};
  if (::statfs(path.c_str(), &sf) == 0)
    if (const char* k = pseudo_fs(static_cast<long>(sf.f_type))) {
      why = std::string("is on ") + k + " (a kernel interface, not a regular file)";
      return false;
    }
  auto too_big = [&](double n) {
    why = "is " + std::to_string(static_cast<long long>(n)) + " bytes, above the cap of " +
          std::to_string(static_cast<long long>(max_bytes)) + " bytes";
    return false;
  };
  if (static_cast<double>(st.st_size) > max_bytes) return too_big(static_cast<double>(st.st_size));
  // Non-blocking open: a FIFO swapped in after the stat() cannot block the open; the fstat()
  // checks that what was opened is still a regular file.
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (f.fd < 0) {
    why = std::string("cannot be opened (") + std::strerror(errno) + ")";
    return false;
  }
  struct stat fst {};
  if (::fstat(f.fd, &fst) != 0 || !S_ISREG(fst.st_mode)) {
    why = std::string("is ") + kind_of(fst.st_mode) + ", not a regular file";
    return false;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(caps::kReadSeconds);
  bytes.clear();
  bytes.reserve(static_cast<size_t>(fst.st_size));
  std::string chunk(1 << 20, '\0');
  for (;;) {
    const ssize_t k = ::read(f.fd, chunk.data(), chunk.size());
    if (k == 0) break;
    if (k < 0) {
      if (errno == EINTR) continue;
      why = std::string("cannot be read (") + std::strerror(errno) + ")";
      return false;
    }
    bytes.append(chunk.data(), static_cast<size_t>(k));
    if (static_cast<double>(bytes.size()) > max_bytes) return too_big(static_cast<double>(bytes.size()));
    if (std::chrono::steady_clock::now() > deadline) {
      why = "took over " + std::to_string(static_cast<int>(caps::kReadSeconds)) +
            " s to read (the read deadline): a slow or hung file system?";
      return false;
    }
  }
  return true;
}

std::string read_input_file(const std::string& path, const std::string& what, double max_bytes) {
  std::string bytes, why;
  bool missing = false;
  if (read_regular_file(path, max_bytes, bytes, why, missing)) return bytes;
  if (missing) throw InputError(path + ": cannot open " + what + " file (no such file)");
  throw InputError(path + ": " + what + " file " + why);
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
