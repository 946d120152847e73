// Runs the graspcue binary: --help, --version, config show, and the exit-code conventions.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/run_binary.h"

namespace {
namespace fs = std::filesystem;

// exit code (`code`), stdout, stderr
using Proc = graspcue::testing::ProcessResult;

Proc run(const std::string& args) { return graspcue::testing::run_shell(args); }

int lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(Cli, HelpAndVersion) {
  Proc h = run("--help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("config"), std::string::npos);
  Proc v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("graspcue ", 0), 0u) << v.out;
  EXPECT_EQ(run("config show --help").code, 0);
}

TEST(Cli, ConfigShowPrintsResolvedToml) {
  Proc r = run("config show --set seed=7 --set 'scene.objects=[\"cube\"]'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("seed = 7\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("objects = [\"cube\"]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("[scene]"), std::string::npos);
  // Same command twice: same bytes.
  EXPECT_EQ(run("config show --set seed=7").out, run("config show --set seed=7").out);
}

TEST(Cli, ConfigShowOfAFileRoundTrips) {
  const fs::path f =
      fs::temp_directory_path() / ("graspcue_cfg_" + std::to_string(::getpid()) + ".toml");
  Proc first = run("config show --set seed=3");
  { std::ofstream(f) << first.out; }
  Proc second = run("config show " + f.string());
  EXPECT_EQ(second.code, 0) << second.err;
  EXPECT_EQ(second.out, first.out);
  fs::remove(f);
}

TEST(Cli, BadInputIsExitTwoWithOneLine) {
  const fs::path f =
      fs::temp_directory_path() / ("graspcue_bad_" + std::to_string(::getpid()) + ".toml");
  { std::ofstream(f) << "seed = 1\n[scene\n"; }
  struct Case {
    std::string args, needle;
  };
  for (const Case& c :
       {Case{"config show --set no.such.key=1", "no.such.key"},
        Case{"config show --set scene.trials_per_object=-1", "scene.trials_per_object"},
        Case{"config show " + f.string(), f.string() + ":2:"},
        Case{"config show /no/such/file.toml", "/no/such/file.toml"},
        Case{"config show --set seed=x", "--set seed"}, Case{"--no-such-flag", "no-such-flag"},
        Case{"no-such-command", "no-such-command"}}) {
    Proc r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c.args;
  }
  fs::remove(f);
}

}  // namespace
