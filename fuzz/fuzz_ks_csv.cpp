// libFuzzer target: the strength,correct table of `graspcue ks` (read_strength_table in
// app/lib/input_tables.h, the command's own reader), then the KS threshold on what it accepts.
// Accepted failure: BadInput. Properties: one label per strength, finite strengths, a distance in
// [0, 1] and counts that add up.
#include <cmath>

#include "app/lib/input_tables.h"
#include "fuzz/fuzz_common.h"
#include "learning/ks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace graspcue;
  static fuzz::InputFile file(".csv");
  const std::string& path = file.write(data, size);
  fuzz::only_bad_input([&] {
    std::vector<double> strengths;
    std::vector<bool> correct;
    app::read_strength_table(path, &strengths, &correct);
    fuzz::require(!strengths.empty() && strengths.size() == correct.size(), "one label per row");
    for (double s : strengths) fuzz::require(std::isfinite(s), "finite strengths");
    const learning::KsThreshold t = learning::ks_threshold(strengths, correct);
    fuzz::require(t.distance >= 0.0 && t.distance <= 1.0, "distance in [0, 1]");
    fuzz::require(t.n_correct + t.n_false == static_cast<int>(strengths.size()), "counts add up");
  });
  return 0;
}
