// `graspcue features` end to end: the contract's outputs and exit 2 with one line on bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "core/atomic_file.h"
#include "core/image.h"
#include "tests/support/run_binary.h"
#include "tests/vision/synthetic.h"
#include "vision/vision.h"

namespace graspcue::vision {
namespace {

namespace fs = std::filesystem;

// exit code (`code`), stdout, stderr
using CliRun = graspcue::testing::ProcessResult;

CliRun run(const std::string& args) { return graspcue::testing::run_shell("features " + args); }

class FeaturesCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("graspcue_vision_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    const ImageF grey = testing::rendered_like(160, 120, 1);
    Image8 img(160, 120, 1);
    for (size_t i = 0; i < grey.data.size(); ++i) {
      img.data[i] = static_cast<uint8_t>(std::lround(std::clamp(grey.data[i], 0.f, 255.f)));
    }
    image_ = (dir_ / "scene.png").string();
    write_file_atomic(image_, encode_png(img));
    // The same pixels the binary will see, for the expected values.
    planes_ = compute_planes(to_grey(read_image8(image_, "test", 1)), VisionOptions{});
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  void expect_bad(const std::string& args) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
    ASSERT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  }
  fs::path dir_;
  std::string image_;
  ImagePlanes planes_;
};

TEST_F(FeaturesCli, AtPrintsTheSteeredVectorAndMatchFindsItAtStrengthOne) {
  const int sx = planes_.salient()[planes_.salient().size() / 2] % planes_.width();
  const int sy = planes_.salient()[planes_.salient().size() / 2] / planes_.width();
  for (const char* kind : {"edgel", "texel"}) {
    const CliRun r = run("--image " + image_ + " --at " + std::to_string(sx) + "," +
                         std::to_string(sy) + " --kind " + kind + " --json");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("kind"), kind);
    double theta;
    const std::vector<float> want = response_at(planes_, sx, sy, parse_kind(kind, "test"), &theta);
    ASSERT_EQ(j.at("vector").size(), want.size());
    for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(j["vector"][i].get<float>(), want[i]);
    EXPECT_DOUBLE_EQ(j.at("orientation_deg").get<double>(), theta);
    // Round trip: the printed object is a feature that --match reads.
    const std::string f = write(std::string(kind) + ".json", r.out);
    const CliRun m = run("--image " + image_ + " --match " + f + " --json");
    ASSERT_EQ(m.code, 0) << m.err;
    const auto mj = nlohmann::json::parse(m.out);
    EXPECT_NEAR(mj.at("strength").get<double>(), 1.0, 1e-5);
    ASSERT_EQ(mj.at("location").size(), 2u);
    const double mt = mj.at("orientation_deg").get<double>();
    EXPECT_GE(mt, 0.0);
    EXPECT_LT(mt, 360.0);
  }
}

TEST_F(FeaturesCli, MatchReadsASavedCompound) {
  VisionOptions o;
  Rng rng(4, 0, Purpose::kTest, 0);
  int sx, sy;
  Feature f = sample_primitive(planes_, PrimitiveKind::kTexel, rng, o, &sx, &sy);
  const Match anchor = evaluate_at(f, planes_, sx, sy, o);
  f = *expand(*expand(f, anchor, planes_, rng, o), anchor, planes_, rng, o);
  const Match want = evaluate(f, planes_, o);
  const CliRun r =
      run("--image " + image_ + " --match " + write("c.json", f.to_json().dump()) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j.at("strength").get<double>(), want.strength);
  EXPECT_EQ(j.at("location")[0].get<double>(), want.x);
  EXPECT_EQ(j.at("location")[1].get<double>(), want.y);
  EXPECT_DOUBLE_EQ(j.at("orientation_deg").get<double>(), want.orientation_deg);
  // Readable output without --json: one "key: value" line per field.
  const CliRun text = run("--image " + image_ + " --match " + write("c2.json", f.to_json().dump()));
  ASSERT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("strength: "), std::string::npos);
}

TEST_F(FeaturesCli, BadInputIsExitTwoWithOneLine) {
  const std::string good_feature = write("g.json", R"({"kind": "edgel", "vector": [1, 0]})");
  expect_bad("--image " + write("junk.png", "junk") + " --at 1,1 --kind edgel");
  expect_bad("--image " + (dir_ / "missing.png").string() + " --at 1,1 --kind edgel");
  expect_bad("--image " + image_ + " --at 160,5 --kind edgel");
  expect_bad("--image " + image_ + " --at -1,5 --kind edgel");
  expect_bad("--image " + image_ + " --at 5 --kind edgel");
  expect_bad("--image " + image_ + " --at 1.5,2 --kind edgel");
  expect_bad("--image " + image_ + " --at 5,5 --kind corner");
  expect_bad("--image " + image_ + " --at 5,5");
  expect_bad("--image " + image_ + " --match " + write("t.json", "{\"kind\": \"texel\", \"vec"));
  expect_bad("--image " + image_ + " --match " +
             write("v.json", R"({"kind": "texel", "vector": [1, 2]})"));
  expect_bad("--image " + image_ + " --match " + (dir_ / "none.json").string());
  expect_bad("--image " + image_ + " --match " + good_feature + " --at 1,1 --kind edgel");
  expect_bad("--image " + image_);
  expect_bad("--at 1,1 --kind edgel");
}

}  // namespace
}  // namespace graspcue::vision
