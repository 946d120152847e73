// One image of `graspcue dataset` (docs/datasets.md): its camera, the trial's observe stage and a
// native grasp per finger count, its instances (visible and full masks), the files of the
// configured formats, its COCO annotations, BOP entries and labels.csv rows; also the mask pieces
// (RLE, bounding box) and the label columns.
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/lib/dataset_parts.h"
#include "core/atomic_file.h"
#include "core/rng.h"
#include "core/sha256.h"
#include "physics/grasp.h"

namespace graspcue::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// A mask's bounding box (x, y, width, height) and pixel count; `any` false for an empty mask.
struct MaskBox {
  bool any = false;
  int bbox[4] = {0, 0, 0, 0};
  int64_t area = 0;
  MaskBox() = default;
  explicit MaskBox(const Image8& mask) { any = mask_bbox(mask, bbox, &area); }
};

// The COCO runs of `mask` (mask_to_rle_counts) given its box: only the box's columns are walked
// pixel by pixel (column-major, a stride of a row per pixel); the columns on either side add whole
// columns to the background runs.
std::vector<uint32_t> rle_counts(const Image8& mask, const MaskBox& box) {
  std::vector<uint32_t> counts;
  bool current = false;  // runs alternate, starting with background
  uint32_t run = 0;
  const int x0 = box.any ? box.bbox[0] : mask.width;
  const int x1 = box.any ? box.bbox[0] + box.bbox[2] : mask.width;
  run += static_cast<uint32_t>(x0) * static_cast<uint32_t>(mask.height);
  for (int x = x0; x < x1; ++x) {
    for (int y = 0; y < mask.height; ++y) {
      const bool on = mask.at(x, y, 0) != 0;
      if (on != current) {
        counts.push_back(run);
        run = 0;
        current = on;
      }
      ++run;
    }
  }
  if (x1 < mask.width) {
    if (current) {  // the box's last column ends on the object: a background run follows
      counts.push_back(run);
      run = 0;
    }
    run += static_cast<uint32_t>(mask.width - x1) * static_cast<uint32_t>(mask.height);
  }
  counts.push_back(run);
  return counts;
}
}  // namespace

namespace dataset_parts {

std::string join_row(const std::vector<std::string>& fields) {
  std::string s;
  for (size_t i = 0; i < fields.size(); ++i) s += (i ? "," : "") + fields[i];
  return s + "\n";
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

std::string num(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos) {  // no "-0.0000"
    std::snprintf(buf, sizeof buf, "%.*f", decimals, 0.0);
    s = buf;
  }
  return s;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Which grasp a "choose" row reports: a stable grasp over an unstable one, then the lower mu0
// (a feasible one over an infeasible one), then fewer probes, then fewer fingers.
bool better_grasp(const physics::GraspResult& a, int fingers_a, const physics::GraspResult& b,
                  int fingers_b) {
  if (a.stable != b.stable) return a.stable;
  if (a.mu0.has_value() != b.mu0.has_value()) return a.mu0.has_value();
  if (a.mu0 && b.mu0 && *a.mu0 != *b.mu0) return *a.mu0 < *b.mu0;
  if (a.probes != b.probes) return a.probes < b.probes;
  return fingers_a < fingers_b;
}

struct Done {
  int fingers;
  physics::GraspResult result;
};

// The grasp a "choose" row reports (better_grasp), as an index into `grasps`.
size_t best_of(const std::vector<Done>& grasps) {
  size_t best = 0;
  for (size_t i = 1; i < grasps.size(); ++i) {
    if (better_grasp(grasps[i].result, grasps[i].fingers, grasps[best].result,
                     grasps[best].fingers)) {
      best = i;
    }
  }
  return best;
}

// One object instance of an image (docs/datasets.md, "Instances"): the scene's object, and with
// scene.objects_per_scene > 1 the further objects placed beside it (scene_placement.h).
struct Instance {
  int index = 0;         // within the image; the instance-id mask holds index + 1
  int object_index = 0;  // into Context::objects
  int obj_id = 1;        // COCO category id = BOP obj_id
  Pose2D pose;
  Image8 full;   // 255 where the instance alone would be seen (rendered alone)
  Image8 visib;  // 255 where it is seen in the image (the hit id of the scene render)
  MaskBox full_box, visib_box;  // their boxes and pixel counts, found once
};

// 255 where `ids` holds `id`.
Image8 mask_of_id(const Image16& ids, uint16_t id) {
  Image8 m(ids.width, ids.height, 1);
  for (size_t i = 0; i < ids.data.size(); ++i) m.data[i] = ids.data[i] == id ? 255 : 0;
  return m;
}

// Written atomically, its hash recorded.
void put_file(const fs::path& out, const std::string& rel, const std::string& bytes,
              ImageRecord& rec) {
  write_file_atomic(out / rel, bytes);
  rec.files.emplace_back(rel, sha256_hex(bytes));
}

// COCO annotation as JSON (its "id" is given at assembly).
json coco_annotation(const Scene& scene, const Instance& in, const int bbox[4], int64_t area) {
  json a;
  a["image_id"] = scene.index;
  a["category_id"] = in.obj_id;
  a["bbox"] = {bbox[0], bbox[1], bbox[2], bbox[3]};
  a["area"] = area;
  a["iscrowd"] = 0;
  a["segmentation"] = {{"size", {in.visib.height, in.visib.width}},
                       {"counts", rle_counts(in.visib, in.visib_box)}};
  a["instance"] = in.index;
  return a;
}

json bbox_json(const MaskBox& box) {
  if (!box.any) return {-1, -1, -1, -1};  // BOP's box of an empty mask
  return {box.bbox[0], box.bbox[1], box.bbox[2], box.bbox[3]};
}

// As a JSON array, without negative zeros (x + 0.0 is +0 for x = -0).
json array_of(const std::array<double, 9>& a) {
  json out = json::array();
  for (double x : a) out.push_back(x + 0.0);
  return out;
}

std::string mu0_text(const physics::GraspResult& r) {
  return r.mu0 ? num(*r.mu0, 6) : std::string();
}

// The labels.csv row (dataset_label_columns()) of one instance: the reported grasp, then each
// finger count's, then the instance and the camera.
std::string label_row(const ExperimentConfig& config, const Scene& scene, const std::string& stem,
                      const Instance& in, const trial::Observation& obs,
                      const std::vector<Done>& grasps, size_t best, const render::Camera& cam) {
  const int* bbox = in.visib_box.bbox;
  const int64_t area = in.visib_box.area, full_area = in.full_box.area;
  const bool visible = in.visib_box.any;
  std::vector<std::string> f = {
      std::to_string(scene.index),
      stem + ".png",
      std::to_string(scene.fold),
      csv_field(config.scene.objects[static_cast<size_t>(in.object_index)]),
      std::to_string(in.obj_id),
      num(in.pose.x, 6),
      num(in.pose.y, 6),
      num(in.pose.yaw_deg, 4),
  };
  if (grasps.empty()) {  // several objects per scene: no grasp is simulated
    for (int k = 0; k < 6; ++k) f.emplace_back();
  } else {
    const physics::GraspResult& primary = grasps[best].result;
    f.push_back(std::to_string(grasps[best].fingers));
    f.push_back(num(primary.initial_orientation_deg, 4));
    f.push_back(num(primary.final_orientation_deg, 4));
    f.push_back(mu0_text(primary));
    f.push_back(std::to_string(primary.probes));
    f.push_back(primary.stable ? "1" : "0");
  }
  const std::vector<std::string> rest = {
      num(config.render.noise, 4),
      std::to_string(config.seed),
      num(obs.hand_center_xy.x(), 6),
      num(obs.hand_center_xy.y(), 6),
      obs.segmentation.found ? "1" : "0",
      std::to_string(area),
      visible ? std::to_string(bbox[0]) : "",
      visible ? std::to_string(bbox[1]) : "",
      visible ? std::to_string(bbox[2]) : "",
      visible ? std::to_string(bbox[3]) : "",
  };
  f.insert(f.end(), rest.begin(), rest.end());
  for (int fingers : {2, 3}) {
    const Done* d = nullptr;
    for (const Done& g : grasps) {
      if (g.fingers == fingers) d = &g;
    }
    if (d == nullptr) {
      for (int k = 0; k < 5; ++k) f.emplace_back();
    } else {
      f.push_back(num(d->result.initial_orientation_deg, 4));
      f.push_back(num(d->result.final_orientation_deg, 4));
      f.push_back(mu0_text(d->result));
      f.push_back(std::to_string(d->result.probes));
      f.push_back(d->result.stable ? "1" : "0");
    }
  }
  f.push_back(std::to_string(in.index));
  f.push_back(std::to_string(full_area));
  f.push_back(full_area > 0 ? num(static_cast<double>(area) / full_area, 6) : "0.000000");
  f.push_back(num(cam.tilt_deg, 4));
  f.push_back(num(cam.yaw_deg, 4));
  for (double p : cam.position) f.push_back(num(p, 6));
  f.push_back(num(cam.focal_px, 4));
  f.push_back(num(cam.focal_px, 4));
  f.push_back(num(cam.cx, 4));
  f.push_back(num(cam.cy, 4));
  return join_row(f);
}

}  // namespace

std::optional<render::Camera> dataset_camera(const ExperimentConfig& config, int index) {
  const DatasetOptions& d = config.dataset;
  if (!d.varies_camera()) return std::nullopt;
  Rng rng(static_cast<uint64_t>(config.seed), static_cast<uint64_t>(index),
          Purpose::kDatasetCamera);
  const double tilt = rng.uniform(d.camera_tilt_min_deg, d.camera_tilt_max_deg);
  const double yaw = rng.uniform(d.camera_yaw_min_deg, d.camera_yaw_max_deg);
  return render::Camera::looking_at_table(config.render, tilt, yaw);
}

std::vector<std::string> image_folders(const DatasetOptions& options) {
  std::vector<std::string> dirs;
  if (options.wants("coco")) dirs = {"images", "depth", "masks", "instances"};
  if (options.wants("bop")) {
    for (const char* sub : {"rgb", "depth", "mask", "mask_visib"}) {
      dirs.push_back(std::string(kBopScene) + "/" + sub);
    }
    dirs.emplace_back("bop/models");
  }
  return dirs;
}

ImageRecord make_image(const Context& ctx, const Scene& scene) {
  const DatasetRequest& req = *ctx.request;
  const ExperimentConfig& config = req.config;
  const uint64_t seed = static_cast<uint64_t>(config.seed);
  const std::vector<PlacedSlot>& slots = ctx.placements[static_cast<size_t>(scene.index)];
  const int slot0 = slots[0].object_index;
  ImageRecord rec;

  // The image's camera, the trial's observe stage (keeping the renderer's labels) and a native
  // trial per finger count.
  auto t0 = std::chrono::steady_clock::now();
  const std::optional<render::Camera> camera = dataset_camera(config, scene.index);
  const render::Camera& cam = camera ? *camera : ctx.renderer->camera();
  trial::TrialScene ts{seed, scene.index, ctx.objects[slot0], slots[0].pose, ctx.surfaces[slot0]};
  for (size_t k = 1; k < slots.size(); ++k) {
    ts.further_objects.push_back({ctx.objects[slots[k].object_index], slots[k].pose, nullptr});
  }
  trial::Observation obs = trial::observe(*ctx.renderer, ts, config.servo, true, camera);

  // The instances: the visible mask from the scene's hit ids, the full mask from the instance
  // rendered alone (the same with one object, but right for several).
  std::vector<Instance> instances(slots.size());
  for (size_t k = 0; k < slots.size(); ++k) {
    instances[k].index = static_cast<int>(k);
    instances[k].object_index = slots[k].object_index;
    instances[k].obj_id = ctx.category_ids[slots[k].object_index];
    instances[k].pose = slots[k].pose;
  }
  for (Instance& in : instances) {
    in.visib = mask_of_id(obs.hit_id, static_cast<uint16_t>(in.index + 1));
    in.full = ctx.renderer->render_mask({ctx.objects[in.object_index], in.pose, camera});
    in.visib_box = MaskBox(in.visib);
    in.full_box = MaskBox(in.full);
  }
  rec.render_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  // A dataset grasps one-object images only, and only with dataset.grasps (an experiment grasps
  // in clutter: docs/physics.md); otherwise the grasp columns stay empty.
  std::vector<Done> grasps;
  if (slots.size() == 1 && config.dataset.grasps) {
    for (int fingers : ctx.finger_counts) {
      grasps.push_back({fingers, trial::run_native_trial(ctx.setup, ts, obs, fingers).grasp});
    }
  }
  rec.grasp_seconds = seconds_since(t0);
  rec.grasps = static_cast<int>(grasps.size());
  const size_t best = grasps.empty() ? 0 : best_of(grasps);

  // Files of the configured formats, each atomically. The union of the visible masks is the
  // renderer's object mask (masks/), the hit ids the instance-id mask (instances/).
  const std::string stem = dataset_image_stem(scene.index);
  const std::string rgb_png = encode_png(obs.rgb), depth_png = encode_png(obs.depth_mm);
  const DatasetOptions& formats = config.dataset;
  if (formats.wants("coco")) {
    put_file(req.out, "images/" + stem + ".png", rgb_png, rec);
    put_file(req.out, "depth/" + stem + ".png", depth_png, rec);
    put_file(req.out, "masks/" + stem + ".png", encode_png(obs.mask), rec);
    put_file(req.out, "instances/" + stem + ".png", encode_png(obs.hit_id), rec);
  }
  json camera_meta;
  camera_meta["cam_K"] = array_of(camera_matrix(cam));
  camera_meta["cam_R_w2c"] = array_of(cam.r_w2c);
  const std::array<double, 3> t = cam.t_w2c();
  camera_meta["cam_t_w2c"] = {1000.0 * t[0] + 0.0, 1000.0 * t[1] + 0.0, 1000.0 * t[2] + 0.0};
  camera_meta["camera_tilt_deg"] = cam.tilt_deg;
  camera_meta["camera_yaw_deg"] = cam.yaw_deg;
  rec.meta["camera"] = camera_meta;
  if (formats.wants("bop")) {
    const std::string scene_dir = kBopScene;
    put_file(req.out, scene_dir + "/rgb/" + stem + ".png", rgb_png, rec);
    put_file(req.out, scene_dir + "/depth/" + stem + ".png", depth_png, rec);
    json gt = json::array(), gt_info = json::array();
    for (const Instance& in : instances) {
      const std::string name = stem + "_" + dataset_image_stem(in.index) + ".png";
      put_file(req.out, scene_dir + "/mask/" + name, encode_png(in.full), rec);
      put_file(req.out, scene_dir + "/mask_visib/" + name, encode_png(in.visib), rec);
      const BopPose pose = bop_model_to_camera(cam, *ctx.objects[in.object_index], in.pose);
      gt.push_back({{"cam_R_m2c", array_of(pose.r)},
                    {"cam_t_m2c", {pose.t_mm[0] + 0.0, pose.t_mm[1] + 0.0, pose.t_mm[2] + 0.0}},
                    {"obj_id", in.obj_id}});
      const int64_t all = in.full_box.area, visib = in.visib_box.area;
      int64_t valid = 0;  // of the full mask's pixels, those with a depth (within its box)
      const int* b = in.full_box.bbox;
      for (int y = b[1]; y < b[1] + b[3]; ++y) {
        for (int x = b[0]; x < b[0] + b[2]; ++x) {
          if (in.full.at(x, y) != 0 && obs.depth_mm.at(x, y) > 0) ++valid;
        }
      }
      gt_info.push_back({{"bbox_obj", bbox_json(in.full_box)},
                         {"bbox_visib", bbox_json(in.visib_box)},
                         {"px_count_all", all},
                         {"px_count_valid", valid},
                         {"px_count_visib", visib},
                         {"visib_fract", all > 0 ? static_cast<double>(visib) / all : 0.0}});
    }
    rec.meta["bop_gt"] = std::move(gt);
    rec.meta["bop_gt_info"] = std::move(gt_info);
  }

  // COCO annotations (visible masks; none for an instance out of view) and the label rows.
  rec.meta["annotations"] = json::array();
  for (const Instance& in : instances) {
    if (in.visib_box.any) {
      rec.meta["annotations"].push_back(
          coco_annotation(scene, in, in.visib_box.bbox, in.visib_box.area));
    }
    rec.label_row += label_row(config, scene, stem, in, obs, grasps, best, cam);
  }
  write_record(req.out, scene.index, ctx.identity, rec);
  rec.done = true;
  return rec;
}

}  // namespace dataset_parts

// ---- Public pieces -----------------------------------------------------------------------------

std::vector<uint32_t> mask_to_rle_counts(const Image8& mask) {
  return rle_counts(mask, MaskBox(mask));
}

bool mask_bbox(const Image8& mask, int bbox[4], int64_t* area) {
  int x0 = mask.width, y0 = mask.height, x1 = -1, y1 = -1;
  int64_t n = 0;
  for (int y = 0; y < mask.height; ++y) {
    for (int x = 0; x < mask.width; ++x) {
      if (mask.at(x, y, 0) == 0) continue;
      ++n;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  if (n == 0) return false;
  bbox[0] = x0;
  bbox[1] = y0;
  bbox[2] = x1 - x0 + 1;
  bbox[3] = y1 - y0 + 1;
  *area = n;
  return true;
}

const std::vector<std::string>& dataset_label_columns() {
  static const std::vector<std::string> columns = {"image_id",
                                                   "file_name",
                                                   "fold",
                                                   "object",
                                                   "category_id",
                                                   "pose_x_m",
                                                   "pose_y_m",
                                                   "pose_yaw_deg",
                                                   "fingers",
                                                   "initial_orientation_deg",
                                                   "theta_H_deg",
                                                   "mu0",
                                                   "probes",
                                                   "stable",
                                                   "noise",
                                                   "seed",
                                                   "hand_center_x_m",
                                                   "hand_center_y_m",
                                                   "segmented",
                                                   "mask_pixels",
                                                   "bbox_x",
                                                   "bbox_y",
                                                   "bbox_w",
                                                   "bbox_h",
                                                   "g2_initial_orientation_deg",
                                                   "g2_theta_H_deg",
                                                   "g2_mu0",
                                                   "g2_probes",
                                                   "g2_stable",
                                                   "g3_initial_orientation_deg",
                                                   "g3_theta_H_deg",
                                                   "g3_mu0",
                                                   "g3_probes",
                                                   "g3_stable",
                                                   "instance",
                                                   "full_mask_pixels",
                                                   "visib_fract",
                                                   "camera_tilt_deg",
                                                   "camera_yaw_deg",
                                                   "camera_x_m",
                                                   "camera_y_m",
                                                   "camera_z_m",
                                                   "fx_px",
                                                   "fy_px",
                                                   "cx_px",
                                                   "cy_px"};
  return columns;
}

std::string dataset_image_stem(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

}  // namespace graspcue::app
