// libFuzzer target: the angle list of `graspcue fit-mixture` (read_angle_table in
// app/lib/input_tables.h, the command's own reader).
// Accepted failure: BadInput. Property: every accepted angle is finite and there is at least one.
#include <cmath>

#include "app/lib/input_tables.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace graspcue;
  static fuzz::InputFile file(".csv");
  const std::string& path = file.write(data, size);
  fuzz::only_bad_input([&] {
    const std::vector<double> angles = app::read_angle_table(path);
    fuzz::require(!angles.empty(), "at least one angle");
    for (double a : angles) fuzz::require(std::isfinite(a), "finite angles");
  });
  return 0;
}
