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
    EXPECT_EQ(j.at("salient"), true);
    EXPECT_EQ(j.at("nearest_salient"), nlohmann::json::array({sx, sy}));
    EXPECT_TRUE(r.err.empty()) << r.err;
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

// A flat image with one vertical edge (grey 50 left of column 80, 125 on it, 200 right of it):
// the gradient peaks on column 80, and the border rows are never salient, so exactly the pixels
// (80, 1..h-2) are salient and the nearest salient pixel to (x, y) is (80, clamp(y, 1, h-2)).
TEST_F(FeaturesCli, AtAPixelThatIsNotSalientWarnsAndNamesTheNearestSalientPixel) {
  const int w = 160, h = 120;
  Image8 edge(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      edge.data[static_cast<size_t>(y) * w + x] = x < 80 ? 50 : (x == 80 ? 125 : 200);
  const std::string path = (dir_ / "edge.png").string();
  write_file_atomic(path, encode_png(edge));
  // The premise of the expected answers below.
  const ImagePlanes planes = compute_planes(to_grey(read_image8(path, "test", 1)), VisionOptions{});
  ASSERT_EQ(planes.salient().size(), static_cast<size_t>(h - 2));
  for (int i : planes.salient()) ASSERT_EQ(i % w, 80) << "salient pixel off the edge: " << i;

  struct Case {
    int x, y, nx, ny;
  };
  for (const Case c :
       {Case{20, 60, 80, 60}, Case{76, 33, 80, 33}, Case{150, 0, 80, 1}, Case{0, 119, 80, 118}}) {
    const std::string at = std::to_string(c.x) + "," + std::to_string(c.y);
    const CliRun r = run("--image " + path + " --at " + at + " --kind texel --json");
    ASSERT_EQ(r.code, 0) << at << ": " << r.err;  // a warning, not bad input
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("salient"), false) << at;
    EXPECT_EQ(j.at("nearest_salient"), nlohmann::json::array({c.nx, c.ny})) << at;
    // One warning line that names the pixel and the nearest salient pixel.
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("(" + std::to_string(c.x) + ", " + std::to_string(c.y) + ")"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("(" + std::to_string(c.nx) + ", " + std::to_string(c.ny) + ")"),
              std::string::npos)
        << r.err;
    // The warning's claim: matched on its own image, the feature stays below strength 1.
    const std::string f =
        write("off_" + std::to_string(c.x) + "_" + std::to_string(c.y) + ".json", r.out);
    const CliRun m = run("--image " + path + " --match " + f + " --json");
    ASSERT_EQ(m.code, 0) << m.err;
    EXPECT_LT(nlohmann::json::parse(m.out).at("strength").get<double>(), 0.999) << at;
  }

  // On the edge: salient, its own nearest salient pixel, no warning, and strength 1.
  const CliRun on = run("--image " + path + " --at 80,60 --kind texel --json");
  ASSERT_EQ(on.code, 0) << on.err;
  EXPECT_TRUE(on.err.empty()) << on.err;
  const auto oj = nlohmann::json::parse(on.out);
  EXPECT_EQ(oj.at("salient"), true);
  EXPECT_EQ(oj.at("nearest_salient"), nlohmann::json::array({80, 60}));
  const CliRun om = run("--image " + path + " --match " + write("on.json", on.out) + " --json");
  ASSERT_EQ(om.code, 0) << om.err;
  EXPECT_NEAR(nlohmann::json::parse(om.out).at("strength").get<double>(), 1.0, 1e-5);

  // Readable output carries the same two fields.
  const CliRun text = run("--image " + path + " --at 20,60 --kind edgel");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_NE(text.out.find("salient: false"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("nearest_salient: [80,60]"), std::string::npos) << text.out;
}

// A flat image has no salient pixel: nearest_salient is null and the warning says so.
TEST_F(FeaturesCli, AtOnAnImageWithoutSalientPixelsSaysSo) {
  const std::string path = (dir_ / "flat.png").string();
  write_file_atomic(path, encode_png(Image8(64, 48, 1, 90)));
  const CliRun r = run("--image " + path + " --at 10,10 --kind edgel --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("salient"), false);
  EXPECT_TRUE(j.at("nearest_salient").is_null());
  EXPECT_NE(r.err.find("no salient pixel"), std::string::npos) << r.err;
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
  // --model: not a model, a model with a wrong schema, no or a wrong finger count, mixed modes.
  expect_bad("--image " + image_ + " --model " + write("m.json", "{\"models\": ["));
  expect_bad("--image " + image_ + " --model " + write("s.json", "{\"schema\": \"other\"}") +
             " --fingers 2");
  expect_bad("--image " + image_ + " --model " + (dir_ / "none.json").string() + " --fingers 2");
  expect_bad("--image " + image_ + " --model " + good_feature);
  expect_bad("--image " + image_ + " --model " + good_feature + " --fingers 4");
  // A model whose stored options are of the wrong type or out of range: the model runs with
  // them, so they are checked like a config (the line names the field).
  for (const char* options : {R"({"kappa_min": "x"})", R"({"kappa_min": 600, "kappa_max": 500})",
                              R"({"recommend": "everything"})"}) {
    const std::string m =
        write("o.json", std::string(R"({"schema": "graspcue-learner", )") +
                            R"("version": 1, "options": )" + options + R"(, "models": []})");
    const CliRun r = run("--image " + image_ + " --model " + m + " --fingers 2");
    EXPECT_EQ(r.code, 2) << options;
    EXPECT_NE(r.err.find("options."), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  }
  expect_bad("--image " + image_ + " --match " + good_feature + " --fingers 2");
  // --empty: only with --model, readable, the image's size.
  expect_bad("--image " + image_ + " --match " + good_feature + " --empty " + image_);
  expect_bad("--image " + image_ + " --model " + good_feature + " --fingers 2 --empty " +
             (dir_ / "none.png").string());
  expect_bad("--image " + image_ + " --model " + good_feature + " --fingers 2 --match " +
             good_feature);
}

}  // namespace
}  // namespace graspcue::vision
