// graspcue fit-mixture --input ANGLES.csv [--kmax 5] [--json]
// Maximum-likelihood von Mises mixture (paper Eq. 4), K chosen by ICL (learning/mixture.h).
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "app/command.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "learning/mixture.h"

namespace graspcue::app {
namespace {

struct FitMixtureArgs {
  std::string path;
  int kmax = 5;
  bool json = false;
};

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Reads one angle per line; an optional header is allowed on the first non-empty line (a line
// that does not start with a number). Blank lines are ignored.
std::vector<double> read_angles(const std::string& path) {
  const std::string text = read_file(path, "--input");
  std::vector<double> angles;
  size_t pos = 0;
  int line_no = 0;
  bool first = true;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty()) {
      if (end == text.size()) break;
      continue;
    }
    const std::string where = "--input " + path + ":" + std::to_string(line_no) + ": ";
    const char* start = line.c_str();
    char* stop = nullptr;
    errno = 0;
    const double v = std::strtod(start, &stop);
    if (stop == start && first) {  // a header
      first = false;
      continue;
    }
    first = false;
    if (line.find(',') != std::string::npos) {
      throw BadInput(where + "expected one angle per line, found several columns");
    }
    if (stop == start || *stop != '\0') {
      throw BadInput(where + "not a number: '" + line + "'");
    }
    if (!std::isfinite(v) || errno == ERANGE) {
      throw BadInput(where + "angle is not a finite number: '" + line + "'");
    }
    angles.push_back(v);
    if (end == text.size()) break;
  }
  if (angles.empty()) throw BadInput("--input " + path + ": no angles in the file");
  return angles;
}

void add_fit_mixture(CLI::App& root) {
  auto* sub = root.add_subcommand(
      "fit-mixture", "Maximum-likelihood von Mises mixture of angles (paper Eq. 4), K by ICL");
  auto opts = std::make_shared<FitMixtureArgs>();
  sub->add_option("--input", opts->path, "CSV: one angle in degrees per line, optional header")
      ->required();
  sub->add_option("--kmax", opts->kmax, "largest number of components tried (1-20)")
      ->check(CLI::Range(1, 20));
  sub->add_flag("--json", opts->json, "print one JSON object on stdout");
  sub->callback([opts] {
    const std::vector<double> angles = read_angles(opts->path);
    learning::MixtureOptions mo;
    mo.kmax = opts->kmax;
    const learning::MixtureFit fit = learning::fit_mixture(angles, mo);
    nlohmann::json comps = nlohmann::json::array();
    for (const auto& c : fit.components) {
      comps.push_back(
          {{"mu_deg", c.mu_deg}, {"kappa", c.kappa}, {"p", c.p}, {"n_points", c.n_points}});
    }
    nlohmann::json cands = nlohmann::json::array();
    for (const auto& c : fit.candidates) {
      cands.push_back({{"k", c.k}, {"loglik", c.loglik}, {"icl", c.icl}});
    }
    nlohmann::json out = {
        {"k", fit.k},          {"components", comps}, {"loglik", fit.loglik},     {"icl", fit.icl},
        {"candidates", cands}, {"n", fit.n},          {"kappa_max", mo.kappa_max}};
    emit_result(out, opts->json);
  });
}

}  // namespace
GRASPCUE_REGISTER_COMMAND(add_fit_mixture);
}  // namespace graspcue::app
