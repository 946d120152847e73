#include "app/command.h"

#include <iostream>
#include <vector>

#include "app/default_experiment.h"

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

RunOptionHandles add_run_options(CLI::App* sub, RunArgs* a, const RunOptionHelp& help) {
  sub->add_option("CONFIG", a->config, "experiment configuration (TOML)");
  sub->add_option("--set", a->sets, "override KEY=VALUE (VALUE is a TOML value); repeatable")
      ->take_all();
  RunOptionHandles h;
  h.out = sub->add_option("--out", a->out, help.out);
  sub->add_flag("--resume", a->resume, help.resume);
  h.jobs = sub->add_option("--jobs", a->jobs, help.jobs);
  sub->add_flag("--json", a->json, "print one JSON object on stdout");
  return h;
}

RunConfig resolve_run_config(const RunArgs& a) {
  RunConfig r;
  r.source = make_config_source(a.config, a.sets, kDefaultExperimentToml, kDefaultExperimentName);
  r.config = resolve_config(r.source);
  return r;
}

}  // namespace graspcue::app
