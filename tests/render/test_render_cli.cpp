// `graspcue render`: the contract's JSON, outputs that match it, and every bad input ending with
// exit 2, one line on stderr and no file written.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/atomic_file.h"
#include "core/image.h"
#include "core/sha256.h"
#include "tests/support/run_binary.h"

namespace {
namespace fs = std::filesystem;

// exit code (`code`), stdout, stderr
using Proc = graspcue::testing::ProcessResult;

Proc run(const std::string& args) { return graspcue::testing::run_shell("render " + args); }

class RenderCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("graspcue_render_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string path(const std::string& name) const { return (dir / name).string(); }
  fs::path dir;
};

TEST_F(RenderCli, WritesImageDepthMaskAndContractJson) {
  const Proc r =
      run("--object triangle --pose 0.01,-0.02,15 --spp 2 --width 160 --height 120 "
          "--noise 3 --seed 9 --threads 2 --out " +
          path("i.png") + " --depth " + path("d.png") + " --mask " + path("m.png") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"width", "height", "spp", "noise", "seed", "sha256", "seconds"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["width"], 160);
  EXPECT_EQ(j["height"], 120);
  EXPECT_EQ(j["spp"], 2);
  EXPECT_EQ(j["noise"], 3.0);
  EXPECT_EQ(j["seed"], 9);
  EXPECT_EQ(j["sha256"], graspcue::sha256_hex(graspcue::read_file(path("i.png"), "test")));
  const auto img = graspcue::read_image8(path("i.png"), "test", 3);
  EXPECT_EQ(img.width, 160);
  EXPECT_EQ(img.height, 120);
  const auto depth = graspcue::read_image16(path("d.png"), "test");
  EXPECT_EQ(depth.at(0, 0), 1000);  // table corner: 1 m along the axis
  const auto mask = graspcue::read_image8(path("m.png"), "test", 1);
  int on = 0;
  for (uint8_t v : mask.data) {
    EXPECT_TRUE(v == 0 || v == 255);
    on += v == 255;
  }
  EXPECT_GT(on, 0);
  // One thread: the same bytes.
  const Proc r1 =
      run("--object triangle --pose 0.01,-0.02,15 --spp 2 --width 160 --height 120 "
          "--noise 3 --seed 9 --threads 1 --out " +
          path("i1.png") + " --json");
  ASSERT_EQ(r1.code, 0) << r1.err;
  EXPECT_EQ(nlohmann::json::parse(r1.out)["sha256"], j["sha256"]);
}

// The grey difference of two images over the pixels far from a box at the origin (> 40 px beyond
// its silhouette's bounding box, as in test_render_determinism.cpp): mean and standard deviation.
struct DiffStats {
  double mean = 0, stddev = 0, max_abs = 0;
  size_t n = 0;
};
DiffStats far_from_box(const std::string& a_png, const std::string& b_png) {
  const graspcue::ImageF a = graspcue::to_grey(graspcue::read_image8(a_png, "test", 3));
  const graspcue::ImageF b = graspcue::to_grey(graspcue::read_image8(b_png, "test", 3));
  double s = 0, s2 = 0;
  DiffStats d;
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      if (std::abs(x - 159.5) < 42 + 40 && std::abs(y - 119.5) < 26 + 40) continue;
      const double v = a.at(x, y) - b.at(x, y);
      s += v;
      s2 += v * v;
      d.max_abs = std::max(d.max_abs, std::abs(v));
      ++d.n;
    }
  }
  d.mean = s / d.n;
  d.stddev = std::sqrt(std::max(0.0, s2 / d.n - d.mean * d.mean));
  return d;
}

// --empty-table is a second exposure (docs/rendering.md, "Determinism"): the same table without the
// object, with path samples and sensor noise of its own. Noise-free, the table far from the object
// agrees with the scene image up to the path tracer's own sampling noise; at --noise 8 the two
// images differ there like two independent read-noise draws: std(difference) = sqrt(2) x 8 on top
// of the sampling noise (which adds in quadrature). Had the exposure reused the scene's noise the
// spread would stay at the noise-free one.
TEST_F(RenderCli, EmptyTableIsASecondExposureWithNoiseOfItsOwn) {
  const std::string common = "--object box --pose 0,0,0 --seed 5 --threads 2 ";
  const auto render = [&](const std::string& args, const std::string& out) {
    const Proc r = run(common + args + " --out " + path(out) + " --json");
    EXPECT_EQ(r.code, 0) << args << ": " << r.err;
    return r.code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
  };
  render("--noise 0", "scene0.png");
  const auto j = render("--noise 0 --empty-table --mask " + path("mask0.png"), "empty0.png");
  EXPECT_EQ(j["empty_table"], true);
  render("--noise 8", "scene8.png");
  render("--noise 8 --empty-table", "empty8.png");
  ASSERT_FALSE(HasFailure());
  // No object in the empty-table exposure.
  for (uint8_t v : graspcue::read_image8(path("mask0.png"), "test", 1).data) ASSERT_EQ(v, 0);

  const DiffStats clean = far_from_box(path("scene0.png"), path("empty0.png"));
  const DiffStats noisy = far_from_box(path("scene8.png"), path("empty8.png"));
  std::printf("far from the box: noise 0 diff mean %.3f std %.3f max %.1f; noise 8 std %.3f\n",
              clean.mean, clean.stddev, clean.max_abs, noisy.stddev);
  ASSERT_GT(clean.n, 10000u);
  // Noise-free: close agreement (only the path tracer's sampling noise, a grey level or two) ...
  EXPECT_LT(std::abs(clean.mean), 0.3);
  EXPECT_LT(clean.stddev, 3.0);
  // ... but not the very same samples: an exposure of its own.
  EXPECT_GT(clean.stddev, 0.05);
  // Two independent draws of 8 grey levels, plus the sampling noise, within 8%.
  const double expected = std::sqrt(2.0 * 8.0 * 8.0 + clean.stddev * clean.stddev);
  EXPECT_NEAR(noisy.stddev, expected, 0.08 * expected);
  EXPECT_LT(std::abs(noisy.mean), 0.5);
}

TEST_F(RenderCli, BadInputExitsTwoWithOneLineAndNoFile) {
  // Each case is complete (CLI11 would reject a repeated option for the wrong reason).
  const std::string small = " --spp 1 --width 32 --height 24";
  const std::string ok = "--object box" + small + " ";
  const std::string missing_dir = path("no/such/folder/x.png");
  const std::string cases[] = {
      "--object box --width 0 --height 24 --spp 1",
      "--object box --width 100000 --height 24 --spp 1",
      "--object box --width 32 --height 0 --spp 1",
      "--object box --width 32 --height -5 --spp 1",
      "--object box --width 32 --height 24 --spp 0",
      "--object box --width 32 --height 24 --spp 100000",
      "--object box --width 4096 --height 4096 --spp 4096",
      "--object box" + small + " --noise -1",
      "--object box" + small + " --noise nan",
      "--object box" + small + " --noise 1e9",
      "--object box" + small + " --threads -1",
      "--object nosuchthing" + small,
      "--object " + path("missing.obj") + small,
      "--object box" + small + " --pose 1,2",
      "--object box" + small + " --pose a,b,c",
      "--object box" + small + " --pose 0,0,inf",
      "--object box" + small + " --pose 5,0,0",
      "--object box" + small + " --up x",
      "--object box" + small + " --scale 0",
      "--object box" + small + " --scale -1",
      "--object box" + small + " --seed -3",
      "--object box" + small + " --seed 12abc",
      "--object box" + small + " --empty-table --noise -1",
      "--object nosuchthing" + small + " --empty-table",
  };
  for (const auto& c : cases) {
    const std::string out = path("out.png");
    const Proc r = run(c + " --out " + out + " --depth " + path("d.png"));
    EXPECT_EQ(r.code, 2) << c << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << c;
    EXPECT_FALSE(fs::exists(out)) << c;
    EXPECT_FALSE(fs::exists(path("d.png"))) << c;
    fs::remove(out);  // so one failure does not cascade into the next cases
    fs::remove(path("d.png"));
  }
  // Unwritable outputs: no output of any kind is written (the image is not written either).
  const std::string outs[] = {
      "--out " + missing_dir,
      "--out " + path("i.png") + " --depth " + missing_dir,
      "--out " + path("i.png") + " --mask " + missing_dir,
      "--out " + dir.string(),  // a folder
      "--out " + path("i.png") + " --mask " + path("i.png"),
  };
  for (const auto& c : outs) {
    const Proc r = run(ok + c);
    EXPECT_EQ(r.code, 2) << c << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c << ": " << r.err;
    EXPECT_FALSE(fs::exists(path("i.png"))) << c;
    fs::remove(path("i.png"));
  }
  EXPECT_EQ(run(ok).code, 2);                        // --out is required
  EXPECT_EQ(run("--out " + path("i.png")).code, 2);  // --object is required
  EXPECT_TRUE(fs::is_empty(dir));                    // not even temporary files were left behind
}

}  // namespace
