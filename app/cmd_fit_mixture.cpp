// graspcue fit-mixture --input ANGLES.csv [--kmax 5] [--json]
// Maximum-likelihood von Mises mixture (paper Eq. 4), K chosen by ICL (learning/mixture.h).
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "app/command.h"
#include "app/lib/input_tables.h"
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
    const std::vector<double> angles = read_angle_table(opts->path);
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
