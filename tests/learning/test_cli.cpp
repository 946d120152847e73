// The fit-mixture and ks commands as a user runs them (GRASPCUE_BINARY): output shape and values
// on known inputs, and exit 2 with one line naming the file and line on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/run_binary.h"

namespace {

namespace fs = std::filesystem;

// exit code (`code`), stdout, stderr
using CmdResult = graspcue::testing::ProcessResult;

fs::path tmp_dir() {
  static const fs::path dir = [] {
    fs::path d =
        fs::temp_directory_path() / ("graspcue-learning-cli-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = tmp_dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

CmdResult run(const std::string& args) { return graspcue::testing::run_shell(args); }

void expect_bad(const std::string& args, const std::string& must_mention) {
  const CmdResult r = run(args + " --json");
  EXPECT_EQ(r.code, 2) << args;
  EXPECT_TRUE(r.out.empty()) << args;
  EXPECT_NE(r.err.find(must_mention), std::string::npos) << args << " -> " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(CliFitMixture, TwoModesAcrossZero) {
  std::string text = "angle_deg\n";
  // Deterministic two-mode data: 355 +- 3 and 175 +- 3 (spread evenly).
  for (int i = 0; i < 42; ++i) text += std::to_string(355 + (i % 7) - 3) + "\n";
  for (int i = 0; i < 42; ++i) text += std::to_string(175 + (i % 7) - 3) + "\n";
  const CmdResult r = run("fit-mixture --input " + write("two.csv", text) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["k"], 2);
  ASSERT_EQ(j["components"].size(), 2u);
  EXPECT_NEAR(j["components"][0]["mu_deg"].get<double>(), 175.0, 1e-3);
  EXPECT_NEAR(j["components"][1]["mu_deg"].get<double>(), 355.0, 1e-3);
  EXPECT_NEAR(j["components"][0]["p"].get<double>(), 0.5, 1e-6);
  EXPECT_TRUE(j.contains("loglik") && j.contains("icl"));
  ASSERT_GE(j["candidates"].size(), 2u);
  EXPECT_EQ(j["candidates"][0]["k"], 1);
  for (const auto& c : j["candidates"]) EXPECT_LE(c["icl"].get<double>(), j["icl"].get<double>());
  // --kmax 1 forces a single component.
  const CmdResult one = run("fit-mixture --input " + write("two.csv", text) + " --kmax 1 --json");
  ASSERT_EQ(one.code, 0);
  EXPECT_EQ(nlohmann::json::parse(one.out)["k"], 1);
}

TEST(CliFitMixture, BadInput) {
  expect_bad("fit-mixture --input " + write("empty.csv", ""), "empty.csv");
  expect_bad("fit-mixture --input " + write("header.csv", "angle\n"), "header.csv");
  expect_bad("fit-mixture --input " + write("word.csv", "1\n2\nabc\n"), "word.csv:3");
  expect_bad("fit-mixture --input " + write("nan.csv", "1\nnan\n"), "nan.csv:2");
  expect_bad("fit-mixture --input " + write("inf.csv", "angle\n-inf\n"), "inf.csv:2");
  expect_bad("fit-mixture --input " + write("cols.csv", "1,2\n"), "cols.csv:1");
  expect_bad("fit-mixture --input " + (tmp_dir() / "missing.csv").string(), "missing.csv");
  const std::string ok = write("ok.csv", "10\n20\n30\n");
  expect_bad("fit-mixture --input " + ok + " --kmax 0", "--kmax");
  expect_bad("fit-mixture --input " + ok + " --kmax 1000000", "--kmax");
  expect_bad("fit-mixture --input " + ok + " --kmax x", "--kmax");
}

TEST(CliKs, KnownAnswer) {
  // correct {0.5, 0.9}, false {0.2, 0.5, 0.6}: D = 1/2 at t = 0.6 (worked in test_ks.cpp).
  const std::string p = write("ks.csv", "strength,correct\n0.5,1\n0.9,1\n0.2,0\n0.5,0\n0.6,0\n");
  const CmdResult r = run("ks --input " + p + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["threshold"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["distance"].get<double>(), 0.5);
  EXPECT_EQ(j["n_correct"], 2);
  EXPECT_EQ(j["n_false"], 3);
  // One class only: distance 0 and a null threshold.
  const CmdResult e = run("ks --input " + write("one.csv", "0.5,1\n0.7,1\n") + " --json");
  ASSERT_EQ(e.code, 0);
  const auto je = nlohmann::json::parse(e.out);
  EXPECT_TRUE(je["threshold"].is_null());
  EXPECT_EQ(je["distance"].get<double>(), 0.0);
  EXPECT_EQ(je["n_false"], 0);
}

TEST(CliKs, BadInput) {
  expect_bad("ks --input " + write("k0.csv", ""), "k0.csv");
  expect_bad("ks --input " + write("k1.csv", "strength,correct\nx,1\n"), "k1.csv:2");
  expect_bad("ks --input " + write("k2.csv", "0.5,2\n"), "k2.csv:1");
  expect_bad("ks --input " + write("k3.csv", "0.5,1\n0.5\n"), "k3.csv:2");
  expect_bad("ks --input " + write("k4.csv", "0.5,1,0\n"), "k4.csv:1");
  expect_bad("ks --input " + write("k5.csv", "0.5,1\nnan,0\n"), "k5.csv:2");
  expect_bad("ks --input " + write("k6.csv", "0.5,true\n"), "k6.csv:1");
  expect_bad("ks --input " + (tmp_dir() / "nope.csv").string(), "nope.csv");
}

}  // namespace
