#include "app/lib/report.h"

// write_report: the plots (report_plots.cpp), the example images (report_example.cpp) and
// report.html, which this file writes.

#include <sstream>

#include "app/lib/report_parts.h"
#include "core/atomic_file.h"

namespace graspcue::app {
namespace fs = std::filesystem;
using namespace report_parts;

namespace {

std::string html_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&#39;";  // attributes are single-quoted
        break;
      default:
        o += c;
    }
  }
  return o;
}

std::string json_cell(const nlohmann::json& v) {
  if (v.is_null()) return "&ndash;";
  if (v.is_number_float()) return fmt(v.get<double>(), 3);
  return html_escape(v.dump());
}

void figure_html(std::ostringstream& h, const Plot& p) {
  h << "<figure><img src='plots/" << p.file << "' alt='" << html_escape(p.title)
    << "'><figcaption><b>" << html_escape(p.title) << ".</b> " << html_escape(p.caption)
    << "</figcaption></figure>\n";
}

// report.html: the configuration, the prediction and controller tables, the figures (when gnuplot
// drew them) and the example images.
std::string report_html(const ExperimentConfig& config, const nlohmann::json& results,
                        const std::vector<Plot>& figures, const std::vector<Plot>& examples,
                        bool have_plots) {
  const double t_e = config.learning.error_threshold_deg;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>graspcue: "
    << html_escape(config.name)
    << "</title>\n<style>body{font-family:sans-serif;max-width:1100px;"
       "margin:2em auto;color:#222}table{border-collapse:collapse;margin:1em 0}td,th{border:1px "
       "solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}figure{margin:2em 0}"
       "figcaption{color:#555;max-width:640px}</style></head><body>\n"
    << "<h1>graspcue experiment &ldquo;" << html_escape(config.name) << "&rdquo;</h1>\n"
    << "<p>kind <b>" << html_escape(to_string(config.kind)) << "</b>, seed " << config.seed
    << ", objects " << html_escape(nlohmann::json(config.scene.objects).dump()) << ", "
    << config.scene.trials_per_object << " trials per object and fold, t_e = " << fmt(t_e, 1)
    << " deg, training noise " << fmt(config.training.training_signal_noise_deg, 1)
    << " deg, outliers " << fmt(config.training.outlier_fraction, 2) << ".</p>\n";
  const auto& s = results["summary"];
  h << "<h2>Prediction (vision)</h2>\n<table><tr><th>object</th><th>trials</th><th>median "
       "error vs oracle (deg)</th><th>correct rate</th><th>mean "
       "|error|</th><th>recommended</th></tr>\n";
  for (auto it = s["per_object"].begin(); it != s["per_object"].end(); ++it) {
    if (it->is_null()) {
      h << "<tr><td>" << html_escape(it.key())
        << "</td><td colspan='5' style='text-align:left'>every orientation is optimal: nothing "
           "to predict, left out of the pooled row</td></tr>\n";
      continue;
    }
    h << "<tr><td>" << html_escape(it.key()) << "</td><td>" << json_cell((*it)["trials"])
      << "</td><td>" << json_cell((*it)["median_error_deg"]) << "</td><td>"
      << json_cell((*it)["correct_rate"]) << "</td><td>" << json_cell((*it)["mean_abs_error_deg"])
      << "</td><td>" << json_cell((*it)["recommended_rate"]) << "</td></tr>\n";
  }
  h << "<tr><th>pooled: " << html_escape(s["pooled_objects"].dump()) << "</th><td>"
    << json_cell(s["test_trials"]) << "</td><td>" << json_cell(s["test_median_error_deg"])
    << "</td><td>" << json_cell(s["test_correct_rate"]) << "</td><td></td><td>"
    << json_cell(s["test_recommended_rate"]) << "</td></tr></table>\n";
  h << "<h2>Controllers (Fig. 9)</h2>\n<table><tr><th>controller</th><th>object</th><th>trials</th>"
       "<th>mu0 median</th><th>mu0 p90</th><th>probes median</th><th>single probe</th><th>&gt;20 "
       "probes</th><th>stable</th></tr>\n";
  for (auto it = results["controllers"].begin(); it != results["controllers"].end(); ++it) {
    for (auto ob = (*it)["per_object"].begin(); ob != (*it)["per_object"].end(); ++ob) {
      h << "<tr><td>" << html_escape(it.key()) << "</td><td>" << html_escape(ob.key()) << "</td>";
      for (const char* k : {"trials", "mu0_median", "mu0_p90", "probes_median",
                            "single_probe_fraction", "over20_fraction", "stable_fraction"}) {
        h << "<td>" << json_cell((*ob)[k]) << "</td>";
      }
      h << "</tr>\n";
    }
  }
  h << "</table>\n";
  if (results.contains("scene_grasps")) {
    // docs/physics.md, "Grasping in clutter".
    h << "<h2>Scenes with several objects</h2>\n<p>" << config.scene.objects_per_scene
      << " objects per scene, grasped one after another ("
      << html_escape(enum_name(grasp_order_names(), config.scene.grasp_order))
      << "); grasp k of a scene meets N - k objects on the table. Each row pools the objects its "
         "grasps met (named); the tables above give them per object.</p>\n<table><tr><th>grasp"
         "</th><th>objects on the table</th><th>controller</th><th>trials</th><th>correct rate"
         "</th><th>objects pooled</th><th>probes median</th><th>single probe</th><th>stable</th>"
         "<th>lowered onto a neighbour</th><th>never started</th></tr>\n";
    for (const auto& g : results["scene_grasps"]) {
      for (auto it = g["controllers"].begin(); it != g["controllers"].end(); ++it) {
        const bool vision = it.key() == "vision" && !g["vision_test"].is_null();
        h << "<tr><td>" << json_cell(g["scene_grasp"]) << "</td><td>"
          << json_cell(g["objects_on_table"]) << "</td><td>" << html_escape(it.key()) << "</td><td>"
          << json_cell((*it)["trials"]) << "</td><td>"
          << (vision ? json_cell(g["vision_test"]["correct_rate"]) : std::string()) << "</td><td>"
          << (vision ? html_escape(g["vision_test"]["objects"].dump()) : std::string()) << "</td>";
        for (const char* k : {"probes_median", "single_probe_fraction", "stable_fraction",
                              "lowered_onto_neighbour_fraction", "blocked_start_fraction"}) {
          h << "<td>" << json_cell((*it)[k]) << "</td>";
        }
        h << "</tr>\n";
      }
    }
    h << "</table>\n";
  }
  if (!have_plots) h << "<p><b>Plots are missing: gnuplot was not available.</b></p>\n";
  for (const Plot& p : figures) {
    if (!have_plots) break;
    figure_html(h, p);
  }
  for (const Plot& p : examples) {
    figure_html(h, p);
  }
  h << "<p>Files: <a href='trials.csv'>trials.csv</a>, <a href='results.json'>results.json</a>, "
       "<a href='config.toml'>config.toml</a>, <a href='manifest.json'>manifest.json</a>.</p>\n"
       "</body></html>\n";
  return h.str();
}

}  // namespace

std::vector<std::string> write_report(const fs::path& dir, const ExperimentConfig& config,
                                      const std::vector<TrialRecord>& records,
                                      const std::map<int, nlohmann::json>& models,
                                      const nlohmann::json& results) {
  const fs::path plots = dir / "plots";
  make_dirs(plots);
  std::vector<std::string> written;
  PlotScript s;
  s.plots = plots;
  s.written = &written;
  begin_plots(s);
  plot_features(s, config, models);
  plot_errors(s, config, records);
  plot_controllers(s, config, records);
  const std::vector<Plot> examples = write_examples(plots, config, records, models, written);
  plot_learning_curve(s, records);
  const bool have_plots = render_plots(s);

  write_file_atomic(dir / "report.html",
                    report_html(config, results, s.figures, examples, have_plots));
  written.push_back("report.html");
  return written;
}

}  // namespace graspcue::app
