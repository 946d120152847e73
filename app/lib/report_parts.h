#pragma once
// The pieces of write_report (report.h) shared by its files, not for other callers:
// report_plots.cpp writes the plots' data and gnuplot script and drives gnuplot, report_example.cpp
// draws the example images, report.cpp writes report.html.
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/lib/experiment_config.h"
#include "app/lib/records.h"

namespace graspcue::app::report_parts {

// Fixed-point text of x with d decimals.
std::string fmt(double x, int d = 4);

// A figure of the report: its file in plots/ and the text beside it.
struct Plot {
  std::string file;  // svg (or png) name
  std::string title;
  std::string caption;
};

// Whether a trial is one the report evaluates the vision controller on: the training stream of an
// online experiment, the test trials otherwise.
bool is_evaluated(const ExperimentConfig& config, const TrialRecord& r);

// The plots being written: their data files (listed in `written`), the gnuplot script and the
// figures it draws.
struct PlotScript {
  std::filesystem::path plots;  // DIR/plots
  std::vector<std::string>* written = nullptr;
  std::ostringstream gp;
  std::vector<Plot> figures;

  // Writes plots/NAME atomically and lists it.
  void data_file(const std::string& name, const std::string& text);
};

// Starts the gnuplot script (terminal and defaults).
void begin_plots(PlotScript& s);
// Fig. 5 and Fig. 6: the best features of fold 0's models.
void plot_features(PlotScript& s, const ExperimentConfig& config,
                   const std::map<int, nlohmann::json>& models);
// Fig. 8 (this run's point): test error per object.
void plot_errors(PlotScript& s, const ExperimentConfig& config,
                 const std::vector<TrialRecord>& records);
// Fig. 9: mu0 and probes per object and controller (boxes of quantiles grouped by object, one
// colour per controller) and their histograms per controller pooled over the objects; rows with
// a sim_warning are left out, as in controller_stats (records.h).
void plot_controllers(PlotScript& s, const ExperimentConfig& config,
                      const std::vector<TrialRecord>& records);
// Learning curve: running correct rate over each fold's training stream.
void plot_learning_curve(PlotScript& s, const std::vector<TrialRecord>& records);
// Writes the script, runs gnuplot and moves every complete plot into place (listed in `written`).
// Returns false when gnuplot failed or is not installed; throws RunFailure when a plot cannot be
// written.
bool render_plots(PlotScript& s);

// Example images with the selected feature drawn on them, one per object that has one, written
// to `plots` (listed in `written`).
std::vector<Plot> write_examples(const std::filesystem::path& plots, const ExperimentConfig& config,
                                 const std::vector<TrialRecord>& records,
                                 const std::map<int, nlohmann::json>& models,
                                 std::vector<std::string>& written);

}  // namespace graspcue::app::report_parts
