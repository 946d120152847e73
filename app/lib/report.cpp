#include "app/lib/report.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "app/trial/trial.h"
#include "core/angles.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"
#include "mesh/mesh_loader.h"
#include "render/renderer.h"
#include "vision/features.h"
#include "vision/planes.h"

namespace graspcue::app {
namespace fs = std::filesystem;

namespace {

std::string fmt(double x, int d = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", d, x);
  return b;
}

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

struct Plot {
  std::string file;  // svg name
  std::string title;
  std::string caption;
};

// Draws a filled disc / a line into an RGB image (clipped).
void put(Image8& img, int x, int y, const std::array<uint8_t, 3>& c) {
  if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
  for (int k = 0; k < 3; ++k) img.at(x, y, k) = c[k];
}
void disc(Image8& img, double cx, double cy, double r, const std::array<uint8_t, 3>& c) {
  for (int y = static_cast<int>(cy - r); y <= static_cast<int>(cy + r) + 1; ++y) {
    for (int x = static_cast<int>(cx - r); x <= static_cast<int>(cx + r) + 1; ++x) {
      if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) put(img, x, y, c);
    }
  }
}
void line(Image8& img, double x0, double y0, double x1, double y1,
          const std::array<uint8_t, 3>& c) {
  const int n = static_cast<int>(std::ceil(std::hypot(x1 - x0, y1 - y0) * 2)) + 1;
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    put(img, static_cast<int>(std::lround(x0 + t * (x1 - x0))),
        static_cast<int>(std::lround(y0 + t * (y1 - y0))), c);
  }
}

// The first evaluated vision grasp of `object` that followed a recommendation, re-rendered with
// the recommending feature drawn where it matched: its first primitive (yellow disc), its
// orientation theta_f (yellow line; image angles have y up), its other parts (cyan), and the
// recommended thumb direction from the feature (red). Returns false when there is none.
bool example_image(const ExperimentConfig& config, const std::vector<TrialRecord>& records,
                   const std::map<int, nlohmann::json>& models, const std::string& object,
                   Image8* out, std::string* caption) {
  for (const auto& r : records) {
    const bool eval =
        r.controller == "vision" &&
        (config.kind == ExperimentKind::kOnline ? r.phase == "train" : r.phase == "test");
    if (!eval || r.object != object || !r.recommended_orientation_deg || r.feature_id < 0) continue;
    auto mit = models.find(r.fold);
    if (mit == models.end()) continue;
    const nlohmann::json* def = nullptr;
    for (const auto& m : mit->second["models"]) {
      if (m["fingers"].get<int>() != r.fingers) continue;
      for (const auto& f : m["features"]) {
        if (f["id"].get<int>() == r.feature_id) def = &f["definition"];
      }
    }
    if (!def) continue;
    const vision::Feature feature = vision::Feature::from_json(*def);
    const ObjectPtr obj = mesh::resolve_object(object, config.scene.mesh_scale,
                                               config.scene.mesh_up[0], "scene.objects");
    const render::Renderer renderer(config.render);
    Pose2D pose{r.object_x_m, r.object_y_m, r.object_yaw_deg};
    const trial::TrialScene scene{static_cast<uint64_t>(config.seed), r.trial, obj, pose, nullptr};
    const trial::Observation obs = trial::observe(renderer, scene, config.servo);
    const vision::ImagePlanes planes = trial::perceive(obs, config.vision);
    const vision::Match m = vision::evaluate(feature, planes, config.vision);
    if (!m.found) continue;
    *out = obs.rgb;
    const double th = deg_to_rad(m.orientation_deg);
    for (size_t j = 1; j < feature.parts.size(); ++j) {
      const auto& part = feature.parts[j];
      const double a = th + deg_to_rad(part.phi_deg);
      const double px = m.x + part.d_px * std::cos(a), py = m.y - part.d_px * std::sin(a);
      line(*out, m.x, m.y, px, py, {0, 200, 255});
      disc(*out, px, py, 2.5, {0, 200, 255});
    }
    line(*out, m.x, m.y, m.x + 22 * std::cos(th), m.y - 22 * std::sin(th), {255, 230, 0});
    const double hand = deg_to_rad(*r.recommended_orientation_deg);
    line(*out, m.x, m.y, m.x + 30 * std::cos(hand), m.y - 30 * std::sin(hand), {255, 40, 40});
    disc(*out, m.x, m.y, 3.5, {255, 230, 0});
    *caption = "Test scene " + std::to_string(r.trial) + " (" + object + ", yaw " +
               fmt(r.object_yaw_deg, 1) + " deg, " + std::to_string(r.fingers) +
               " fingers): feature " + std::to_string(r.feature_id) + " of order " +
               std::to_string(feature.order()) + " matched with strength " + fmt(m.strength, 3) +
               " at orientation " + fmt(m.orientation_deg, 1) +
               " deg (yellow; other parts cyan); the red line is the "
               "recommended thumb direction, " +
               fmt(*r.recommended_orientation_deg, 1) + " deg; the grasp ended at " +
               fmt(r.final_orientation_deg, 1) + " deg.";
    return true;
  }
  return false;
}

}  // namespace

std::vector<std::string> write_report(const fs::path& dir, const ExperimentConfig& config,
                                      const std::vector<TrialRecord>& records,
                                      const std::map<int, nlohmann::json>& models,
                                      const nlohmann::json& results) {
  const fs::path plots = dir / "plots";
  make_dirs(plots);
  std::vector<std::string> written;
  std::ostringstream gp;
  gp << "set terminal svg size 640,420 dynamic font 'Helvetica,11' background rgb 'white'\n"
     << "set datafile separator ','\nset key outside right\nset grid\n";
  std::vector<Plot> figures;
  auto data_file = [&](const std::string& name, const std::string& text) {
    write_file_atomic(plots / name, text);
    written.push_back("plots/" + name);
  };

  // Fig. 5 and Fig. 6: the best features of fold 0's models.
  const double t_e = config.learning.error_threshold_deg;
  if (!models.empty()) {
    const auto feats = best_features(models.begin()->second, t_e, 2);
    for (const FeaturePlotData& f : feats) {
      const std::string tag = "f" + std::to_string(f.fingers) + "_" + std::to_string(f.id);
      std::ostringstream pts;
      for (size_t i = 0; i < f.theta_f.size(); ++i) {
        pts << fmt(f.theta_f[i], 3) << ',' << fmt(f.theta_h[i], 3) << '\n';
      }
      data_file("fig5_" + tag + "_points.csv", pts.str());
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
      data_file("fig5_" + tag + "_mixture.csv", mix.str());
      const std::string svg5 = "fig5_" + tag + ".svg";
      gp << "set output '" << svg5 << ".tmp'\nset multiplot layout 1,2\n"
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
      figures.push_back({svg5,
                         "Fig. 5: feature " + std::to_string(f.id) + ", " +
                             std::to_string(f.fingers) + " fingers",
                         "Instances with s_f above the feature's threshold lie on lines of slope "
                         "+1 on the torus (theta_f, theta_H); the fitted von Mises mixture of "
                         "Delta theta = theta_H - theta_f has one mode per line."});
      // Fig. 6: ECDFs of strengths given correct and false predictions.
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
        data_file(name, o.str());
      };
      ecdf(sc, "fig6_" + tag + "_correct.csv");
      ecdf(sf, "fig6_" + tag + "_false.csv");
      const std::string svg6 = "fig6_" + tag + ".svg";
      gp << "set output '" << svg6 << ".tmp'\nset title 'feature " << f.id
         << ": strength CDFs, KSD = " << fmt(f.ksd, 3) << " at t_f = " << fmt(f.threshold, 3)
         << "'\nset xlabel 'strength s_f'\nset ylabel 'cumulative fraction'\nset xrange [0:1]\n"
         << "set yrange [0:1.05]\nset arrow 1 from " << fmt(f.threshold, 4) << ",0 to "
         << fmt(f.threshold, 4) << ",1.05 nohead dt 2\n"
         << "plot 'fig6_" << tag << "_correct.csv' using 1:2 with steps lw 2 title 'correct', "
         << "'fig6_" << tag << "_false.csv' using 1:2 with steps lw 2 title 'false'\n"
         << "unset arrow 1\nunset xrange\nunset yrange\nset autoscale\n";
      figures.push_back({svg6, "Fig. 6: feature " + std::to_string(f.id),
                         "Cumulative distributions of the feature's strength on instances whose "
                         "prediction was correct (error < t_e) and false; the threshold t_f "
                         "maximises their distance (KSD)."});
    }
  }

  // Fig. 8 (this run's point): test error per object.
  {
    std::ostringstream o;
    int col = 0;
    std::vector<std::string> objs = config.scene.objects;
    for (const std::string& obj : objs) {
      std::vector<double> e;
      for (const auto& r : records) {
        const bool eval =
            r.controller == "vision" &&
            (config.kind == ExperimentKind::kOnline ? r.phase == "train" : r.phase == "test");
        if (eval && r.object == obj && r.error_deg) e.push_back(*r.error_deg);
      }
      std::sort(e.begin(), e.end());
      std::ostringstream d;
      for (size_t i = 0; i < e.size(); ++i)
        d << fmt(e[i], 3) << ',' << fmt(double(i + 1) / e.size(), 4) << '\n';
      if (e.empty()) d << "0,0\n";
      data_file("fig8_" + std::to_string(col) + ".csv", d.str());
      o << (col ? ", " : "plot ") << "'fig8_" << col << ".csv' using 1:2 with steps lw 2 title '"
        << obj << "'";
      ++col;
    }
    gp << "set output 'fig8.svg.tmp'\nset title 'prediction error (mod symmetry), training noise "
       << fmt(config.training.training_signal_noise_deg, 1) << " deg, outliers "
       << fmt(config.training.outlier_fraction, 2) << "'\nset xlabel 'error (deg)'\n"
       << "set ylabel 'cumulative fraction'\nset xrange [0:90]\nset yrange [0:1.05]\n"
       << "set arrow 2 from " << fmt(t_e, 2) << ",0 to " << fmt(t_e, 2) << ",1.05 nohead dt 2\n"
       << o.str() << "\nunset arrow 2\nunset xrange\nunset yrange\nset autoscale\n";
    figures.push_back({"fig8.svg", "Fig. 8: prediction error per object",
                       "Cumulative distribution of the test prediction error (modulo the object's "
                       "symmetry) per object at this run's training-signal variation; the dashed "
                       "line is t_e. scripts/reproduce.sh sweeps the variation."});
  }

  // Fig. 9: mu0 and probes per controller and object (boxes of quantiles).
  {
    std::ostringstream mu, pr;
    int x = 0;
    std::ostringstream labels;
    for (const std::string& obj : config.scene.objects) {
      for (const Controller controller : config.compare.controllers) {
        const std::string ctrl = to_string(controller);
        std::vector<double> m, p;
        for (const auto& r : records) {
          const bool eval = controller == Controller::kVision
                                ? (r.controller == "vision" &&
                                   (config.kind == ExperimentKind::kOnline ? r.phase == "train"
                                                                           : r.phase == "test"))
                                : r.controller == ctrl;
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
    data_file("fig9_mu0.csv", mu.str().empty() ? "0,0,0,0,0,0\n" : mu.str());
    data_file("fig9_probes.csv", pr.str().empty() ? "0,0,0,0,0,0\n" : pr.str());
    const std::string xt = "set xtics (" + labels.str() + ") font ',9'\n";
    gp << "set output 'fig9_mu0.svg.tmp'\nset title 'mu0 per controller and object (10/25/50/75/90 "
          "%)'\n"
       << "set xlabel ''\nset ylabel 'mu0'\nset boxwidth 0.5\nset xrange [-0.7:" << x - 0.3 << "]\n"
       << xt << "plot 'fig9_mu0.csv' using 1:3:2:6:5 with candlesticks whiskerbars lw 1.5 notitle, "
       << "'' using 1:4:4:4:4 with candlesticks lt -1 lw 2 notitle\n"
       << "set output 'fig9_probes.svg.tmp'\nset title 'probes per controller and object'\n"
       << "set ylabel 'probes'\nset logscale y\n"
       << "plot 'fig9_probes.csv' using 1:3:2:6:5 with candlesticks whiskerbars lw 1.5 notitle, "
       << "'' using 1:4:4:4:4 with candlesticks lt -1 lw 2 notitle\nunset logscale y\n"
       << "set xtics autofreq\nunset xrange\nset autoscale\n";
    figures.push_back({"fig9_mu0.svg", "Fig. 9 (bottom): grasp quality mu0",
                       "Distribution of mu0 of the final grasp per controller and object "
                       "(lower is better)."});
    figures.push_back({"fig9_probes.svg", "Fig. 9 (top): probes per grasp",
                       "Distribution of the number of tactile probes per grasp (log scale)."});
  }

  // Example images with the selected feature drawn on them.
  std::vector<Plot> examples;
  for (const std::string& obj : config.scene.objects) {
    Image8 img;
    std::string caption;
    if (!example_image(config, records, models, obj, &img, &caption)) continue;
    std::string tag = obj;
    for (char& ch : tag) {
      if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    }
    const std::string name = "example_" + tag + ".png";
    write_file_atomic(plots / name, encode_png(img));
    written.push_back("plots/" + name);
    examples.push_back({name, "Example: " + obj, caption});
  }

  // Learning curve: running correct rate over each fold's training stream.
  {
    std::ostringstream cmd;
    int series = 0;
    std::map<std::pair<int, int>, std::vector<const TrialRecord*>> streams;
    for (const auto& r : records) {
      if (r.controller == "vision" && r.phase == "train")
        streams[{r.fold, r.fingers}].push_back(&r);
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
      data_file(name, d.str());
      cmd << (series ? ", " : "plot ") << "'" << name << "' using 1:2 with lines lw 2 title 'fold "
          << key.first << ", " << key.second << " fingers'";
      ++series;
    }
    if (series > 0) {
      gp << "set output 'learning_curve.svg.tmp'\nset title 'learning curve (correct rate over the "
            "last 20 training grasps)'\nset xlabel 'training grasp'\nset ylabel 'correct rate'\n"
         << "set yrange [0:1.05]\n"
         << cmd.str() << "\nunset yrange\nset autoscale\n";
      figures.push_back({"learning_curve.svg", "Learning curve",
                         "Share of correct recommendations (start orientation within t_e of the "
                         "final one) over the last 20 grasps of each training stream."});
    }
  }

  gp << "unset output\n";
  write_file_atomic(plots / "report.gp", gp.str());
  written.push_back("plots/report.gp");
  // gnuplot writes X.svg.tmp; a plot is accepted only when complete (gnuplot exits 0 even when
  // its writes fail on a full disk), then written atomically and the temporary removed.
  bool have_plots = run_gnuplot(plots, "report.gp");
  std::string failure;
  for (const Plot& p : figures) {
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
       "error (deg)</th><th>correct rate</th><th>mean |error|</th><th>recommended</th></tr>\n";
  for (auto it = s["per_object"].begin(); it != s["per_object"].end(); ++it) {
    h << "<tr><td>" << html_escape(it.key()) << "</td><td>" << json_cell((*it)["trials"])
      << "</td><td>" << json_cell((*it)["median_error_deg"]) << "</td><td>"
      << json_cell((*it)["correct_rate"]) << "</td><td>" << json_cell((*it)["mean_abs_error_deg"])
      << "</td><td>" << json_cell((*it)["recommended_rate"]) << "</td></tr>\n";
  }
  h << "<tr><th>all</th><td>" << json_cell(s["test_trials"]) << "</td><td>"
    << json_cell(s["test_median_error_deg"]) << "</td><td>" << json_cell(s["test_correct_rate"])
    << "</td><td></td><td>" << json_cell(s["test_recommended_rate"]) << "</td></tr></table>\n";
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
  if (!have_plots) h << "<p><b>Plots are missing: gnuplot was not available.</b></p>\n";
  for (const Plot& p : figures) {
    if (!have_plots) break;
    h << "<figure><img src='plots/" << p.file << "' alt='" << html_escape(p.title)
      << "'><figcaption><b>" << html_escape(p.title) << ".</b> " << html_escape(p.caption)
      << "</figcaption></figure>\n";
  }
  for (const Plot& p : examples) {
    h << "<figure><img src='plots/" << p.file << "' alt='" << html_escape(p.title)
      << "'><figcaption><b>" << html_escape(p.title) << ".</b> " << html_escape(p.caption)
      << "</figcaption></figure>\n";
  }
  h << "<p>Files: <a href='trials.csv'>trials.csv</a>, <a href='results.json'>results.json</a>, "
       "<a href='config.toml'>config.toml</a>, <a href='manifest.json'>manifest.json</a>.</p>\n"
       "</body></html>\n";
  write_file_atomic(dir / "report.html", h.str());
  written.push_back("report.html");
  return written;
}

}  // namespace graspcue::app
