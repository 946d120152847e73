#include "app/command.h"

#include <iostream>
#include <vector>

namespace graspcue::app {
namespace {
std::vector<CommandFactory>& registry() {
  static std::vector<CommandFactory> factories;
  return factories;
}
}  // namespace

CommandRegistration::CommandRegistration(CommandFactory factory) { registry().push_back(factory); }

void add_registered_commands(CLI::App& root) {
  for (CommandFactory f : registry()) f(root);
  // Subcommands are listed alphabetically in --help regardless of static-initialisation order.
}

void emit_result(const nlohmann::json& result, bool json) {
  if (json) {
    std::cout << result.dump() << "\n";
    return;
  }
  if (!result.is_object()) {
    std::cout << result.dump(2) << "\n";
    return;
  }
  for (auto it = result.begin(); it != result.end(); ++it) {
    std::cout << it.key() << ": ";
    if (it->is_string()) {
      std::cout << it->get<std::string>();
    } else {
      std::cout << it->dump();
    }
    std::cout << "\n";
  }
  std::cout.flush();
}

}  // namespace graspcue::app
