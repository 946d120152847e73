// `graspcue config show [CONFIG] [--set KEY=VALUE]...`: the fully resolved configuration as TOML.
// `graspcue config keys`: every key with type, default, range and meaning (Markdown table).
#include <iostream>
#include <memory>

#include "app/command.h"
#include "app/default_experiment.h"
#include "app/lib/config.h"

namespace graspcue::app {
namespace {

struct ConfigArgs {
  std::string config;
  std::vector<std::string> sets;
};

void add_config(CLI::App& root) {
  auto* cfg = root.add_subcommand("config", "Show the resolved configuration or the list of keys");
  cfg->require_subcommand(1);
  auto args = std::make_shared<ConfigArgs>();
  auto* show = cfg->add_subcommand(
      "show",
      "Print the fully resolved configuration (defaults, then CONFIG, then --set) as TOML; "
      "without CONFIG, the built-in default experiment");
  show->add_option("CONFIG", args->config, "experiment configuration (TOML)");
  show->add_option("--set", args->sets, "override KEY=VALUE (VALUE is a TOML value); repeatable")
      ->take_all();
  show->callback([args] {
    const ConfigSource src = make_config_source(args->config, args->sets, kDefaultExperimentToml,
                                                kDefaultExperimentName);
    std::cout << config_to_toml(resolve_config(src));
  });
  auto* keys = cfg->add_subcommand("keys", "List every configuration key (Markdown table)");
  keys->callback([] { std::cout << config_reference_markdown(); });
}

}  // namespace
GRASPCUE_REGISTER_COMMAND(add_config);
}  // namespace graspcue::app
