#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace assistopt::core {

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  std::string tmp = path + ".tmp.XXXXXX";
  const int fd = mkstemp(tmp.data());
  if (fd < 0) throw std::runtime_error("cannot create temporary file for '" + path + "': " + std::strerror(errno));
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

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read '" + path + "'");
  return os.str();
}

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
  return ReadFile(path);
}

}  // namespace assistopt::core
