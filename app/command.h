#pragma once
// Subcommand registry. Each subcommand lives in its own app/cmd_<name>.cpp and registers a
// function that adds it to the root CLI11 app. Files are compiled straight into the executable (not
// a static library), so the static registrars are never dropped by the linker.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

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

}  // namespace graspcue::app

#define GRASPCUE_CONCAT_INNER(a, b) a##b
#define GRASPCUE_CONCAT(a, b) GRASPCUE_CONCAT_INNER(a, b)
#define GRASPCUE_REGISTER_COMMAND(factory)                                             \
  static const ::graspcue::app::CommandRegistration GRASPCUE_CONCAT(graspcue_cmd_reg_, \
                                                                    __LINE__)(factory)
