#pragma once
// Shared by the libFuzzer targets: the one accepted failure mode is graspcue::BadInput (a bad file
// is exit 2, never a crash). Any other exception is reported and aborts, so libFuzzer records the
// input as a crash, exactly like a signal or an AddressSanitizer report.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "core/errors.h"

namespace graspcue::fuzz {

template <class F>
void only_bad_input(F&& body) {
  try {
    body();
  } catch (const BadInput& e) {
    // The contract's one line: a message that is empty would not name the file or key.
    if (std::string(e.what()).empty()) {
      std::fprintf(stderr, "BadInput with an empty message\n");
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "not a BadInput: %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "not a BadInput: unknown exception\n");
    std::abort();
  }
}

// Fails the run (as a crash) when a property that must hold for every accepted input does not.
inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "property violated: %s\n", what);
    std::abort();
  }
}

// The parsers under test read files by path: the input goes into one private temporary file per
// process, rewritten for every run (suffix chosen by the caller, e.g. ".obj").
class InputFile {
 public:
  explicit InputFile(const std::string& suffix = "") {
    const char* dir = std::getenv("TMPDIR");
    std::string tmpl = std::string(dir && *dir ? dir : "/tmp") + "/graspcue_fuzz_XXXXXX" + suffix;
    fd_ = ::mkstemps(tmpl.data(), static_cast<int>(suffix.size()));
    if (fd_ < 0) {
      std::perror("mkstemps");
      std::abort();
    }
    path_ = tmpl;
  }
  ~InputFile() {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  const std::string& write(const uint8_t* data, size_t size) {
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, data, size, 0) != static_cast<ssize_t>(size)) {
      std::perror("writing the fuzz input");
      std::abort();
    }
    return path_;
  }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace graspcue::fuzz
