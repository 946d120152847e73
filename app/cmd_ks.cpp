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
#include "core/atomic_file.h"
#include "core/errors.h"
#include "learning/ks.h"

namespace graspcue::app {
namespace {

struct KsArgs {
  std::string path;
  bool json = false;
};

std::string trim_ks(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  size_t pos = 0;
  for (;;) {
    const size_t c = line.find(',', pos);
    out.push_back(trim_ks(line.substr(pos, c == std::string::npos ? std::string::npos : c - pos)));
    if (c == std::string::npos) break;
    pos = c + 1;
  }
  return out;
}

// Columns strength,correct; an optional header on the first non-empty line (one whose first field
// does not start with a number). Blank lines are ignored.
void read_strengths(const std::string& path, std::vector<double>* strengths,
                    std::vector<bool>* correct) {
  const std::string text = read_file(path, "--input");
  size_t pos = 0;
  int line_no = 0;
  bool first = true;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = trim_ks(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty()) {
      if (end == text.size()) break;
      continue;
    }
    const std::string where = "--input " + path + ":" + std::to_string(line_no) + ": ";
    const std::vector<std::string> fields = split_commas(line);
    const char* start = fields[0].c_str();
    char* stop = nullptr;
    errno = 0;
    const double s = std::strtod(start, &stop);
    if (stop == start && first) {  // a header
      first = false;
      if (fields.size() != 2) {
        throw BadInput(where + "expected the 2 columns strength,correct, found " +
                       std::to_string(fields.size()));
      }
      continue;
    }
    first = false;
    if (fields.size() != 2) {
      throw BadInput(where + "expected 2 columns (strength,correct), found " +
                     std::to_string(fields.size()));
    }
    if (stop == start || *stop != '\0') {
      throw BadInput(where + "strength is not a number: '" + fields[0] + "'");
    }
    if (!std::isfinite(s) || errno == ERANGE) {
      throw BadInput(where + "strength is not a finite number: '" + fields[0] + "'");
    }
    if (fields[1] != "0" && fields[1] != "1") {
      throw BadInput(where + "correct must be 0 or 1, got '" + fields[1] + "'");
    }
    strengths->push_back(s);
    correct->push_back(fields[1] == "1");
    if (end == text.size()) break;
  }
  if (strengths->empty()) throw BadInput("--input " + path + ": no rows in the file");
}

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
    read_strengths(opts->path, &strengths, &correct);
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
