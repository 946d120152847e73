// The plots of report.html (Fig. 5, 6, 8, 9 and the learning curve): each figure's data files
// and its part of one gnuplot script; gnuplot runs once and every complete SVG is moved into
// place.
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

// Fig. 6: ECDFs of strengths given correct and false predictions.
void plot_feature_strengths(PlotScript& s, const FeaturePlotData& f, const std::string& tag) {
  std::vector<double> sc = f.strength_correct, sf = f.strength_false;
  std::sort(sc.begin(), sc.end());
  std::sort(sf.begin(), sf.end());
  auto ecdf = [&](const std::vector<double>& v, const std::string& name) {
    std::ostringstream o;
    o << "0,0\n";
    for (size_t i = 0; i < v.size(); ++i) {
      o << fmt(v[i], 5) << ',' << fmt(double(i + 1) / v.size(), 5) << '\n';
    }
    o << "1," << (v.empty() ? "0" : "1") << '\n';
    s.data_file(name, o.str());
  };
  ecdf(sc, "fig6_" + tag + "_correct.csv");
  ecdf(sf, "fig6_" + tag + "_false.csv");
  const std::string svg6 = "fig6_" + tag + ".svg";
  s.gp << "set output '" << svg6 << ".tmp'\nset title 'feature " << f.id
       << ": strength CDFs, KSD = " << fmt(f.ksd, 3) << " at t_f = " << fmt(f.threshold, 3)
       << "'\nset xlabel 'strength s_f'\nset ylabel 'cumulative fraction'\nset xrange [0:1]\n"
       << "set yrange [0:1.05]\nset arrow 1 from " << fmt(f.threshold, 4) << ",0 to "
       << fmt(f.threshold, 4) << ",1.05 nohead dt 2\n"
       << "plot 'fig6_" << tag << "_correct.csv' using 1:2 with steps lw 2 title 'correct', "
       << "'fig6_" << tag << "_false.csv' using 1:2 with steps lw 2 title 'false'\n"
       << "unset arrow 1\nunset xrange\nunset yrange\nset autoscale\n";
  s.figures.push_back({svg6, "Fig. 6: feature " + std::to_string(f.id),
                       "Cumulative distributions of the feature's strength on instances whose "
                       "prediction was correct (error < t_e) and false; the threshold t_f "
                       "maximises their distance (KSD)."});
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

void plot_controllers(PlotScript& s, const ExperimentConfig& config,
                      const std::vector<TrialRecord>& records) {
  std::ostringstream mu, pr;
  int x = 0;
  std::ostringstream labels;
  for (const std::string& obj : config.scene.objects) {
    for (const Controller controller : config.compare.controllers) {
      const std::string ctrl = to_string(controller);
      std::vector<double> m, p;
      for (const auto& r : records) {
        const bool eval =
            controller == Controller::kVision ? is_evaluated(config, r) : r.controller == ctrl;
        if (!eval || r.object != obj) continue;
        if (r.mu0) m.push_back(*r.mu0);
        p.push_back(r.probes);
      }
      if (p.empty()) continue;
      auto q = [](std::vector<double> v, double f) { return quantile(std::move(v), f); };
      mu << x << ',' << fmt(q(m, 0.1)) << ',' << fmt(q(m, 0.25)) << ',' << fmt(q(m, 0.5)) << ','
         << fmt(q(m, 0.75)) << ',' << fmt(q(m, 0.9)) << '\n';
      pr << x << ',' << fmt(q(p, 0.1)) << ',' << fmt(q(p, 0.25)) << ',' << fmt(q(p, 0.5)) << ','
         << fmt(q(p, 0.75)) << ',' << fmt(q(p, 0.9)) << '\n';
      labels << (x ? ", " : "") << "'" << obj << "\\n" << ctrl << "' " << x;
      ++x;
    }
  }
  s.data_file("fig9_mu0.csv", mu.str().empty() ? "0,0,0,0,0,0\n" : mu.str());
  s.data_file("fig9_probes.csv", pr.str().empty() ? "0,0,0,0,0,0\n" : pr.str());
  const std::string xt = "set xtics (" + labels.str() + ") font ',9'\n";
  s.gp << "set output 'fig9_mu0.svg.tmp'\nset title 'mu0 per controller and object (10/25/50/75/90 "
          "%)'\n"
       << "set xlabel ''\nset ylabel 'mu0'\nset boxwidth 0.5\nset xrange [-0.7:" << x - 0.3 << "]\n"
       << xt << "plot 'fig9_mu0.csv' using 1:3:2:6:5 with candlesticks whiskerbars lw 1.5 notitle, "
       << "'' using 1:4:4:4:4 with candlesticks lt -1 lw 2 notitle\n"
       << "set output 'fig9_probes.svg.tmp'\nset title 'probes per controller and object'\n"
       << "set ylabel 'probes'\nset logscale y\n"
       << "plot 'fig9_probes.csv' using 1:3:2:6:5 with candlesticks whiskerbars lw 1.5 notitle, "
       << "'' using 1:4:4:4:4 with candlesticks lt -1 lw 2 notitle\nunset logscale y\n"
       << "set xtics autofreq\nunset xrange\nset autoscale\n";
  s.figures.push_back({"fig9_mu0.svg", "Fig. 9 (bottom): grasp quality mu0",
                       "Distribution of mu0 of the final grasp per controller and object "
                       "(lower is better)."});
  s.figures.push_back({"fig9_probes.svg", "Fig. 9 (top): probes per grasp",
                       "Distribution of the number of tactile probes per grasp (log scale)."});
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
