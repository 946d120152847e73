// libFuzzer target: parse_trials_csv_row (app/lib/records.h), the reader of trials.csv rows used
// by journal replay and merge. Accepted failure: BadInput. Property: a row that parses prints
// (trials_csv_row) to a row that parses back to the same printed row.
#include <string>

#include "app/lib/records.h"
#include "fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace graspcue;
  const std::string line(reinterpret_cast<const char*>(data), size);
  fuzz::only_bad_input([&] {
    const app::TrialRecord r = app::parse_trials_csv_row(line, "fuzz.csv:1");
    const std::string printed = app::trials_csv_row(r);
    std::string reprinted;
    try {
      reprinted = app::trials_csv_row(app::parse_trials_csv_row(printed, "printed.csv:1"));
    } catch (const BadInput& e) {
      std::fprintf(stderr, "a printed row does not parse: %s\n", e.what());
      std::abort();
    }
    fuzz::require(reprinted == printed, "trials_csv_row(parse(trials_csv_row(r))) changed");
  });
  return 0;
}
