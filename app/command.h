#pragma once
// Subcommand registry. Each subcommand lives in its own app/cmd_<name>.cpp and registers a
// function that adds it to the root CLI11 app. Files are compiled straight into the executable (not
// a static library), so the static registrars are never dropped by the linker.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/lib/config.h"

namespace graspcue::app {

using CommandFactory = void (*)(CLI::App& root);

struct CommandRegistration {
  explicit CommandRegistration(CommandFactory factory);
};

// All registered factories, in registration order sorted by the order of first registration.
void add_registered_commands(CLI::App& root);

// Prints a result on stdout: one JSON object on one line when `json`, else readable
// "key: value" lines (nested values as compact JSON).
void emit_result(const nlohmann::json& result, bool json);

// The options the run commands (`experiment`, `dataset`) share: CONFIG, --set, --out, --resume,
// --jobs and --json.
struct RunArgs {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  bool resume = false;
  int jobs = 0;  // 0: the number of cores
  bool json = false;
};

// What the commands say differently: the help of --out, --resume and --jobs.
struct RunOptionHelp {
  std::string out;
  std::string resume;
  std::string jobs;
};

// Adds the shared options to `sub`, bound to `*a`; returns --out and --jobs so that a command can
// add its own checks (required, a range).
struct RunOptionHandles {
  CLI::Option* out = nullptr;
  CLI::Option* jobs = nullptr;
};
RunOptionHandles add_run_options(CLI::App* sub, RunArgs* a, const RunOptionHelp& help);

// The configuration CONFIG and --set describe (the built-in default experiment without CONFIG).
struct RunConfig {
  ConfigSource source;
  ExperimentConfig config;
};
RunConfig resolve_run_config(const RunArgs& a);

}  // namespace graspcue::app

#define GRASPCUE_CONCAT_INNER(a, b) a##b
#define GRASPCUE_CONCAT(a, b) GRASPCUE_CONCAT_INNER(a, b)
#define GRASPCUE_REGISTER_COMMAND(factory)                                             \
  static const ::graspcue::app::CommandRegistration GRASPCUE_CONCAT(graspcue_cmd_reg_, \
                                                                    __LINE__)(factory)
