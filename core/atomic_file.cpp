#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/errors.h"

namespace graspcue {
namespace fs = std::filesystem;

namespace {
std::string errno_text(int err) { return std::strerror(err); }

fs::path parent_or_dot(const fs::path& p) {
  fs::path parent = p.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}
}  // namespace

void fsync_dir(const fs::path& dir) {
  int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // best effort: some filesystems do not allow opening folders
  ::fsync(fd);
  ::close(fd);
}

void write_file_atomic(const fs::path& path, std::string_view bytes) {
  const fs::path dir = parent_or_dot(path);
  std::string tmpl = (dir / ("." + path.filename().string() + ".tmp.XXXXXX")).string();
  int fd = ::mkstemp(tmpl.data());
  if (fd < 0) {
    throw RunFailure("cannot write " + path.string() + ": " + errno_text(errno));
  }
  auto fail = [&](int err) {
    ::close(fd);
    ::unlink(tmpl.c_str());
    throw RunFailure("cannot write " + path.string() + ": " + errno_text(err));
  };
  const char* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(errno);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  if (::fchmod(fd, 0644) != 0) fail(errno);
  if (::fsync(fd) != 0) fail(errno);
  if (::close(fd) != 0) {
    int err = errno;
    ::unlink(tmpl.c_str());
    throw RunFailure("cannot write " + path.string() + ": " + errno_text(err));
  }
  if (::rename(tmpl.c_str(), path.c_str()) != 0) {
    int err = errno;
    ::unlink(tmpl.c_str());
    throw RunFailure("cannot write " + path.string() + ": " + errno_text(err));
  }
  fsync_dir(dir);
}

void check_output_path(const fs::path& path, std::string_view flag) {
  const std::string f(flag);
  if (path.empty()) throw BadInput(f + ": empty output path");
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw BadInput(f + ": " + path.string() + " is a folder");
  const fs::path dir = parent_or_dot(path);
  if (!fs::is_directory(dir, ec)) {
    throw BadInput(f + ": folder " + dir.string() + " of " + path.string() + " does not exist");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw BadInput(f + ": folder " + dir.string() + " is not writable");
  }
}

void make_dirs(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw RunFailure("cannot create folder " + dir.string() + ": " +
                     (ec ? ec.message() : std::string("not a folder")));
  }
}

std::string read_file(const fs::path& path, std::string_view flag) {
  const std::string f(flag);
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw BadInput(f + ": " + path.string() + " is a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw BadInput(f + ": cannot read " + path.string() + ": " + errno_text(errno));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw BadInput(f + ": cannot read " + path.string());
  return ss.str();
}

}  // namespace graspcue
