// graspcue ks --input STRENGTHS.csv [--json]
// The strength threshold maximising the Kolmogorov-Smirnov distance between the strengths of
// correct and false predictions (learning/ks.h); `distance` equals scipy's ks_2samp statistic.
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
#include "learning/ks.h"

namespace graspcue::app {
namespace {

struct KsArgs {
  std::string path;
  bool json = false;
};

nlohmann::json threshold_json(const learning::KsThreshold& k) {
  return k.has_threshold ? nlohmann::json(k.threshold) : nlohmann::json(nullptr);
}

void add_ks(CLI::App& root) {
  auto* sub = root.add_subcommand(
      "ks", "Strength threshold maximising the KS distance between correct and false predictions");
  auto opts = std::make_shared<KsArgs>();
  sub->add_option("--input", opts->path, "CSV with columns strength,correct (correct is 0 or 1)")
      ->required();
  sub->add_flag("--json", opts->json, "print one JSON object on stdout");
  sub->callback([opts] {
    std::vector<double> strengths;
    std::vector<bool> correct;
    read_strength_table(opts->path, &strengths, &correct);
    const learning::KsThreshold k = learning::ks_threshold(strengths, correct);
    nlohmann::json out = {{"threshold", threshold_json(k)},
                          {"distance", k.distance},
                          {"n_correct", k.n_correct},
                          {"n_false", k.n_false},
                          {"correct_above", k.correct_above}};
    emit_result(out, opts->json);
  });
}

}  // namespace
GRASPCUE_REGISTER_COMMAND(add_ks);
}  // namespace graspcue::app
