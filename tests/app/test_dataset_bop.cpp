// `graspcue dataset` in the BOP format, checked against projection geometry written here: the
// models (PLY) posed by scene_gt.json's cam_R_m2c / cam_t_m2c and projected with
// scene_camera.json's cam_K land on the full masks, and an independent ray cast of the posed model
// gives the depth image within 1 mm where the instance is visible; with the straight-down camera
// and with tilted, turned cameras. Also: visible masks inside full masks, the instance-id mask =
// the union of the visible masks, scene_gt_info.json's counts and boxes, the camera extrinsics,
// byte-identical output for --jobs 1 and 2 and after an interrupted run, and bad input.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/angles.h"
#include "tests/app/dataset_files.h"
#include "tests/support/run_binary.h"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using Proc = graspcue::testing::ProcessResult;
using V3 = std::array<double, 3>;

using graspcue::kPi;

Proc run(const std::string& args) { return graspcue::testing::run_shell(args); }

using graspcue::testing::slurp;

// A fresh temporary folder, removed at the end of the test.
struct TempDir : graspcue::testing::TempDir {
  TempDir() : graspcue::testing::TempDir("graspcue_bop_") {}
};

// 160 x 120 pixels over 0.12 m (0.75 mm pixels): the objects are 60-110 pixels across, so the
// half-pixel band at their outline, where a surface point's pixel centre may fall just outside
// the silhouette, holds well under 1% of the surface samples.
const std::string kSets =
    "--set 'scene.objects=[\"box\",\"triangle\",\"cylinder\"]' --set scene.trials_per_object=1 "
    "--set kind='\"native\"' --set grasp.fingers=2 --set render.spp=1 --set render.width=160 "
    "--set render.height=120 --set render.view_width_m=0.12";
const std::string kTilted =
    " --set dataset.camera_tilt_min_deg=20 --set dataset.camera_tilt_max_deg=45"
    " --set dataset.camera_yaw_min_deg=-180 --set dataset.camera_yaw_max_deg=180";

using graspcue::testing::dataset_files;

// Our ASCII PLY reader: vertices (x y z nx ny nz) and triangles.
struct Model {
  std::vector<V3> points, normals;
  std::vector<std::array<int, 3>> faces;
};
Model read_ply(const fs::path& p) {
  std::istringstream in(slurp(p));
  std::string line, word;
  size_t n_vertices = 0, n_faces = 0;
  int properties = 0;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    ls >> word;
    if (word == "element") {
      ls >> word;
      (word == "vertex" ? n_vertices : n_faces) = 0;
      size_t n;
      ls >> n;
      (word == "vertex" ? n_vertices : n_faces) = n;
    } else if (word == "property" && n_faces == 0) {
      ++properties;
    }
  }
  EXPECT_EQ(properties, 6) << "x y z nx ny nz";
  Model m;
  for (size_t i = 0; i < n_vertices; ++i) {
    V3 x, n;
    in >> x[0] >> x[1] >> x[2] >> n[0] >> n[1] >> n[2];
    m.points.push_back(x);
    m.normals.push_back(n);
  }
  for (size_t i = 0; i < n_faces; ++i) {
    int k;
    std::array<int, 3> f;
    in >> k >> f[0] >> f[1] >> f[2];
    EXPECT_EQ(k, 3);
    m.faces.push_back(f);
  }
  return m;
}

V3 apply(const json& r, const json& t, const V3& p) {
  V3 q;
  for (int i = 0; i < 3; ++i) {
    q[i] = r[3 * i].get<double>() * p[0] + r[3 * i + 1].get<double>() * p[1] +
           r[3 * i + 2].get<double>() * p[2] + (t.is_null() ? 0.0 : t[i].get<double>());
  }
  return q;
}
V3 sub(V3 a, V3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 cross(V3 a, V3 b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(V3 a, V3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Moller-Trumbore: the distance along d from the origin to the nearest triangle, or -1.
double cast(const std::vector<std::array<V3, 3>>& tris, V3 d) {
  double best = -1;
  for (const auto& t : tris) {
    const V3 e1 = sub(t[1], t[0]), e2 = sub(t[2], t[0]);
    const V3 p = cross(d, e2);
    const double det = dot(e1, p);
    if (std::fabs(det) < 1e-12) continue;
    const V3 s = sub({0, 0, 0}, t[0]);
    const double u = dot(s, p) / det;
    if (u < 0 || u > 1) continue;
    const V3 q = cross(s, e1);
    const double v = dot(d, q) / det;
    if (v < 0 || u + v > 1) continue;
    const double dist = dot(e2, q) / det;
    if (dist > 0 && (best < 0 || dist < best)) best = dist;
  }
  return best;
}

cv::Mat read_png(const fs::path& p) {
  cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(m.empty()) << p;
  return m;
}

// What a dataset of check_bop_geometry() should hold: its image size and view, the instances per
// image, and whether its cameras are tilted by 20 to 45 degrees.
struct Expected {
  int width = 160, height = 120;
  double view_width_m = 0.12;
  size_t instances = 1;
  bool tilted = false;
};

// Every check of one BOP dataset of three images against the geometry.
void check_bop_geometry(const fs::path& dir, const Expected& expected) {
  const bool tilted = expected.tilted;
  const fs::path scene = dir / "bop" / "train_pbr" / "000000";
  const json cameras = json::parse(slurp(scene / "scene_camera.json"));
  const json gts = json::parse(slurp(scene / "scene_gt.json"));
  const json infos = json::parse(slurp(scene / "scene_gt_info.json"));
  ASSERT_EQ(cameras.size(), 3u);
  ASSERT_EQ(gts.size(), 3u);
  ASSERT_EQ(infos.size(), 3u);
  const int width = expected.width, height = expected.height;
  const double f_expected = width * 1.0 / expected.view_width_m;  // camera 1 m up
  for (int image = 0; image < 3; ++image) {
    const std::string id = std::to_string(image);
    char stem[16];
    std::snprintf(stem, sizeof stem, "%06d", image);
    const json& cam = cameras[id];
    const json& K = cam["cam_K"];
    EXPECT_NEAR(K[0].get<double>(), f_expected, 1e-9);
    EXPECT_NEAR(K[4].get<double>(), f_expected, 1e-9);
    EXPECT_EQ(K[2].get<double>(), 0.5 * width);
    EXPECT_EQ(K[5].get<double>(), 0.5 * height);
    EXPECT_EQ(cam["depth_scale"].get<double>(), 1.0);
    const double fx = K[0], fy = K[4], cx = K[2], cy = K[5];
    // The camera centre c = -R^T t: 1 m from the table origin, tilted as configured.
    const json& rw = cam["cam_R_w2c"];
    const json& tw = cam["cam_t_w2c"];
    V3 centre{};
    for (int k = 0; k < 3; ++k) {
      for (int i = 0; i < 3; ++i) centre[k] -= rw[3 * i + k].get<double>() * tw[i].get<double>();
    }
    EXPECT_NEAR(std::sqrt(dot(centre, centre)), 1000.0, 1e-6);
    const double tilt = std::acos(centre[2] / 1000.0) * 180.0 / kPi;
    if (tilted) {
      EXPECT_GE(tilt, 20.0 - 1e-9) << image;
      EXPECT_LE(tilt, 45.0 + 1e-9) << image;
    } else {
      EXPECT_NEAR(tilt, 0.0, 1e-9) << image;
    }

    const cv::Mat depth = read_png(scene / "depth" / (std::string(stem) + ".png"));
    const cv::Mat ids = read_png(dir / "instances" / (std::string(stem) + ".png"));
    ASSERT_EQ(depth.type(), CV_16UC1);
    ASSERT_EQ(ids.type(), CV_16UC1);
    cv::Mat union_of_visible(height, width, CV_16UC1, cv::Scalar(0));
    ASSERT_EQ(gts[id].size(), expected.instances);
    ASSERT_EQ(infos[id].size(), expected.instances);
    for (size_t k = 0; k < gts[id].size(); ++k) {
      const json& gt = gts[id][k];
      const json& info = infos[id][k];
      char name[40];
      std::snprintf(name, sizeof name, "%06d_%06zu.png", image, k);
      const cv::Mat full = read_png(scene / "mask" / name);
      const cv::Mat visib = read_png(scene / "mask_visib" / name);
      ASSERT_EQ(full.type(), CV_8UC1);
      char model_name[32];
      std::snprintf(model_name, sizeof model_name, "obj_%06d.ply", gt["obj_id"].get<int>());
      const Model model = read_ply(dir / "bop" / "models" / model_name);
      ASSERT_GT(model.faces.size(), 0u);
      const json& r = gt["cam_R_m2c"];
      const json& t = gt["cam_t_m2c"];

      // The model rests on the table: its z axis is the world's up, its origin half its height
      // above the table (the PLY's z runs from -h/2 to h/2).
      double zmin = 1e9;
      for (const V3& p : model.points) zmin = std::min(zmin, p[2]);
      const V3 up_in_cam = apply(r, nullptr, {0, 0, 1});
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(up_in_cam[i], rw[3 * i + 2].get<double>(), 1e-9);
      V3 origin_world{};
      for (int kk = 0; kk < 3; ++kk) {
        for (int i = 0; i < 3; ++i) {
          origin_world[kk] +=
              rw[3 * i + kk].get<double>() * (t[i].get<double>() - tw[i].get<double>());
        }
      }
      EXPECT_NEAR(origin_world[2], -zmin, 1e-6);

      // 1. Surface samples facing the camera project into the full mask.
      int samples = 0, inside = 0, strictly_inside = 0;
      for (const auto& f : model.faces) {
        const V3 a = model.points[f[0]], b = model.points[f[1]], c = model.points[f[2]];
        const V3 n = apply(r, nullptr, model.normals[f[0]]);
        constexpr int kSteps = 60;  // 1891 samples per triangle
        for (int i = 0; i <= kSteps; ++i) {
          for (int j = 0; i + j <= kSteps; ++j) {
            const double u = static_cast<double>(i) / kSteps, v = static_cast<double>(j) / kSteps;
            V3 p;
            for (int q = 0; q < 3; ++q) p[q] = a[q] + u * (b[q] - a[q]) + v * (c[q] - a[q]);
            const V3 pc = apply(r, t, p);
            if (dot(n, pc) >= 0) continue;  // back face: not visible (the models are convex)
            const double px = fx * pc[0] / pc[2] + cx, py = fy * pc[1] / pc[2] + cy;
            if (px < 0 || py < 0 || px >= width || py >= height) continue;
            ++samples;
            // The mask marks the pixels whose centre ray hits the object, so a point within
            // half a pixel of the outline may sit in a pixel whose centre misses it (grazing
            // side faces put many samples there): a sample counts as inside when the pixel
            // square around it touches a mask pixel, i.e. within half a pixel per axis. A pose
            // off by a pixel or more fails; the ray cast below checks the pixel centres exactly.
            bool hit = false;
            for (double du : {-0.5, 0.5}) {
              for (double dv : {-0.5, 0.5}) {
                const int qx = std::clamp(static_cast<int>(std::floor(px + du)), 0, width - 1);
                const int qy = std::clamp(static_cast<int>(std::floor(py + dv)), 0, height - 1);
                hit = hit || full.at<uint8_t>(qy, qx) != 0;
              }
            }
            inside += hit;
            strictly_inside += full.at<uint8_t>(static_cast<int>(py), static_cast<int>(px)) != 0;
          }
        }
      }
      ASSERT_GT(samples, 1000) << image;
      EXPECT_GE(inside, 0.99 * samples) << "image " << image << ": " << inside << "/" << samples
                                        << " (in the pixel itself: " << strictly_inside << ")";

      // 2. An independent ray cast of the posed model through every pixel centre: the full mask
      // where it hits, and the depth image (mm along the optical axis) within 1 mm where the
      // instance is visible.
      std::vector<std::array<V3, 3>> tris;
      for (const auto& f : model.faces) {
        tris.push_back({apply(r, t, model.points[f[0]]), apply(r, t, model.points[f[1]]),
                        apply(r, t, model.points[f[2]])});
      }
      int hits = 0, mismatches = 0, depth_checked = 0, visib_px = 0, full_px = 0, valid_px = 0;
      int bx0 = width, by0 = height, bx1 = -1, by1 = -1;
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          const bool in_full = full.at<uint8_t>(y, x) != 0;
          const bool in_visib = visib.at<uint8_t>(y, x) != 0;
          EXPECT_TRUE(!in_visib || in_full) << "visible outside full at " << x << "," << y;
          if (in_visib) {
            union_of_visible.at<uint16_t>(y, x) = static_cast<uint16_t>(k + 1);
            ++visib_px;
            bx0 = std::min(bx0, x);
            by0 = std::min(by0, y);
            bx1 = std::max(bx1, x);
            by1 = std::max(by1, y);
          }
          full_px += in_full;
          valid_px += in_full && depth.at<uint16_t>(y, x) > 0;
          const V3 d = {(x + 0.5 - cx) / fx, (y + 0.5 - cy) / fy, 1.0};
          const double s = cast(tris, d);
          const bool hit = s > 0;
          hits += hit;
          mismatches += hit != in_full;
          if (hit && in_visib) {
            ++depth_checked;
            EXPECT_NEAR(depth.at<uint16_t>(y, x), s * d[2], 1.0)
                << "image " << image << " pixel " << x << "," << y;
          }
        }
      }
      EXPECT_GT(hits, 1000);
      EXPECT_LE(mismatches, std::max(2, hits / 200)) << "image " << image;
      EXPECT_GT(depth_checked, 0.95 * visib_px);

      // scene_gt_info.json agrees with the masks.
      EXPECT_EQ(info["px_count_all"], full_px);
      EXPECT_EQ(info["px_count_visib"], visib_px);
      EXPECT_EQ(info["px_count_valid"], valid_px);
      EXPECT_NEAR(info["visib_fract"].get<double>(), static_cast<double>(visib_px) / full_px,
                  1e-12);
      EXPECT_EQ(info["bbox_visib"], json({bx0, by0, bx1 - bx0 + 1, by1 - by0 + 1}));
    }
    // The instance-id mask is the union of the visible masks (instance k as k + 1).
    EXPECT_EQ(cv::countNonZero(ids != union_of_visible), 0) << "image " << image;
  }
}

TEST(DatasetBop, PosesProjectOntoTheMasksStraightDown) {
  TempDir tmp;
  const Proc r = run("dataset " + kSets + " --out " + (tmp.path / "a").string());
  ASSERT_EQ(r.code, 0) << r.err;
  check_bop_geometry(tmp.path / "a", {});
}

TEST(DatasetBop, PosesProjectOntoTheMasksTiltedAndTurned) {
  TempDir tmp;
  const fs::path a = tmp.path / "a", b = tmp.path / "b";
  const Proc r = run("dataset " + kSets + kTilted + " --out " + a.string() + " --jobs 2");
  ASSERT_EQ(r.code, 0) << r.err;
  Expected tilted;
  tilted.tilted = true;
  check_bop_geometry(a, tilted);

  // labels.csv carries the camera of each row: tilt in range, the camera 1 m from the origin.
  std::istringstream labels(slurp(a / "labels.csv"));
  std::string line;
  std::getline(labels, line);
  std::vector<std::string> head;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) head.push_back(line);
  std::map<std::string, size_t> col;
  for (size_t i = 0; i < head.size(); ++i) col[head[i]] = i;
  for (const char* c : {"instance", "camera_tilt_deg", "camera_yaw_deg", "camera_x_m", "camera_y_m",
                        "camera_z_m", "fx_px", "cx_px"}) {
    ASSERT_TRUE(col.count(c)) << c;
  }
  int rows = 0;
  while (std::getline(labels, line)) {
    std::vector<std::string> f;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) f.push_back(line);
    ++rows;
    const double tilt = std::stod(f[col["camera_tilt_deg"]]);
    EXPECT_GE(tilt, 20.0);
    EXPECT_LE(tilt, 45.0);
    EXPECT_EQ(f[col["instance"]], "0");
    EXPECT_NEAR(std::stod(f[col["camera_z_m"]]), std::cos(tilt * kPi / 180), 2e-4);
  }
  EXPECT_EQ(rows, 3);
  // The COCO images carry the same camera as BOP.
  const json coco = json::parse(slurp(a / "coco.json"));
  const json cams = json::parse(slurp(a / "bop/train_pbr/000000/scene_camera.json"));
  for (const json& im : coco["images"]) {
    const json& c = cams[std::to_string(im["id"].get<int>())];
    EXPECT_EQ(im["cam_K"], c["cam_K"]);
    EXPECT_EQ(im["cam_R_w2c"], c["cam_R_w2c"]);
    EXPECT_EQ(im["cam_t_w2c"], c["cam_t_w2c"]);
  }

  // --jobs 1 gives the same bytes; so does an interrupted run resumed.
  ASSERT_EQ(run("dataset " + kSets + kTilted + " --out " + b.string() + " --jobs 1").code, 0);
  const auto files = dataset_files(a);
  EXPECT_EQ(dataset_files(b), files);
  fs::remove(b / "bop/train_pbr/000000/mask_visib/000001_000000.png");
  fs::remove(b / "bop/train_pbr/000000/scene_gt.json");
  fs::remove(b / "bop/models/obj_000002.ply");
  fs::remove(b / "instances/000002.png");
  fs::remove(b / ".graspcue/done/000000.json");
  const Proc resumed =
      run("dataset " + kSets + kTilted + " --out " + b.string() + " --resume --json");
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(json::parse(resumed.out)["written"], 3);
  EXPECT_EQ(dataset_files(b), files);
}

// A run killed by SIGKILL at increasing moments and resumed each time ends with the bytes of an
// uninterrupted run (tilted cameras, both formats).
// Three objects per scene (docs/datasets.md, "Several objects per scene") on a 0.24 m view at 1 mm
// pixels: every instance's pose projects onto its own full mask, the depth agrees with its ray
// cast where it is visible, visible masks lie inside full masks and the instance-id mask is their
// union (check_bop_geometry); slot k of an image holds the object after slot 0's, k places on in
// scene.objects; no grasp is simulated; --jobs 1 and 2 give the same bytes.
const std::string kSeveral =
    "--set 'scene.objects=[\"box\",\"triangle\",\"cylinder\"]' --set scene.trials_per_object=1 "
    "--set kind='\"native\"' --set grasp.fingers=2 --set render.spp=1 --set render.width=240 "
    "--set render.height=180 --set render.view_width_m=0.24 --set scene.objects_per_scene=3";

// The images of kSeveral: 240 x 180 pixels over 0.24 m, three instances each.
Expected several_expected() {
  Expected several;
  several.width = 240;
  several.height = 180;
  several.view_width_m = 0.24;
  several.instances = 3;
  return several;
}

TEST(DatasetBop, SeveralObjectsPerSceneProjectOntoTheirMasks) {
  TempDir tmp;
  const fs::path a = tmp.path / "a", b = tmp.path / "b";
  const Proc r = run("dataset " + kSeveral + " --out " + a.string() + " --jobs 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json summary = json::parse(r.out);
  EXPECT_EQ(summary["images"], 3);
  EXPECT_EQ(summary["grasps"], 0) << "a dataset simulates no grasp with several objects";
  EXPECT_EQ(summary["annotations"], 9);
  check_bop_geometry(a, several_expected());

  // labels.csv: one row per instance; the objects of an image follow scene.objects from slot 0's;
  // the grasp columns are empty; the poses keep the objects apart (their centres at least the
  // sum of the inscribed radii, 2.5 cm for any two of these objects, apart).
  std::istringstream labels(slurp(a / "labels.csv"));
  std::string line;
  std::getline(labels, line);
  std::map<std::string, size_t> col;
  {
    size_t i = 0;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) col[line] = i++;
  }
  const std::vector<std::string> names = {"box", "triangle", "cylinder"};
  std::vector<std::vector<std::string>> rows;
  while (std::getline(labels, line)) {
    std::vector<std::string> f;
    for (std::stringstream ss(line + ","); std::getline(ss, line, ',');) f.push_back(line);
    rows.push_back(f);
  }
  ASSERT_EQ(rows.size(), 9u);
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& f = rows[i];
    EXPECT_EQ(f[col["image_id"]], std::to_string(i / 3));
    EXPECT_EQ(f[col["instance"]], std::to_string(i % 3));
    EXPECT_TRUE(f[col["fingers"]].empty());
    EXPECT_TRUE(f[col["probes"]].empty());
    EXPECT_TRUE(f[col["g2_theta_H_deg"]].empty());
    // Servoing still runs: the hand goes to a segmented region in view.
    EXPECT_EQ(f[col["segmented"]], "1");
    EXPECT_LT(std::fabs(std::stod(f[col["hand_center_x_m"]])), 0.12);
    EXPECT_LT(std::fabs(std::stod(f[col["hand_center_y_m"]])), 0.09);
    const size_t first = static_cast<size_t>(
        std::find(names.begin(), names.end(), rows[i - i % 3][col["object"]]) - names.begin());
    ASSERT_LT(first, names.size());
    EXPECT_EQ(f[col["object"]], names[(first + i % 3) % 3]);
    EXPECT_EQ(f[col["category_id"]], std::to_string((first + i % 3) % 3 + 1));
    for (size_t j = i - i % 3; j < i; ++j) {
      const double dx = std::stod(f[col["pose_x_m"]]) - std::stod(rows[j][col["pose_x_m"]]);
      const double dy = std::stod(f[col["pose_y_m"]]) - std::stod(rows[j][col["pose_y_m"]]);
      EXPECT_GT(std::hypot(dx, dy), 0.025);
    }
  }

  ASSERT_EQ(run("dataset " + kSeveral + " --out " + b.string() + " --jobs 1").code, 0);
  EXPECT_EQ(dataset_files(b), dataset_files(a));
}

// Touching objects (scene.allow_contact), settled by the drop: the labels are the settled poses,
// so the same geometry checks hold (every instance's projected surface in its full mask, depth
// within 1 mm, visible masks inside the full ones and their union the id mask), and any --jobs
// gives the same bytes.
TEST(DatasetBop, TouchingObjectsSettledByADropProjectOntoTheirMasks) {
  TempDir tmp;
  const fs::path a = tmp.path / "a", b = tmp.path / "b";
  const std::string config = kSeveral + " --set scene.allow_contact=true";
  const Proc r = run("dataset " + config + " --out " + a.string() + " --jobs 2 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  check_bop_geometry(a, several_expected());
  ASSERT_EQ(run("dataset " + config + " --out " + b.string() + " --jobs 1").code, 0);
  EXPECT_EQ(dataset_files(b), dataset_files(a));
}

// dataset.grasps = false: the same images, masks, depth and poses, no grasp simulated (the
// grasp columns of labels.csv empty), and grasp.hold_test may then be false.
TEST(DatasetBop, WithoutGraspsTheImagesAndPosesAreTheSame) {
  TempDir tmp;
  const fs::path with = tmp.path / "with", without = tmp.path / "without";
  ASSERT_EQ(run("dataset " + kSets + " --out " + with.string()).code, 0);
  const Proc r = run("dataset " + kSets +
                     " --set dataset.grasps=false --set grasp.hold_test=false --json --out " +
                     without.string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["grasps"], 0);
  const auto a = dataset_files(with), b = dataset_files(without);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, bytes] : a) {
    if (name == "labels.csv" || name == "coco.json") continue;  // they carry the grasp labels
    EXPECT_EQ(b.at(name), bytes) << name;
  }
  std::istringstream labels(b.at("labels.csv"));
  std::string header, line;
  std::getline(labels, header);
  const size_t probes_col = static_cast<size_t>(
      std::count(header.begin(),
                 header.begin() + static_cast<std::ptrdiff_t>(header.find(",probes,") + 1), ','));
  int rows = 0;
  while (std::getline(labels, line)) {
    std::vector<std::string> f;
    for (std::stringstream ss(line + ","); std::getline(ss, line, ',');) f.push_back(line);
    ASSERT_GT(f.size(), probes_col);
    EXPECT_TRUE(f[probes_col].empty());
    ++rows;
  }
  EXPECT_EQ(rows, 3);  // one image of each of the three objects (native: one fold)
}

// Kills `dataset` with `config` at growing delays and resumes it until it finishes: the folder
// must hold the bytes of an uninterrupted run.
void expect_sigkill_and_resume_byte_identical(const std::vector<std::string>& config) {
  TempDir tmp;
  const fs::path ref = tmp.path / "ref", out = tmp.path / "out";
  auto with = [&](std::vector<std::string> head) {
    head.insert(head.end(), config.begin(), config.end());
    return head;
  };
  ASSERT_EQ(graspcue::testing::run_binary(with({"dataset", "--out", ref.string()})).code, 0);
  const fs::path log = tmp.path / "log";
  int finished_code = -1, killed = 0;
  for (int attempt = 0; attempt < 10 && finished_code != 0; ++attempt) {
    std::vector<std::string> args = with({"dataset", "--out", out.string()});
    if (attempt > 0) args.push_back("--resume");
    const pid_t pid = graspcue::testing::spawn_binary(args, log, log.string() + ".err");
    std::this_thread::sleep_for(std::chrono::milliseconds(150 + 150 * attempt));
    if (::kill(pid, SIGKILL) == 0) {
      const int code = graspcue::testing::wait_code(pid);
      if (code == 128 + SIGKILL) {
        ++killed;
      } else {
        finished_code = code;
      }
    } else {
      finished_code = graspcue::testing::wait_code(pid);
    }
  }
  if (finished_code != 0) {
    const Proc last =
        graspcue::testing::run_binary(with({"dataset", "--out", out.string(), "--resume"}));
    ASSERT_EQ(last.code, 0) << last.err;
  }
  EXPECT_GT(killed, 0) << "no run was interrupted";
  EXPECT_EQ(dataset_files(out), dataset_files(ref));
}

TEST(DatasetBop, SurvivesSigkillAndResumesByteIdentical) {
  expect_sigkill_and_resume_byte_identical(
      {"--set",  "scene.objects=[\"box\",\"triangle\",\"cylinder\"]",
       "--set",  "scene.trials_per_object=4",
       "--set",  "kind=\"native\"",
       "--set",  "grasp.fingers=2",
       "--set",  "render.spp=1",
       "--set",  "render.width=96",
       "--set",  "render.height=72",
       "--set",  "render.view_width_m=0.16",
       "--set",  "dataset.camera_tilt_max_deg=30",
       "--set",  "dataset.camera_yaw_max_deg=90",
       "--jobs", "1"});
}

// The same with three objects in every image (several instances per image to restore).
TEST(DatasetBop, SeveralObjectsPerSceneSurviveSigkillAndResumeByteIdentical) {
  expect_sigkill_and_resume_byte_identical(
      {"--set", "scene.objects=[\"box\",\"triangle\",\"cylinder\"]", "--set",
       "scene.trials_per_object=4", "--set", "scene.objects_per_scene=3", "--set",
       "kind=\"native\"", "--set", "render.spp=1", "--set", "render.width=128", "--set",
       "render.height=96", "--jobs", "1"});
}

TEST(DatasetBop, ModelsInfoHasExtentsDiameterAndSymmetries) {
  TempDir tmp;
  const Proc r = run("dataset " + kSets + " --set dataset.format='[\"bop\"]' --out " +
                     (tmp.path / "a").string());
  ASSERT_EQ(r.code, 0) << r.err;
  // Only BOP (and labels.csv, manifest.json): no COCO files.
  EXPECT_FALSE(fs::exists(tmp.path / "a" / "coco.json"));
  EXPECT_FALSE(fs::exists(tmp.path / "a" / "images"));
  const json info = json::parse(slurp(tmp.path / "a" / "bop" / "models" / "models_info.json"));
  ASSERT_EQ(info.size(), 3u);
  // Box 80 x 50 x 40 mm about its centre: diameter = the space diagonal; the rotations by 180
  // degrees about x, y and z.
  const json& box = info["1"];
  EXPECT_NEAR(box["diameter"].get<double>(), std::sqrt(80.0 * 80 + 50 * 50 + 40 * 40), 1e-6);
  EXPECT_NEAR(box["min_x"].get<double>(), -40.0, 1e-9);
  EXPECT_NEAR(box["min_z"].get<double>(), -20.0, 1e-9);
  EXPECT_NEAR(box["size_y"].get<double>(), 50.0, 1e-9);
  EXPECT_EQ(box["symmetries_discrete"].size(), 3u);
  EXPECT_TRUE(box["symmetries_continuous"].empty());
  // Equilateral prism, 60 mm sides, 40 mm high: the 5 non-identity rotations of its dihedral
  // group (2 turns of 120 degrees, 3 flips); its box is sqrt(3)/2 * 60 by 60 by 40.
  const json& tri = info["2"];
  EXPECT_EQ(tri["symmetries_discrete"].size(), 5u);
  EXPECT_NEAR(tri["size_x"].get<double>(), 60.0 * std::sqrt(3.0) / 2, 1e-6);
  EXPECT_NEAR(tri["size_y"].get<double>(), 60.0, 1e-6);
  // Each discrete symmetry maps the model's vertex set onto itself.
  const Model tri_model = read_ply(tmp.path / "a" / "bop" / "models" / "obj_000002.ply");
  for (const json& m : tri["symmetries_discrete"]) {
    ASSERT_EQ(m.size(), 16u);
    const json r = {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]};
    const json t = {m[3], m[7], m[11]};
    for (const V3& p : tri_model.points) {
      const V3 q = apply(r, t, p);
      double nearest = 1e9;
      for (const V3& w : tri_model.points)
        nearest = std::min(nearest, std::sqrt(dot(sub(q, w), sub(q, w))));
      EXPECT_LT(nearest, 1e-3);
    }
  }
  // Cylinder: continuous about its z axis (through the model origin), plus the flip.
  const json& cyl = info["3"];
  ASSERT_EQ(cyl["symmetries_continuous"].size(), 1u);
  EXPECT_EQ(cyl["symmetries_continuous"][0]["axis"], json({0, 0, 1}));
  EXPECT_EQ(cyl["symmetries_discrete"].size(), 1u);
  EXPECT_NEAR(cyl["diameter"].get<double>(), std::sqrt(50.0 * 50 + 40 * 40), 1e-6);
}

TEST(DatasetBop, BadInputIsOneLineAndWritesNothing) {
  TempDir tmp;
  const fs::path out = tmp.path / "x";
  auto expect_bad = [&](const std::string& cmd, const std::string& key) {
    const Proc p = run(cmd + " --out " + out.string());
    EXPECT_EQ(p.code, 2) << cmd << "\n" << p.err;
    EXPECT_NE(p.err.find(key), std::string::npos) << p.err;
    EXPECT_EQ(std::count(p.err.begin(), p.err.end(), '\n'), 1) << p.err;
    EXPECT_TRUE(p.out.empty());
    EXPECT_FALSE(fs::exists(out)) << cmd;
  };
  expect_bad("dataset " + kSets + " --set dataset.format='[\"coco\",\"yolo\"]'", "dataset.format");
  expect_bad("dataset " + kSets + " --set dataset.format='[]'", "dataset.format");
  expect_bad("dataset " + kSets + " --set dataset.camera_tilt_max_deg=46",
             "dataset.camera_tilt_max_deg");
  expect_bad("dataset " + kSets + " --set dataset.camera_tilt_min_deg=-1",
             "dataset.camera_tilt_min_deg");
  expect_bad("dataset " + kSets +
                 " --set dataset.camera_tilt_min_deg=30 --set dataset.camera_tilt_max_deg=10",
             "dataset.camera_tilt_max_deg");
  expect_bad("dataset " + kSets + " --set dataset.camera_yaw_max_deg=400",
             "dataset.camera_yaw_max_deg");
  // A wide view plus a steep tilt would look past the table's horizon.
  expect_bad(
      "dataset " + kSets + " --set render.view_width_m=2 --set dataset.camera_tilt_max_deg=40",
      "dataset.camera_tilt_max_deg");
  // A dataset labels every grasp's stability: the hold test cannot be left out.
  expect_bad("dataset " + kSets + " --set grasp.hold_test=false", "grasp.hold_test");
  // More objects than fit on the visible table (0.12 m x 0.09 m here): the placement fails before
  // anything is written.
  expect_bad("dataset " + kSets + " --set scene.objects_per_scene=8", "scene.objects_per_scene");
  expect_bad("dataset " + kSets + " --set scene.objects_per_scene=9", "scene.objects_per_scene");
  // An experiment grasps one object per scene: refused, not ignored.
  expect_bad("experiment " + kSets + " --set scene.objects_per_scene=2", "scene.objects_per_scene");
  // An experiment never tilts its camera: refused, not ignored.
  expect_bad("experiment " + kSets + " --set dataset.camera_tilt_max_deg=10",
             "dataset.camera_tilt_max_deg");
  expect_bad("experiment " + kSets + " --set dataset.camera_yaw_min_deg=-5",
             "dataset.camera_yaw_min_deg");
}

}  // namespace
