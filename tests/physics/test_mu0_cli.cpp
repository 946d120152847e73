// `graspcue mu0` end to end: known answers through the binary, byte-identical repeats, and the
// bad-input rule (exit 2, one line on stderr naming the file and the problem, nothing on stdout).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/support/run_binary.h"

namespace {

namespace fs = std::filesystem;

fs::path scratch() {
  static const fs::path dir = [] {
    std::string tmpl = (fs::temp_directory_path() / "graspcue_mu0_cli_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    return fs::path(tmpl);
  }();
  return dir;
}

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// exit code (`code`), stdout, stderr
using CliRun = graspcue::testing::ProcessResult;

CliRun run(const std::string& args) { return graspcue::testing::run_shell(args); }

nlohmann::json run_json(const std::string& file) {
  const CliRun r = run("mu0 --contacts '" + file + "' --json");
  EXPECT_EQ(r.code, 0) << r.err;
  // Exactly one JSON object on one line.
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  return nlohmann::json::parse(r.out);
}

const char* kBoxAntipodal =
    R"({"contacts": [{"position": [-0.04, 0.01, 0.02], "normal": [1, 0, 0]},
                     {"position": [0.04, 0.01, 0.02], "normal": [-1, 0, 0]}]})";
// Thumb on the -x face of the 8 x 5 cm box, fingers on the +-y faces: tan 30.
const char* kBoxThumb =
    R"({"contacts": [{"position": [-0.04, 0, 0.02], "normal": [1, 0, 0]},
                     {"position": [0.01, 0.025, 0.02], "normal": [0, -1, 0]},
                     {"position": [0.01, -0.025, 0.02], "normal": [0, 1, 0]}]})";

TEST(Mu0Cli, KnownAnswers) {
  nlohmann::json j = run_json(write("antipodal.json", kBoxAntipodal));
  EXPECT_NEAR(j.at("mu0").get<double>(), 0.0, 1e-12);
  EXPECT_EQ(j.at("contacts"), 2);
  EXPECT_EQ(j.at("feasible"), true);

  j = run_json(write("thumb.json", kBoxThumb));
  EXPECT_NEAR(j.at("mu0").get<double>(), std::tan(3.14159265358979323846 / 6.0), 1e-9);
  EXPECT_EQ(j.at("contacts"), 3);
  EXPECT_EQ(j.at("feasible"), true);

  j = run_json(write("same_way.json",
                     R"({"contacts": [{"position": [0, 0, 0], "normal": [1, 0, 0]},
                                      {"position": [0.05, 0, 0], "normal": [1, 0, 0]}]})"));
  EXPECT_TRUE(j.at("mu0").is_null());
  EXPECT_EQ(j.at("feasible"), false);
  EXPECT_EQ(j.at("contacts"), 2);
}

TEST(Mu0Cli, RepeatsAreByteIdenticalAndTextModeWorks) {
  const std::string file = write("repeat.json", kBoxThumb);
  const CliRun a = run("mu0 --contacts '" + file + "' --json");
  const CliRun b = run("mu0 --contacts '" + file + "' --json");
  EXPECT_EQ(a.code, 0);
  EXPECT_EQ(a.out, b.out);
  const CliRun text = run("mu0 --contacts '" + file + "'");
  EXPECT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("mu0: 0.577"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("feasible: true"), std::string::npos) << text.out;
  const CliRun help = run("mu0 --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--contacts"), std::string::npos);
}

void expect_bad(const std::string& file, const std::string& problem) {
  const CliRun r = run("mu0 --contacts '" + file + "' --json");
  EXPECT_EQ(r.code, 2) << file << ": " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(problem), std::string::npos) << "expected '" << problem << "' in " << r.err;
}

TEST(Mu0Cli, BadInputIsExit2NamingTheFile) {
  const std::string c = R"({"position": [0, 0, 0], "normal": [1, 0, 0]})";
  const std::string d = R"({"position": [0.05, 0, 0], "normal": [-1, 0, 0]})";
  expect_bad((scratch() / "missing.json").string(), "missing.json");
  expect_bad(write("empty.json", ""), "invalid JSON");
  expect_bad(write("truncated.json", std::string(kBoxThumb).substr(0, 60)), "invalid JSON");
  expect_bad(write("garbage.json", "\x01\x02not json at all"), "invalid JSON");
  expect_bad(write("array.json", "[1, 2, 3]"), "JSON object");
  expect_bad(write("no_contacts.json", R"({"contact": []})"), "\"contacts\" is missing");
  expect_bad(write("not_array.json", R"({"contacts": 3})"), "must be an array");
  expect_bad(write("one.json", "{\"contacts\": [" + c + "]}"), "got 1");
  expect_bad(write("four.json", "{\"contacts\": [" + c + "," + d + "," + c + "," + d + "]}"),
             "got 4");
  expect_bad(write("no_normal.json", R"({"contacts": [{"position": [0, 0, 0]}, )" + d + "]}"),
             "contacts[0].normal is missing");
  expect_bad(write("short_position.json",
                   "{\"contacts\": [" + c + R"(, {"position": [1, 2], "normal": [1, 0, 0]}]})"),
             "contacts[1].position must be an array of 3 numbers");
  expect_bad(
      write("string_number.json",
            "{\"contacts\": [" + c + R"(, {"position": [1, "2", 3], "normal": [1, 0, 0]}]})"),
      "contacts[1].position");
  expect_bad(write("overflow.json", "{\"contacts\": [" + c +
                                        R"(, {"position": [1e400, 0, 0], "normal": [1, 0, 0]}]})"),
             "overflow.json");
  expect_bad(write("zero_normal.json",
                   "{\"contacts\": [" + c + R"(, {"position": [1, 0, 0], "normal": [0, 0, 0]}]})"),
             "contacts[1].normal has zero length");
  expect_bad(write("contact_not_object.json", R"({"contacts": [1, 2]})"), "contacts[0]");

  const CliRun no_flag = run("mu0 --json");
  EXPECT_EQ(no_flag.code, 2);
  EXPECT_NE(no_flag.err.find("--contacts"), std::string::npos) << no_flag.err;
  EXPECT_TRUE(no_flag.out.empty());
}

}  // namespace
