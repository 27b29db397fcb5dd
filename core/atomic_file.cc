#include "core/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace assistopt::core {

namespace {

std::string HostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0 || name[0] == '\0') return "host";
  std::string host(name);
  for (char& c : host) {
    if (c == '.' || c == '/') c = '_';  // the fields of the temporary name are split at '.'
  }
  return host;
}

// Removes `<target>.tmp.<this host>.<pid>.*` files whose process is gone (issue 15 D14:
// kill -9 between mkstemp and rename left them for ever). Best effort: a failure to list
// or remove never stops the write.
void RemoveStaleTemporaries(const std::filesystem::path& target, const std::string& host) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + ".tmp." + host + ".";
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = name.substr(prefix.size());  // "<pid>.XXXXXX"
    const size_t dot = rest.find('.');
    if (dot == std::string::npos || dot == 0 || dot > 10) continue;
    if (rest.find_first_not_of("0123456789") != dot) continue;
    const long pid = std::stol(rest.substr(0, dot));
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH)
      continue;  // alive, or not ours to judge
    std::error_code remove_ec;
    fs::remove(it->path(), remove_ec);
  }
}

}  // namespace

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  static const std::string host = HostName();
  RemoveStaleTemporaries(target, host);
  std::string tmp = path + ".tmp." + host + "." + std::to_string(::getpid()) + ".XXXXXX";
  const int fd = mkstemp(tmp.data());
  if (fd < 0)
    throw std::runtime_error("cannot create temporary file for '" + path +
                             "': " + std::strerror(errno));
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error("cannot write '" + path + "': " + why);
    }
    written += static_cast<size_t>(n);
  }
  // The data must reach the disk before the rename makes it visible.
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot flush '" + path + "': " + std::strerror(errno));
  }
  ::chmod(tmp.c_str(), 0644);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot rename temporary file onto '" + path + "': " + why);
  }
}

namespace {

std::string ReadWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read '" + path + "'");
  return os.str();
}

}  // namespace

std::string ReadFile(const std::string& path) { return ReadRegularFile(path, kMaxReadFileBytes); }

std::string ReadRegularFile(const std::string& path, unsigned long long max_bytes) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) throw std::runtime_error("cannot open '" + path + "'");
  if (!std::filesystem::is_regular_file(st))
    throw std::runtime_error("'" + path + "' is not a regular file" +
                             (std::filesystem::is_directory(st) ? " (a folder)" : ""));
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error("cannot read the size of '" + path + "'");
  if (size > max_bytes)
    throw std::runtime_error("'" + path + "' has " + std::to_string(size) + " bytes, more than " +
                             std::to_string(max_bytes));
  return ReadWhole(path);
}

}  // namespace assistopt::core
