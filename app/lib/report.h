#pragma once
// report.html and its plots (SVG, drawn by gnuplot, which the program drives: it writes the data
// and the script, runs gnuplot, and renames the finished plots into place). When gnuplot is not
// installed the report is written without plots and says so.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/lib/experiment_config.h"
#include "app/lib/records.h"

namespace graspcue::app {

// Writes report.html and plots/*; returns the written files relative to `dir` (for the manifest).
std::vector<std::string> write_report(const std::filesystem::path& dir,
                                      const ExperimentConfig& config,
                                      const std::vector<TrialRecord>& records,
                                      const std::map<int, nlohmann::json>& models,
                                      const nlohmann::json& results);

}  // namespace graspcue::app
