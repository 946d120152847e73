#pragma once
// Runs the graspcue binary from a test: exit code, stdout, stderr. Header-only, POSIX.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace graspcue::testing {

struct ProcessResult {
  int code = -1;    // exit code, or 128 + signal
  std::string out;  // stdout
  std::string err;  // stderr
};

// A fresh temporary folder (mkdtemp, named `prefix`XXXXXX), removed with everything in it at the
// end of its scope.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& prefix = "graspcue_test_") {
    std::string tmpl = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Starts `program` with `args` (no shell), stdout/stderr into files; returns the pid.
inline pid_t spawn_program(const std::string& program, const std::vector<std::string>& args,
                           const std::filesystem::path& out, const std::filesystem::path& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fo, 1);
    ::dup2(fe, 2);
    std::vector<char*> argv;
    std::string bin = program;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// Starts the graspcue binary with `args`.
inline pid_t spawn_binary(const std::vector<std::string>& args, const std::filesystem::path& out,
                          const std::filesystem::path& err) {
  return spawn_program(GRASPCUE_BINARY, args, out, err);
}

inline int wait_code(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The result of a finished process whose stdout and stderr went to `out` and `err` (both removed).
inline ProcessResult collect(int code, const std::filesystem::path& out,
                             const std::filesystem::path& err) {
  ProcessResult r;
  r.code = code;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

// Runs `program` with `args` to completion.
inline ProcessResult run_program(const std::string& program, const std::vector<std::string>& args) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(::rand());
  const auto out = dir / ("graspcue_out_" + tag), err = dir / ("graspcue_err_" + tag);
  return collect(wait_code(spawn_program(program, args, out, err)), out, err);
}

inline ProcessResult run_binary(const std::vector<std::string>& args) {
  return run_program(GRASPCUE_BINARY, args);
}

// Runs `GRASPCUE_BINARY ARGS` through /bin/sh, ARGS being shell text (quoted paths, `< file`),
// with stdout and stderr captured separately.
inline ProcessResult run_shell(const std::string& args) {
  static std::atomic<int> counter{0};
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const auto out = dir / ("graspcue_sh_out_" + tag), err = dir / ("graspcue_sh_err_" + tag);
  const std::string cmd = std::string("'") + GRASPCUE_BINARY + "' " + args + " >'" + out.string() +
                          "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  return collect(WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out, err);
}

inline int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

}  // namespace graspcue::testing
