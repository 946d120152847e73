#pragma once
// Loading, validating and printing the experiment configuration (TOML through toml++).
// Order: defaults, then the file, then each --set KEY=VALUE (VALUE is a TOML value).
// Every problem is a BadInput with one line naming the file/key and what is wrong.
#include <string>
#include <vector>

#include "app/lib/experiment_config.h"

namespace graspcue::app {

struct ConfigSource {
  std::string file;               // empty: built-in defaults only
  std::string text;               // file contents (or the embedded default experiment)
  std::string origin;             // what error messages call it (the path, or "<built-in default>")
  std::vector<std::string> sets;  // KEY=VALUE overrides, in order
};

// Resolves a configuration. Throws BadInput on any problem.
ExperimentConfig resolve_config(const ConfigSource& source);

// Reads CONFIG (if given) and the --set list into a ConfigSource; without CONFIG, uses `fallback`
// (the built-in default experiment's TOML).
ConfigSource make_config_source(const std::string& config_path,
                                const std::vector<std::string>& sets,
                                const std::string& fallback_text, const std::string& fallback_name);

// The fully resolved configuration as TOML (what `config show` prints and runs save as
// config.toml).
std::string config_to_toml(ExperimentConfig config);

// All keys with type, default, range and doc (for docs/configuration.md and --help).
std::string config_reference_markdown();

// Levenshtein distance (for "did you mean").
size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace graspcue::app
