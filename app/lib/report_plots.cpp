// The plots of report.html (Fig. 5, 6, 8, 9 with its histograms and the learning curve): each
// figure's data files and its part of one gnuplot script; gnuplot runs once and every complete SVG
// is moved into place.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "app/lib/report_parts.h"
#include "core/angles.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"

namespace graspcue::app::report_parts {
namespace fs = std::filesystem;

std::string fmt(double x, int d) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, x);
  return b;
}

bool is_evaluated(const ExperimentConfig& config, const TrialRecord& r) {
  return r.controller == "vision" &&
         (config.kind == ExperimentKind::kOnline ? r.phase == "train" : r.phase == "test");
}

void PlotScript::data_file(const std::string& name, const std::string& text) {
  write_file_atomic(plots / name, text);
  written->push_back("plots/" + name);
}

namespace {

// A feature of a saved finger model, as the report needs it.
struct FeaturePlotData {
  int id = -1;
  int fingers = 0;
  double ksd = 0, threshold = 0;
  bool has_threshold = false;
  std::vector<double> theta_f, theta_h;                  // super-threshold observations
  std::vector<double> strength_correct, strength_false;  // every labelled observation
  std::vector<std::array<double, 3>> components;         // mu_deg, kappa, p
};

std::vector<FeaturePlotData> best_features(const nlohmann::json& learner, double t_e,
                                           int per_model) {
  std::vector<FeaturePlotData> out;
  if (!learner.contains("models")) return out;
  for (const auto& m : learner["models"]) {
    const auto& inst = m["instances"]["theta_hand_deg"];
    std::vector<FeaturePlotData> feats;
    for (const auto& f : m["features"]) {
      FeaturePlotData d;
      d.id = f["id"].get<int>();
      d.fingers = m["fingers"].get<int>();
      d.ksd = f["ksd"].get<double>();
      d.has_threshold = !f["threshold"].is_null();
      d.threshold = d.has_threshold ? f["threshold"].get<double>() : 0.0;
      const auto& obs = f["observations"];
      for (size_t i = 0; i < obs["instance"].size(); ++i) {
        const double s = obs["strength"][i].get<double>();
        const int64_t k = obs["instance"][i].get<int64_t>();
        if (d.has_threshold && s > d.threshold && k >= 0 && k < static_cast<int64_t>(inst.size())) {
          d.theta_f.push_back(obs["orientation_deg"][i].get<double>());
          d.theta_h.push_back(inst[k].get<double>());
        }
        if (!obs["stored_error_deg"][i].is_null()) {
          (obs["stored_error_deg"][i].get<double>() < t_e ? d.strength_correct : d.strength_false)
              .push_back(s);
        }
      }
      for (const auto& c : f["mixture"]["components"]) {
        d.components.push_back(
            {c["mu_deg"].get<double>(), c["kappa"].get<double>(), c["p"].get<double>()});
      }
      if (d.has_threshold && !d.theta_f.empty()) feats.push_back(std::move(d));
    }
    std::stable_sort(
        feats.begin(), feats.end(),
        [](const FeaturePlotData& a, const FeaturePlotData& b) { return a.ksd > b.ksd; });
    for (int i = 0; i < per_model && i < static_cast<int>(feats.size()); ++i)
      out.push_back(feats[i]);
  }
  return out;
}

double mixture_density(const std::vector<std::array<double, 3>>& comps, double theta_deg) {
  double f = 0;
  for (const auto& c : comps) {
    const double k = c[1];
    // exp(k (cos - 1)) / (2 pi i0e(k)) with i0e approximated through the asymptotic series for
    // large k; the report only draws shapes, so the normalisation is done numerically below.
    f += c[2] * std::exp(k * (std::cos(deg_to_rad(theta_deg - c[0])) - 1.0));
  }
  return f;
}

bool run_gnuplot(const fs::path& plots_dir, const std::string& script_name) {
  const pid_t pid = ::fork();
  if (pid < 0) return false;
  if (pid == 0) {
    if (::chdir(plots_dir.c_str()) != 0) ::_exit(127);
    std::freopen("/dev/null", "w", stdout);
    ::execlp("gnuplot", "gnuplot", script_name.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

// Fig. 5: the feature's super-threshold instances on the torus and its mixture of Delta theta.
void plot_feature_points(PlotScript& s, const FeaturePlotData& f, const std::string& tag) {
  std::ostringstream pts;
  for (size_t i = 0; i < f.theta_f.size(); ++i) {
    pts << fmt(f.theta_f[i], 3) << ',' << fmt(f.theta_h[i], 3) << '\n';
  }
  s.data_file("fig5_" + tag + "_points.csv", pts.str());
  // Mixture of Delta theta = theta_H - theta_f drawn as r = 1 + density on the circle.
  std::ostringstream mix;
  std::vector<double> dens(361);
  double area = 0;
  for (int a = 0; a <= 360; ++a) {
    dens[a] = mixture_density(f.components, a);
    if (a < 360) area += dens[a] * deg_to_rad(1.0);
  }
  for (int a = 0; a <= 360; ++a) {
    const double r = 1.0 + (area > 0 ? dens[a] / area : 0.0);
    mix << fmt(r * std::cos(deg_to_rad(a)), 5) << ',' << fmt(r * std::sin(deg_to_rad(a)), 5)
        << '\n';
  }
  s.data_file("fig5_" + tag + "_mixture.csv", mix.str());
  const std::string svg5 = "fig5_" + tag + ".svg";
  s.gp << "set output '" << svg5 << ".tmp'\nset multiplot layout 1,2\n"
       << "set title 'feature " << f.id << " (" << f.fingers
       << " fingers): super-threshold instances'\n"
       << "set xlabel 'theta_f (deg)'\nset ylabel 'theta_H (deg)'\nset xrange [0:360]\n"
       << "set yrange [0:360]\nset size square\nunset key\n"
       << "plot '"
       << "fig5_" << tag << "_points.csv' using 1:2 with points pt 7 ps 0.5\n"
       << "set title 'von Mises mixture of Delta theta (r = 1 + density)'\n"
       << "set xrange [-3:3]\nset yrange [-3:3]\nset xlabel ''\nset ylabel ''\n"
       << "set parametric\nset trange [0:2*pi]\n"
       << "plot cos(t),sin(t) lc rgb 'gray', '"
       << "fig5_" << tag << "_mixture.csv' using 1:2 with lines lw 2\n"
       << "unset parametric\nunset multiplot\nset size nosquare\nset key outside right\n"
       << "unset xrange\nunset yrange\nset autoscale\n";
  s.figures.push_back(
      {svg5,
       "Fig. 5: feature " + std::to_string(f.id) + ", " + std::to_string(f.fingers) + " fingers",
       "Instances with s_f above the feature's threshold lie on lines of slope "
       "+1 on the torus (theta_f, theta_H); the fitted von Mises mixture of "
       "Delta theta = theta_H - theta_f has one mode per line."});
}

// Fig. 6: ECDFs of 1 - s_f given correct and false predictions, on a log axis. A run's strengths
// crowd just below 1 (a feature matches its source image with strength 1, docs/features.md), so on
// a linear axis of s_f both curves are one vertical line at the right edge; 1 - s_f on a log axis
// spreads them out. 1 - s_f is floored at kStrengthGapFloor, which s_f = 1 reaches.
constexpr double kStrengthGapFloor = 1e-6;

double strength_gap(double s) { return std::max(1.0 - s, kStrengthGapFloor); }

void plot_feature_strengths(PlotScript& s, const FeaturePlotData& f, const std::string& tag) {
  std::vector<double> gc, gf;
  for (double v : f.strength_correct) gc.push_back(strength_gap(v));
  for (double v : f.strength_false) gf.push_back(strength_gap(v));
  std::sort(gc.begin(), gc.end());
  std::sort(gf.begin(), gf.end());
  const double gap_t = strength_gap(f.threshold);
  double lowest = gap_t;
  if (!gc.empty()) lowest = std::min(lowest, gc.front());
  if (!gf.empty()) lowest = std::min(lowest, gf.front());
  // The x range starts at the decade below half the smallest value, so the first step is not on
  // the border, and ends at 1 (s_f = 0).
  const int lo_exp = static_cast<int>(std::floor(std::log10(lowest * 0.5)));
  const std::string lo = "1e" + std::to_string(lo_exp);
  auto ecdf = [&](const std::vector<double>& v, const std::string& name) {
    std::ostringstream o;
    // Rows: 1 - s_f, cumulative fraction; the first and last rows are the ends of the axis.
    o << lo << ",0\n";
    for (size_t i = 0; i < v.size(); ++i) {
      char b[32];
      std::snprintf(b, sizeof b, "%.6e", v[i]);
      o << b << ',' << fmt(double(i + 1) / v.size(), 5) << '\n';
    }
    o << "1," << (v.empty() ? "0" : "1") << '\n';
    s.data_file(name, o.str());
  };
  ecdf(gc, "fig6_" + tag + "_correct.csv");
  ecdf(gf, "fig6_" + tag + "_false.csv");
  char t[32];
  std::snprintf(t, sizeof t, "%.6e", gap_t);
  const std::string svg6 = "fig6_" + tag + ".svg";
  s.gp << "set output '" << svg6 << ".tmp'\nset title 'feature " << f.id
       << ": CDFs of 1 - s_f, KSD = " << fmt(f.ksd, 3) << " at t_f = " << fmt(f.threshold, 6)
       << "'\nset xlabel '1 - s_f (log scale)'\nset ylabel 'cumulative fraction'\n"
       << "set logscale x\nset format x '10^{%L}'\nset xrange [" << lo << ":1]\n"
       << "set yrange [0:1.05]\nset arrow 1 from " << t << ",0 to " << t << ",1.05 nohead dt 2\n"
       << "plot 'fig6_" << tag << "_correct.csv' using 1:2 with steps lw 2 title 'correct', "
       << "'fig6_" << tag << "_false.csv' using 1:2 with steps lw 2 title 'false'\n"
       << "unset arrow 1\nunset logscale x\nset format x '% h'\nunset xrange\nunset yrange\n"
       << "set autoscale\n";
  s.figures.push_back(
      {svg6, "Fig. 6: feature " + std::to_string(f.id),
       "Cumulative distributions of 1 - s_f (log scale) over the instances whose prediction was "
       "correct (error < t_e) and over those whose prediction was false. Strengths sit just "
       "below 1, so their distance to 1 is drawn: a feature that predicts well matches with a "
       "high strength, i.e. a small 1 - s_f, where its prediction is correct, so its 'correct' "
       "curve rises first (left). 1 - s_f is floored at 1e-6 (s_f = 1 at the feature's source "
       "pixel). The dashed line is 1 - t_f, the threshold that maximises the distance between "
       "the curves (KSD); the feature fires left of it (s_f > t_f)."});
}

}  // namespace

void begin_plots(PlotScript& s) {
  s.gp << "set terminal svg size 640,420 dynamic font 'Helvetica,11' background rgb 'white'\n"
       << "set datafile separator ','\nset key outside right\nset grid\n";
}

void plot_features(PlotScript& s, const ExperimentConfig& config,
                   const std::map<int, nlohmann::json>& models) {
  if (models.empty()) return;
  const double t_e = config.learning.error_threshold_deg;
  const auto feats = best_features(models.begin()->second, t_e, 2);
  for (const FeaturePlotData& f : feats) {
    const std::string tag = "f" + std::to_string(f.fingers) + "_" + std::to_string(f.id);
    plot_feature_points(s, f, tag);
    plot_feature_strengths(s, f, tag);
  }
}

void plot_errors(PlotScript& s, const ExperimentConfig& config,
                 const std::vector<TrialRecord>& records) {
  const double t_e = config.learning.error_threshold_deg;
  std::ostringstream o;
  int col = 0;
  std::vector<std::string> objs = config.scene.objects;
  for (const std::string& obj : objs) {
    std::vector<double> e;
    for (const auto& r : records) {
      if (is_evaluated(config, r) && r.object == obj && r.error_deg) e.push_back(*r.error_deg);
    }
    if (e.empty()) continue;  // every orientation optimal (or no test rows): nothing predicted
    std::sort(e.begin(), e.end());
    std::ostringstream d;
    for (size_t i = 0; i < e.size(); ++i)
      d << fmt(e[i], 3) << ',' << fmt(double(i + 1) / e.size(), 4) << '\n';
    s.data_file("fig8_" + std::to_string(col) + ".csv", d.str());
    o << (col ? ", " : "plot ") << "'fig8_" << col << ".csv' using 1:2 with steps lw 2 title '"
      << obj << "'";
    ++col;
  }
  if (col == 0) return;  // no object has a prediction error to draw
  s.gp << "set output 'fig8.svg.tmp'\nset title 'prediction error vs the oracle, training noise "
       << fmt(config.training.training_signal_noise_deg, 1) << " deg, outliers "
       << fmt(config.training.outlier_fraction, 2) << "'\nset xlabel 'error (deg)'\n"
       << "set ylabel 'cumulative fraction'\nset xrange [0:90]\nset yrange [0:1.05]\n"
       << "set arrow 2 from " << fmt(t_e, 2) << ",0 to " << fmt(t_e, 2) << ",1.05 nohead dt 2\n"
       << o.str() << "\nunset arrow 2\nunset xrange\nunset yrange\nset autoscale\n";
  s.figures.push_back({"fig8.svg", "Fig. 8: prediction error per object",
                       "Cumulative distribution of the test prediction error per object: the "
                       "distance from the predicted start to the nearest best orientation of the "
                       "oracle (docs/evaluation.md), at this run's training-signal variation; the "
                       "dashed line is t_e. Objects on which every orientation is optimal are not "
                       "drawn. scripts/reproduce.sh sweeps the variation."});
}

namespace {

// One colour per controller, the same in every Fig. 9 plot and every run.
const char* controller_colour(Controller c) {
  switch (c) {
    case Controller::kNative2:
      return "#1f77b4";
    case Controller::kNative3:
      return "#ff7f0e";
    case Controller::kVision:
      return "#2ca02c";
  }
  return "black";
}

// The rows of one controller that its Fig. 9 statistics count: the vision controller's evaluated
// rows, every row of a native controller, and like controller_stats (records.h) none with a
// sim_warning, which carries no meaningful mu0 or probe count.
struct ControllerRows {
  Controller controller;
  std::string name;
  std::map<std::string, std::vector<double>> mu0, probes;  // per object
};

std::vector<ControllerRows> controller_rows(const ExperimentConfig& config,
                                            const std::vector<TrialRecord>& records, int& warned) {
  std::vector<ControllerRows> out;
  warned = 0;
  for (const Controller controller : config.compare.controllers) {
    ControllerRows c{controller, to_string(controller), {}, {}};
    bool any = false;
    for (const std::string& obj : config.scene.objects) {
      for (const auto& r : records) {
        const bool eval = r.controller == c.name &&
                          (controller != Controller::kVision || is_evaluated(config, r));
        if (!eval || r.object != obj) continue;
        if (!r.sim_warning.empty()) {
          ++warned;
          continue;
        }
        if (r.mu0) c.mu0[obj].push_back(*r.mu0);
        c.probes[obj].push_back(r.probes);
        any = true;
      }
    }
    if (any) out.push_back(std::move(c));
  }
  return out;
}

std::string objects_text(const std::vector<std::string>& objects) {
  std::string t;
  for (size_t i = 0; i < objects.size(); ++i) t += (i ? ", " : "") + objects[i];
  return t;
}

// Box plots grouped by object: one group per object (its name the tic under the group's centre),
// one box per controller in it, one data file (STEM_CONTROLLER.csv) per controller.
void box_plot(PlotScript& s, const ExperimentConfig& config, const std::vector<ControllerRows>& cs,
              bool mu0, const std::string& stem, const std::string& title) {
  const size_t n = cs.size();
  const double slot = 0.8 / static_cast<double>(n);
  std::ostringstream cmd;
  for (size_t c = 0; c < n; ++c) {
    std::ostringstream d;  // x, then the 10/25/50/75/90 % quantiles
    bool rows = false;
    for (size_t g = 0; g < config.scene.objects.size(); ++g) {
      const auto& by_obj = mu0 ? cs[c].mu0 : cs[c].probes;
      const auto it = by_obj.find(config.scene.objects[g]);
      if (it == by_obj.end() || it->second.empty()) continue;
      const double x = static_cast<double>(g) + (static_cast<double>(c) - (n - 1) / 2.0) * slot;
      d << fmt(x, 4);
      for (double q : {0.1, 0.25, 0.5, 0.75, 0.9}) d << ',' << fmt(quantile(it->second, q));
      d << '\n';
      rows = true;
    }
    // A controller without a value here (every grasp infeasible) keeps its colour but has no box;
    // gnuplot needs a row, which lies outside the x range.
    if (!rows) d << "-10,0,0,0,0,0\n";
    const std::string file = stem + "_" + cs[c].name + ".csv";
    s.data_file(file, d.str());
    cmd << (c ? ", " : "plot ") << "'" << file
        << "' using 1:3:2:6:5 with candlesticks whiskerbars lw 1.5 lc rgb '"
        << controller_colour(cs[c].controller) << "' fs solid 0.35 border title '" << cs[c].name
        << "', '' using 1:4:4:4:4 with candlesticks lt -1 lw 2 notitle";
  }
  std::ostringstream tics;
  for (size_t g = 0; g < config.scene.objects.size(); ++g) {
    tics << (g ? ", " : "") << "'" << config.scene.objects[g] << "' " << g;
  }
  s.gp << "set output '" << stem << ".svg.tmp'\nset title '" << title << "'\nset xlabel ''\n"
       << "set ylabel '" << (mu0 ? "mu0" : "probes") << "'\nset boxwidth " << fmt(slot * 0.8, 4)
       << " absolute\nset xrange [-0.5:" << fmt(config.scene.objects.size() - 0.5, 1) << "]\n"
       << "set xtics (" << tics.str() << ") scale 0\n"
       << (mu0 ? "" : "set logscale y\n") << cmd.str() << '\n'
       << (mu0 ? "" : "unset logscale y\n")
       << "set xtics autofreq scale default\nunset xrange\nset boxwidth\nset autoscale\n";
}

// A "nice" bin width (1, 2 or 5 times a power of ten) near span / bins.
double nice_width(double span, int bins) {
  const double raw = span / bins;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (raw <= m * p * (1 + 1e-9)) return m * p;
  }
  return 10 * p;
}

// Histograms pooled over objects, the controllers' bars side by side in each bin, one data file
// (STEM_CONTROLLER.csv) per controller.
void histogram(PlotScript& s, const std::vector<ControllerRows>& cs, bool mu0,
               const std::string& stem, const std::string& title) {
  std::vector<std::vector<double>> values;
  double hi = 0;
  for (const auto& c : cs) {
    values.emplace_back();
    for (const auto& [obj, v] : mu0 ? c.mu0 : c.probes) {
      values.back().insert(values.back().end(), v.begin(), v.end());
      for (double x : v) hi = std::max(hi, x);
    }
  }
  // mu0: about 40 bins from 0; probes: whole numbers from 1, bins of one or more probes.
  const double width =
      mu0 ? nice_width(std::max(hi, 1e-3), 40) : std::max(1.0, std::ceil(std::max(hi, 1.0) / 30.0));
  const double first = mu0 ? 0.0 : 0.5;
  const int bins = std::max(1, static_cast<int>(std::floor((hi - first) / width)) + 1);
  const size_t n = cs.size();
  const double bar = width * 0.8 / static_cast<double>(n);
  std::ostringstream cmd;
  for (size_t c = 0; c < n; ++c) {
    std::vector<int> count(bins, 0);
    for (double x : values[c]) {
      const int b = std::clamp(static_cast<int>(std::floor((x - first) / width)), 0, bins - 1);
      ++count[b];
    }
    std::ostringstream d;  // bar centre, grasps, bar width
    for (int b = 0; b < bins; ++b) {
      const double centre = first + (b + 0.5) * width;
      const double x = centre + (static_cast<double>(c) - (n - 1) / 2.0) * bar;
      d << fmt(x, 6) << ',' << count[b] << ',' << fmt(bar, 6) << '\n';
    }
    const std::string file = stem + "_" + cs[c].name + ".csv";
    s.data_file(file, d.str());
    cmd << (c ? ", " : "plot ") << "'" << file
        << "' using 1:2:3 with boxes fs solid 0.6 noborder lc rgb '"
        << controller_colour(cs[c].controller) << "' title '" << cs[c].name << "'";
  }
  s.gp << "set output '" << stem << ".svg.tmp'\nset title '" << title << "'\n"
       << "set xlabel '" << (mu0 ? "mu0" : "probes") << "'\nset ylabel 'grasps'\n"
       << "set xrange [" << fmt(first, 6) << ':' << fmt(first + bins * width, 6) << "]\n"
       << "set yrange [0:*]\n"
       << cmd.str() << "\nunset xrange\nunset yrange\nset autoscale\n";
}

}  // namespace

void plot_controllers(PlotScript& s, const ExperimentConfig& config,
                      const std::vector<TrialRecord>& records) {
  int warned = 0;
  const std::vector<ControllerRows> cs = controller_rows(config, records, warned);
  if (cs.empty()) return;
  const std::string rows_text =
      "Vision: the evaluated grasps (test folds; the training stream of an online run). Grasps "
      "with a simulation warning (sim_warning; " +
      std::to_string(warned) + " in this run) are left out, as in results.json.";
  // Without a single mu0 (every grasp infeasible) gnuplot has no point to draw: no mu0 figures.
  bool any_mu0 = false;
  for (const auto& c : cs) {
    for (const auto& [obj, v] : c.mu0) any_mu0 = any_mu0 || !v.empty();
  }
  const std::string pooled = objects_text(config.scene.objects);
  if (any_mu0) {
    box_plot(s, config, cs, true, "fig9_mu0", "mu0 per object and controller (10/25/50/75/90 %)");
    s.figures.push_back({"fig9_mu0.svg", "Fig. 9 (bottom): grasp quality mu0",
                         "Distribution of mu0 of the final grasp per object (groups) and "
                         "controller (colours): box 25-75 %, whiskers 10-90 %, black line the "
                         "median (lower is better; infeasible grasps have no mu0). " +
                             rows_text});
  }
  box_plot(s, config, cs, false, "fig9_probes",
           "probes per object and controller (10/25/50/75/90 %)");
  s.figures.push_back({"fig9_probes.svg", "Fig. 9 (top): probes per grasp",
                       "Distribution of the number of tactile probes per grasp per object "
                       "(groups) and controller (colours), log scale: box 25-75 %, whiskers "
                       "10-90 %, black line the median. " +
                           rows_text});
  if (any_mu0) {
    histogram(s, cs, true, "fig9_hist_mu0", "mu0 per controller, pooled over objects");
    s.figures.push_back(
        {"fig9_hist_mu0.svg", "Fig. 9 (paper's view): histograms of mu0",
         "Number of grasps per mu0 bin and controller, pooled over the objects " + pooled +
             " (the run's scene.objects); infeasible grasps have no mu0. " + rows_text});
  }
  histogram(s, cs, false, "fig9_hist_probes", "probes per controller, pooled over objects");
  s.figures.push_back({"fig9_hist_probes.svg", "Fig. 9 (paper's view): histograms of probes",
                       "Number of grasps per number of probes and controller, pooled over the "
                       "objects " +
                           pooled + " (the run's scene.objects). " + rows_text});
}

void plot_learning_curve(PlotScript& s, const std::vector<TrialRecord>& records) {
  std::ostringstream cmd;
  int series = 0;
  std::map<std::pair<int, int>, std::vector<const TrialRecord*>> streams;
  for (const auto& r : records) {
    if (r.controller == "vision" && r.phase == "train") streams[{r.fold, r.fingers}].push_back(&r);
  }
  for (const auto& [key, rows] : streams) {
    std::ostringstream d;
    const int window = 20;
    for (size_t i = 0; i < rows.size(); ++i) {
      int ok = 0, n = 0;
      for (size_t j = i + 1 > window ? i + 1 - window : 0; j <= i; ++j) {
        ok += rows[j]->correct && *rows[j]->correct;
        ++n;
      }
      d << i + 1 << ',' << fmt(double(ok) / n, 4) << '\n';
    }
    const std::string name = "curve_" + std::to_string(series) + ".csv";
    s.data_file(name, d.str());
    cmd << (series ? ", " : "plot ") << "'" << name << "' using 1:2 with lines lw 2 title 'fold "
        << key.first << ", " << key.second << " fingers'";
    ++series;
  }
  if (series > 0) {
    s.gp << "set output 'learning_curve.svg.tmp'\nset title 'learning curve (correct rate over the "
            "last 20 training grasps)'\nset xlabel 'training grasp'\nset ylabel 'correct rate'\n"
         << "set yrange [0:1.05]\n"
         << cmd.str() << "\nunset yrange\nset autoscale\n";
    s.figures.push_back({"learning_curve.svg", "Learning curve",
                         "Share of correct recommendations (start orientation within t_e of the "
                         "final one) over the last 20 grasps of each training stream."});
  }
}

bool render_plots(PlotScript& s) {
  const fs::path& plots = s.plots;
  std::vector<std::string>& written = *s.written;
  s.gp << "unset output\n";
  write_file_atomic(plots / "report.gp", s.gp.str());
  written.push_back("plots/report.gp");
  // gnuplot writes X.svg.tmp; a plot is accepted only when complete (gnuplot exits 0 even when
  // its writes fail on a full disk), then written atomically and the temporary removed.
  bool have_plots = run_gnuplot(plots, "report.gp");
  std::string failure;
  for (const Plot& p : s.figures) {
    const fs::path tmp = plots / (p.file + ".tmp");
    std::error_code ec;
    if (have_plots && failure.empty()) {
      std::string svg;
      if (fs::exists(tmp, ec)) svg = read_file(tmp, "report");
      const auto end = svg.rfind("</svg>");
      if (end == std::string::npos ||
          svg.find_first_not_of(" \r\n", end + 6) != std::string::npos) {
        failure = "cannot write " + (plots / p.file).string() + ": incomplete gnuplot output";
      } else {
        try {
          write_file_atomic(plots / p.file, svg);
          written.push_back("plots/" + p.file);
        } catch (const RunFailure& e) {
          failure = e.what();
        }
      }
    }
    fs::remove(tmp, ec);
  }
  if (!failure.empty()) throw RunFailure(failure);
  if (!have_plots) {
    log_warn("gnuplot failed or is not installed: report.html is written without plots");
  }
  return have_plots;
}

}  // namespace graspcue::app::report_parts
