// libFuzzer target: the contact JSON of `graspcue mu0` (read_contacts in app/cmd_mu0.cpp, which
// is file-local: the file is included here so the very function the command runs is fuzzed), then
// compute_mu0 on what it accepts. Accepted failure: BadInput. Properties: compute_mu0 never throws
// on a validated contact set, and mu0 is >= 0 (and not NaN) when feasible.
#include <cmath>

#include "app/cmd_mu0.cpp"  // NOLINT(bugprone-suspicious-include): see above
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace graspcue;
  static fuzz::InputFile file(".json");
  const std::string& path = file.write(data, size);
  fuzz::only_bad_input([&] {
    const std::vector<physics::ContactPoint> contacts = app::read_contacts(path);
    fuzz::require(contacts.size() == 2 || contacts.size() == 3, "2 or 3 contacts");
    physics::Mu0Result r;
    try {
      r = physics::compute_mu0(contacts);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "compute_mu0 threw on accepted contacts: %s\n", e.what());
      std::abort();
    }
    if (r.feasible) fuzz::require(r.mu0 >= 0.0 && !std::isnan(r.mu0), "feasible mu0 >= 0");
  });
  return 0;
}
