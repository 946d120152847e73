// `graspcue dataset` end to end: the dataset reads back with OpenCV, coco.json agrees with the
// masks (boxes, areas, RLE), depth is 16-bit millimetres with the object nearer than the table,
// the manifest's hashes match, labels.csv has one row per image, two runs (different --jobs) give
// identical files, --resume after losing files restores them, and bad input is exit 2.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/object.h"
#include "core/sha256.h"
#include "tests/app/dataset_files.h"
#include "tests/support/run_binary.h"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// exit code (`code`), stdout, stderr
using Proc = graspcue::testing::ProcessResult;

Proc run(const std::string& args) { return graspcue::testing::run_shell(args); }

using graspcue::testing::slurp;

// A fresh temporary folder, removed at the end of the test.
struct TempDir : graspcue::testing::TempDir {
  TempDir() : graspcue::testing::TempDir("graspcue_dataset_") {}
};

// The tiny configuration: 2 objects x 2 scenes, a 96 x 72 image seeing 0.16 m x 0.12 m.
constexpr int kWidth = 96, kHeight = 72;
constexpr double kViewWidthM = 0.16;
const std::string kSets =
    "--set 'scene.objects=[\"box\",\"triangle\"]' --set scene.trials_per_object=2 "
    "--set kind='\"native\"' --set render.spp=2 --set render.width=96 --set render.height=72 "
    "--set render.view_width_m=0.16";

using graspcue::testing::dataset_files;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(slurp(p));
  std::string line;
  while (std::getline(in, line)) rows.push_back(split(line));
  return rows;
}

// Our own decoder of COCO uncompressed RLE (column-major runs starting with background).
cv::Mat decode_rle(const json& seg) {
  const int h = seg["size"][0], w = seg["size"][1];
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  long pos = 0;
  bool fg = false;
  for (const auto& c : seg["counts"]) {
    const long n = c.get<long>();
    for (long k = 0; k < n; ++k, ++pos) {
      if (fg) m.at<uint8_t>(static_cast<int>(pos % h), static_cast<int>(pos / h)) = 255;
    }
    fg = !fg;
  }
  EXPECT_EQ(pos, static_cast<long>(h) * w) << "RLE counts must cover the image";
  return m;
}

TEST(Dataset, ReadsBackAndIsDeterministic) {
  TempDir tmp;
  const fs::path a = tmp.path / "a", b = tmp.path / "b";
  Proc r = run("dataset " + kSets + " --out " + a.string() + " --jobs 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary["images"], 4);
  EXPECT_EQ(summary["out"], a.string());
  EXPECT_TRUE(summary["seconds"].is_number());

  // labels.csv: the columns, one row per image, in image order.
  const auto rows = read_csv(a / "labels.csv");
  ASSERT_EQ(rows.size(), 5u);
  const auto& head = rows[0];
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < head.size(); ++i) col[head[i]] = i;
  for (const char* c :
       {"image_id", "file_name", "object", "pose_x_m", "pose_y_m", "pose_yaw_deg", "fingers",
        "theta_H_deg", "mu0", "probes", "noise", "seed", "g2_theta_H_deg", "g3_theta_H_deg"}) {
    ASSERT_TRUE(col.count(c)) << "labels.csv lacks column " << c;
  }

  const json coco = json::parse(slurp(a / "coco.json"));
  ASSERT_EQ(coco["images"].size(), 4u);
  std::map<int, std::string> category_name;
  for (const auto& c : coco["categories"]) category_name[c["id"]] = c["name"];
  EXPECT_EQ(category_name, (std::map<int, std::string>{{1, "box"}, {2, "triangle"}}));
  std::map<int, json> annotation_of;
  for (const auto& an : coco["annotations"]) {
    EXPECT_EQ(an["iscrowd"], 0);
    EXPECT_GT(an["id"].get<int>(), 0);
    annotation_of[an["image_id"]] = an;
  }

  const graspcue::ObjectPtr box = graspcue::make_builtin_object("box");
  const graspcue::ObjectPtr triangle = graspcue::make_builtin_object("triangle");
  const double px_per_m = kWidth / kViewWidthM;
  int objects_seen[2] = {0, 0};
  for (int i = 0; i < 4; ++i) {
    const auto& row = rows[static_cast<size_t>(i) + 1];
    ASSERT_EQ(row.size(), head.size());
    char stem[16];
    std::snprintf(stem, sizeof stem, "%06d", i);
    EXPECT_EQ(row[col["image_id"]], std::to_string(i));
    EXPECT_EQ(row[col["file_name"]], std::string(stem) + ".png");
    EXPECT_EQ(std::stod(row[col["noise"]]), 4.0);  // the default render.noise
    EXPECT_EQ(row[col["seed"]], "1");
    const std::string object = row[col["object"]];
    ASSERT_TRUE(object == "box" || object == "triangle") << object;
    ++objects_seen[object == "box" ? 0 : 1];
    // grasp.fingers = "choose": both grasps are labelled, the row reports one of them.
    const std::string fingers = row[col["fingers"]];
    ASSERT_TRUE(fingers == "2" || fingers == "3");
    EXPECT_EQ(row[col["theta_H_deg"]], row[col["g" + fingers + "_theta_H_deg"]]);
    for (const char* g : {"g2_theta_H_deg", "g3_theta_H_deg"}) {
      const double t = std::stod(row[col[g]]);
      EXPECT_GE(t, 0.0);
      EXPECT_LT(t, 360.0);
    }
    EXPECT_GE(std::stoi(row[col["probes"]]), 1);

    const std::string name = std::string(stem) + ".png";
    const cv::Mat rgb = cv::imread((a / "images" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat depth = cv::imread((a / "depth" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat mask = cv::imread((a / "masks" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(rgb.empty());
    ASSERT_FALSE(depth.empty());
    ASSERT_FALSE(mask.empty());
    EXPECT_EQ(rgb.type(), CV_8UC3);
    EXPECT_EQ(depth.type(), CV_16UC1);
    EXPECT_EQ(mask.type(), CV_8UC1);
    for (const cv::Mat* m : {&rgb, &depth, &mask}) {
      EXPECT_EQ(m->cols, kWidth);
      EXPECT_EQ(m->rows, kHeight);
    }

    // The mask against coco.json: exact box, area and RLE.
    int x0 = kWidth, y0 = kHeight, x1 = -1, y1 = -1, area = 0;
    double sum_col = 0, sum_row = 0;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        const uint8_t v = mask.at<uint8_t>(y, x);
        ASSERT_TRUE(v == 0 || v == 255);
        if (v == 0) continue;
        ++area;
        sum_col += x;
        sum_row += y;
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
    }
    ASSERT_GT(area, 0) << "the object is in view in every scene of this configuration";
    ASSERT_TRUE(annotation_of.count(i));
    const json& an = annotation_of[i];
    EXPECT_EQ(category_name[an["category_id"]], object);
    EXPECT_EQ(an["bbox"], json({x0, y0, x1 - x0 + 1, y1 - y0 + 1}));
    EXPECT_EQ(an["area"], area);
    EXPECT_EQ(std::stoi(row[col["mask_pixels"]]), area);
    EXPECT_EQ(cv::countNonZero(decode_rle(an["segmentation"]) != mask), 0);

    // The labelled pose is where the mask is: the table point of the mask centroid (1 px
    // tolerance for the perspective of the top face and the pixel grid).
    const double u = kWidth / 2.0 + std::stod(row[col["pose_x_m"]]) * px_per_m;
    const double v = kHeight / 2.0 - std::stod(row[col["pose_y_m"]]) * px_per_m;
    EXPECT_NEAR(sum_col / area + 0.5, u, 1.5);
    EXPECT_NEAR(sum_row / area + 0.5, v, 1.5);

    // Depth: millimetres along the optical axis; the table 1 m below the camera, the object's top
    // face (its height above the table) nearer.
    const double height_mm = 1000.0 * (object == "box" ? box : triangle)->height();
    int min_object_depth = 65535;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        const int d = depth.at<uint16_t>(y, x);
        if (mask.at<uint8_t>(y, x)) {
          EXPECT_LE(d, 1000);
          min_object_depth = std::min(min_object_depth, d);
        } else {
          EXPECT_NEAR(d, 1000, 1) << "table pixel " << x << "," << y;
        }
      }
    }
    EXPECT_NEAR(min_object_depth, 1000.0 - height_mm, 1.0);
  }
  EXPECT_EQ(objects_seen[0], 2);
  EXPECT_EQ(objects_seen[1], 2);

  // The manifest: every dataset file with its SHA-256, and the depth scale.
  const json manifest = json::parse(slurp(a / "manifest.json"));
  EXPECT_EQ(manifest["schema"], 2);
  EXPECT_EQ(manifest["seed"], 1);
  EXPECT_EQ(manifest["depth"]["scale_m_per_unit"], 0.001);
  EXPECT_NE(manifest["config"].get<std::string>().find("trials_per_object = 2"), std::string::npos);
  const auto files = dataset_files(a);
  // Per image: images/, depth/, masks/, instances/ and BOP's rgb/, depth/, mask/, mask_visib/ (one
  // instance); labels.csv, coco.json; BOP's three scene files, camera.json, two models and
  // models_info.json.
  EXPECT_EQ(files.size(), 4u * 8u + 2u + 3u + 1u + 2u + 1u);
  ASSERT_EQ(manifest["files"].size(), files.size());
  for (const auto& [rel, bytes] : files) {
    ASSERT_TRUE(manifest["files"].contains(rel)) << rel;
    EXPECT_EQ(manifest["files"][rel], graspcue::sha256_hex(bytes)) << rel;
  }

  // Same configuration, other --jobs: byte-identical files.
  Proc r2 = run("dataset " + kSets + " --out " + b.string() + " --jobs 1");
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(dataset_files(b), files);
  const json manifest_b = json::parse(slurp(b / "manifest.json"));
  EXPECT_EQ(manifest_b["files"], manifest["files"]);
}

TEST(Dataset, ResumeRestoresLostFilesAndRefusesOtherConfigs) {
  TempDir tmp;
  const fs::path a = tmp.path / "a";
  ASSERT_EQ(run("dataset " + kSets + " --out " + a.string()).code, 0);
  const auto before = dataset_files(a);

  // Lose an image, a mask, the marker of a third image (as if killed before its marker was
  // written), labels.csv and BOP files; a torn marker must not be trusted either.
  fs::remove(a / "images" / "000001.png");
  fs::remove(a / "masks" / "000002.png");
  fs::remove(a / ".graspcue" / "done" / "000003.json");
  fs::remove(a / "labels.csv");
  // BOP files: a per-image mask and files assembled at the end.
  fs::remove(a / "bop" / "train_pbr" / "000000" / "mask" / "000001_000000.png");
  fs::remove(a / "bop" / "train_pbr" / "000000" / "scene_gt_info.json");
  fs::remove(a / "bop" / "models" / "models_info.json");
  { std::ofstream(a / ".graspcue" / "done" / "000000.json", std::ios::trunc) << "{\"schema\":2,"; }
  // A temporary file a killed write_file_atomic left behind is cleaned up.
  { std::ofstream(a / "images" / ".000001.png.tmp.Ab3dEf") << "half"; }
  Proc r = run("dataset " + kSets + " --out " + a.string() + " --resume --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json s = json::parse(r.out);
  EXPECT_EQ(s["images"], 4);
  EXPECT_EQ(s["written"], 4);  // 000000 (torn marker), 1, 2 (missing files) and 3 (no marker)
  EXPECT_EQ(dataset_files(a), before);

  // Nothing lost: a resume keeps every image.
  Proc r2 = run("dataset " + kSets + " --out " + a.string() + " --resume --json");
  ASSERT_EQ(r2.code, 0) << r2.err;
  EXPECT_EQ(json::parse(r2.out)["resumed"], 4);
  EXPECT_EQ(dataset_files(a), before);

  // Another configuration into the same folder: refused, nothing changed.
  for (const char* resume : {"", " --resume"}) {
    Proc bad = run("dataset " + kSets + " --set seed=2 --out " + a.string() + resume);
    EXPECT_EQ(bad.code, 2) << bad.err;
    EXPECT_NE(bad.err.find("--out"), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("another configuration"), std::string::npos) << bad.err;
  }
  EXPECT_EQ(dataset_files(a), before);
}

TEST(Dataset, FixedFingerCountAndBadInput) {
  TempDir tmp;
  const fs::path a = tmp.path / "a";
  Proc r =
      run("dataset --set 'scene.objects=[\"cube\"]' --set scene.trials_per_object=1 "
          "--set kind='\"native\"' --set render.spp=1 --set render.width=64 "
          "--set render.height=48 --set grasp.fingers=3 --out " +
          a.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv(a / "labels.csv");
  ASSERT_EQ(rows.size(), 2u);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < rows[0].size(); ++i) col[rows[0][i]] = i;
  EXPECT_EQ(rows[1][col["fingers"]], "3");
  EXPECT_EQ(rows[1][col["g2_theta_H_deg"]], "");
  EXPECT_EQ(rows[1][col["theta_H_deg"]], rows[1][col["g3_theta_H_deg"]]);

  auto expect_bad = [](const Proc& p, const std::string& names) {
    EXPECT_EQ(p.code, 2) << p.err;
    EXPECT_NE(p.err.find(names), std::string::npos) << p.err;
    EXPECT_EQ(std::count(p.err.begin(), p.err.end(), '\n'), 1) << p.err;
    EXPECT_TRUE(p.out.empty());
  };
  expect_bad(run("dataset --set render.spp=0 --out " + (tmp.path / "x").string()), "render.spp");
  expect_bad(run("dataset --set nosuch.key=1 --out " + (tmp.path / "x").string()), "nosuch.key");
  expect_bad(run("dataset " + (tmp.path / "missing.toml").string() + " --out " +
                 (tmp.path / "x").string()),
             "missing.toml");
  { std::ofstream(tmp.path / "afile") << "x"; }
  expect_bad(run("dataset " + kSets + " --out " + (tmp.path / "afile").string()), "--out");
  expect_bad(run("dataset " + kSets + " --out /proc/graspcue_no_such_dir"), "--out");
  expect_bad(run("dataset " + kSets + " --jobs -1 --out " + (tmp.path / "x").string()), "--jobs");
  EXPECT_FALSE(fs::exists(tmp.path / "x"));
}

}  // namespace
