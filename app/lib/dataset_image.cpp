// One image of `graspcue dataset` (docs/datasets.md): the trial's observe stage and a native grasp
// per finger count, the image triple, its COCO annotation and its labels.csv row; also the mask
// pieces (RLE, bounding box) and the label columns.
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/lib/dataset_parts.h"
#include "core/atomic_file.h"
#include "core/sha256.h"
#include "physics/grasp.h"

namespace graspcue::app {
namespace fs = std::filesystem;
using nlohmann::json;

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

// The image triple, each file atomically.
void write_triple(const fs::path& out, const std::string& stem, const trial::Observation& obs,
                  ImageRecord& rec) {
  const std::pair<std::string, std::string> outputs[3] = {
      {"images/" + stem + ".png", encode_png(obs.rgb)},
      {"depth/" + stem + ".png", encode_png(obs.depth_mm)},
      {"masks/" + stem + ".png", encode_png(obs.mask)}};
  for (const auto& [rel, bytes] : outputs) {
    write_file_atomic(out / rel, bytes);
    rec.files.emplace_back(rel, sha256_hex(bytes));
  }
}

// COCO annotation as JSON text.
std::string coco_annotation(const Scene& scene, int category, const int bbox[4], int64_t area,
                            const Image8& mask) {
  json a;
  a["id"] = scene.index + 1;  // COCOeval uses 0 as "unmatched": annotation ids start at 1
  a["image_id"] = scene.index;
  a["category_id"] = category;
  a["bbox"] = {bbox[0], bbox[1], bbox[2], bbox[3]};
  a["area"] = area;
  a["iscrowd"] = 0;
  a["segmentation"] = {{"size", {mask.height, mask.width}}, {"counts", mask_to_rle_counts(mask)}};
  return a.dump();
}

std::string mu0_text(const physics::GraspResult& r) {
  return r.mu0 ? num(*r.mu0, 6) : std::string();
}

// The labels.csv row (dataset_label_columns()): the reported grasp, then each finger count's.
std::string label_row(const ExperimentConfig& config, const Scene& scene, const std::string& stem,
                      int category, const trial::Observation& obs, const std::vector<Done>& grasps,
                      size_t best, bool visible, const int bbox[4], int64_t area) {
  const physics::GraspResult& primary = grasps[best].result;
  std::vector<std::string> f = {
      std::to_string(scene.index),
      stem + ".png",
      std::to_string(scene.fold),
      csv_field(scene.object),
      std::to_string(category),
      num(scene.pose.x, 6),
      num(scene.pose.y, 6),
      num(scene.pose.yaw_deg, 4),
      std::to_string(grasps[best].fingers),
      num(primary.initial_orientation_deg, 4),
      num(primary.final_orientation_deg, 4),
      mu0_text(primary),
      std::to_string(primary.probes),
      primary.stable ? "1" : "0",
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
  return join_row(f);
}

}  // namespace

ImageRecord make_image(const Context& ctx, const Scene& scene) {
  const DatasetRequest& req = *ctx.request;
  const ExperimentConfig& config = req.config;
  const uint64_t seed = static_cast<uint64_t>(config.seed);
  const ObjectPtr& object = ctx.objects[scene.object_index];
  ImageRecord rec;

  // The trial's observe stage (keeping the renderer's labels) and a native trial per finger
  // count.
  auto t0 = std::chrono::steady_clock::now();
  const trial::TrialScene ts{seed, scene.index, object, scene.pose,
                             ctx.surfaces[scene.object_index]};
  trial::Observation obs = trial::observe(*ctx.renderer, ts, config.servo, true);
  rec.render_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  std::vector<Done> grasps;
  for (int fingers : ctx.finger_counts) {
    grasps.push_back({fingers, trial::run_native_trial(ctx.setup, ts, obs, fingers).grasp});
  }
  rec.grasp_seconds = seconds_since(t0);
  rec.grasps = static_cast<int>(grasps.size());
  const size_t best = best_of(grasps);

  const std::string stem = dataset_image_stem(scene.index);
  write_triple(req.out, stem, obs, rec);

  // COCO annotation (none when the object is out of view).
  int bbox[4] = {0, 0, 0, 0};
  int64_t area = 0;
  const bool visible = mask_bbox(obs.mask, bbox, &area);
  const int category = ctx.category_ids[scene.object_index];
  if (visible) rec.annotation = coco_annotation(scene, category, bbox, area, obs.mask);

  rec.label_row = label_row(config, scene, stem, category, obs, grasps, best, visible, bbox, area);
  write_record(req.out, scene.index, ctx.identity, rec);
  rec.done = true;
  return rec;
}

}  // namespace dataset_parts

// ---- Public pieces -----------------------------------------------------------------------------

std::vector<uint32_t> mask_to_rle_counts(const Image8& mask) {
  std::vector<uint32_t> counts;
  bool current = false;  // runs alternate, starting with background
  uint32_t run = 0;
  for (int x = 0; x < mask.width; ++x) {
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
  counts.push_back(run);
  return counts;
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
                                                   "g3_stable"};
  return columns;
}

std::string dataset_image_stem(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06d", index);
  return buf;
}

}  // namespace graspcue::app
