// libFuzzer target: the experiment configuration (TOML through toml++) with --set overrides.
// Input: TOML text, optionally followed by a line "%%" and one KEY=VALUE override per line.
// Accepted failure: BadInput. Property of every accepted configuration: its printed form
// (config_to_toml, what runs save as config.toml) resolves again to the very same text.
#include <string>
#include <vector>

#include "app/lib/config.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace graspcue;
  const std::string input(reinterpret_cast<const char*>(data), size);
  app::ConfigSource src;
  src.file = "fuzz.toml";
  src.origin = "fuzz.toml";
  const size_t sep = input.find("\n%%\n");
  src.text = input.substr(0, sep);
  if (sep != std::string::npos) {
    size_t pos = sep + 4;
    while (pos <= input.size()) {
      size_t end = input.find('\n', pos);
      if (end == std::string::npos) end = input.size();
      src.sets.push_back(input.substr(pos, end - pos));
      pos = end + 1;
    }
  }
  fuzz::only_bad_input([&] {
    const app::ExperimentConfig config = app::resolve_config(src);
    const std::string printed = app::config_to_toml(config);
    app::ConfigSource again;
    again.file = "printed.toml";
    again.origin = "printed.toml";
    again.text = printed;
    std::string reprinted;
    try {
      reprinted = app::config_to_toml(app::resolve_config(again));
    } catch (const BadInput& e) {
      std::fprintf(stderr, "the printed configuration does not resolve: %s\n", e.what());
      std::abort();
    }
    fuzz::require(reprinted == printed, "config_to_toml(resolve(config_to_toml(c))) changed");
  });
  return 0;
}
