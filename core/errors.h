#pragma once
// Exit-code conventions of the contract, in one place, and the two exception types that carry them
// from deep inside a module up to main(). Expected outcomes (an unstable grasp, an infeasible mu0)
// are results, never exceptions.
#include <stdexcept>
#include <string>

namespace graspcue {

enum class ExitCode : int {
  kOk = 0,        // success
  kFailed = 1,    // the work ran but failed (I/O error, full disk, ...)
  kBadInput = 2,  // bad flag, config key or value, unreadable or malformed file
};

// Bad input or usage: the message is one line naming the file, key or flag and what is wrong.
class BadInput : public std::runtime_error {
 public:
  explicit BadInput(const std::string& what) : std::runtime_error(what) {}
};

// The work ran but could not complete (an output could not be written, a child process died).
class RunFailure : public std::runtime_error {
 public:
  explicit RunFailure(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace graspcue
