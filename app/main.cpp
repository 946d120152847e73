// graspcue: one binary, subcommands registered by app/cmd_*.cpp. main() owns the exit-code
// conventions: BadInput -> 2, RunFailure -> 1, anything unexpected -> 1, never a crash.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <new>

#include "app/command.h"
#include "app/version.h"
#include "core/errors.h"
#include "core/log.h"

namespace {
int fail(graspcue::ExitCode code, const std::string& message) {
  // One line: newlines inside a message would break "one line on stderr".
  std::string line = message;
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  std::fprintf(stderr, "graspcue: error: %s\n", line.c_str());
  return static_cast<int>(code);
}
}  // namespace

static int run(int argc, char** argv) {
  using graspcue::ExitCode;
  CLI::App root{
      "graspcue: learning visual features that recommend grasp configurations "
      "(after Piater 2000)"};
  root.set_version_flag("--version", std::string("graspcue ") + graspcue::app::kVersion);
  root.require_subcommand(1);
  root.fallthrough();
  int verbosity = 0;
  bool quiet = false;
  root.add_flag("-v,--verbose", verbosity, "more log output on stderr (-v info, -vv debug)");
  root.add_flag("-q,--quiet", quiet, "only errors on stderr");
  root.parse_complete_callback([&] {
    if (quiet) {
      graspcue::set_log_level(graspcue::LogLevel::kError);
    } else if (verbosity >= 2) {
      graspcue::set_log_level(graspcue::LogLevel::kDebug);
    } else if (verbosity == 1) {
      graspcue::set_log_level(graspcue::LogLevel::kInfo);
    }
  });
  graspcue::app::add_registered_commands(root);
  // CLI11 reports an unknown first word as "A subcommand is required"; name the word instead.
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help" || arg == "--version" || arg == "-q" || arg == "--quiet" ||
        arg == "--verbose" ||
        (arg.size() >= 2 && arg[0] == '-' && arg.find_first_not_of('v', 1) == std::string::npos)) {
      continue;
    }
    if (arg[0] == '-')
      return fail(ExitCode::kBadInput, "unknown option '" + arg + "' (see graspcue --help)");
    if (root.get_subcommands([&](CLI::App* s) { return s->get_name() == arg; }).empty()) {
      std::string names;
      for (CLI::App* s : root.get_subcommands({}))
        names += (names.empty() ? "" : ", ") + s->get_name();
      return fail(ExitCode::kBadInput, "unknown command '" + arg + "' (commands: " + names + ")");
    }
    break;
  }
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(ExitCode::kBadInput, e.what());
  } catch (const graspcue::BadInput& e) {
    return fail(ExitCode::kBadInput, e.what());
  } catch (const graspcue::RunFailure& e) {
    return fail(ExitCode::kFailed, e.what());
  } catch (const std::bad_alloc&) {
    return fail(ExitCode::kFailed, "out of memory");
  } catch (const std::exception& e) {
    return fail(ExitCode::kFailed, std::string("internal error: ") + e.what());
  }
  return 0;
}

int main(int argc, char** argv) {
  // Anything thrown while the CLI is being set up is still one line and exit code 1.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    return fail(graspcue::ExitCode::kFailed, std::string("internal error: ") + e.what());
  } catch (...) {
    return fail(graspcue::ExitCode::kFailed, "internal error");
  }
}
