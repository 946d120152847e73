#pragma once
// The final files of a run: trials.csv, results.json, report.html (+ plots/), manifest.json.
// trials.csv and results.json are pure functions of (configuration, records); the manifest holds
// what varies between machines (timestamps, paths, host), the program version and every hash.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/lib/experiment_config.h"
#include "app/lib/records.h"

namespace graspcue::app {

// results.json (CONTRACT.md). `symmetry` maps object names to their symmetry periods.
nlohmann::json make_results(const ExperimentConfig& config,
                            const std::vector<TrialRecord>& records);

std::string trials_csv(const std::vector<TrialRecord>& records);

// Writes trials.csv, results.json, the report and manifest.json (last) into `dir`. `models` are
// the learners' JSON per fold (for the report's Fig. 5 / Fig. 6 plots).
void write_final_outputs(const std::filesystem::path& dir, const ExperimentConfig& config,
                         const std::string& config_toml, const std::vector<TrialRecord>& records,
                         const std::map<int, nlohmann::json>& models);

}  // namespace graspcue::app
