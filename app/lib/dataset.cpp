#include "app/lib/dataset.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <thread>

#include "app/lib/config.h"
#include "app/lib/parallel.h"
#include "app/lib/run_store.h"
#include "app/lib/scene_plan.h"
#include "app/trial/trial.h"
#include "app/version.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"
#include "core/sha256.h"
#include "mesh/mesh_loader.h"
#include "physics/grasp.h"
#include "render/renderer.h"

namespace graspcue::app {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kStateDir = ".graspcue";
constexpr const char* kKind = "graspcue-dataset";

// ---- Text formatting (fixed, so equal values always print equally) -----------------------------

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

std::string join_row(const std::vector<std::string>& fields) {
  std::string s;
  for (size_t i = 0; i < fields.size(); ++i) s += (i ? "," : "") + fields[i];
  return s + "\n";
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---- The output folder: checks, lock, configuration identity ----------------------------------

// What a dataset's bytes depend on: the program version and the resolved configuration without
// the render thread count (which never changes an image).
std::string identity_of(ExperimentConfig config) {
  config.render.threads = 0;
  return sha256_hex(std::string("graspcue ") + kVersion + "\n" + config_to_toml(std::move(config)));
}

void prepare_out_dir(const fs::path& out) {
  if (out.empty()) throw BadInput("--out: empty folder path");
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) {
    throw BadInput("--out: " + out.string() + " exists and is not a folder");
  }
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) {
    throw BadInput("--out: cannot create folder " + out.string() + ": " +
                   (ec ? ec.message() : std::string("not a folder")));
  }
  if (::access(out.c_str(), W_OK | X_OK) != 0) {
    throw BadInput("--out: folder " + out.string() + " is not writable");
  }
}

// The dataset folder's lock (DIR/.graspcue/lock, run_store.h), held for the lifetime of the run.
FolderLock lock_dataset(const fs::path& lock_path) {
  return FolderLock(lock_path, "--out: " + lock_path.parent_path().parent_path().string() +
                                   " is in use by another running graspcue dataset (lock " +
                                   lock_path.string() + ")");
}

std::optional<std::string> read_if_exists(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  try {
    return read_file(p, "--out");
  } catch (const BadInput&) {
    return std::nullopt;
  }
}

// Refuses a folder that holds (part of) a dataset of another configuration.
void check_identity(const fs::path& out, const std::string& identity) {
  const fs::path state_file = out / kStateDir / "config.sha256";
  if (auto old = read_if_exists(state_file)) {
    std::string old_id = *old;
    while (!old_id.empty() && (old_id.back() == '\n' || old_id.back() == ' ')) old_id.pop_back();
    if (old_id != identity) {
      throw BadInput("--out: " + out.string() +
                     " holds a dataset of another configuration; choose another --out");
    }
    return;
  }
  // No state (e.g. copied without the hidden folder): the manifest tells.
  if (auto text = read_if_exists(out / "manifest.json")) {
    const json m = json::parse(*text, nullptr, false);
    if (m.is_object() && m.value("kind", "") == kKind &&
        m.value("config_identity_sha256", "") != identity) {
      throw BadInput("--out: " + out.string() +
                     " holds a dataset of another configuration; choose another --out");
    }
  }
}

// Temporary files of write_file_atomic (".NAME.tmp.XXXXXX") that a killed run left behind; safe to
// remove while we hold the lock.
void remove_stale_temporaries(const fs::path& out) {
  for (const fs::path& dir : {out, out / "images", out / "depth", out / "masks", out / kStateDir,
                              out / kStateDir / "done"}) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() > 12 && name[0] == '.' && name.find(".tmp.") == name.size() - 11) {
        fs::remove(e.path(), ec);
      }
    }
  }
}

// ---- Per image -----------------------------------------------------------------------------

struct ImageRecord {
  bool done = false;
  bool resumed = false;
  std::string label_row;
  std::string annotation;  // COCO annotation as JSON text; empty when the object is out of view
  std::vector<std::pair<std::string, std::string>> files;  // relative path, sha256
  int grasps = 0;
  double render_seconds = 0, grasp_seconds = 0;
};

struct Context {
  const DatasetRequest* request = nullptr;
  std::string identity;
  std::unique_ptr<render::Renderer> renderer;
  std::vector<ObjectPtr> objects;                                       // by scene.object_index
  std::vector<std::shared_ptr<const physics::ObjectSurface>> surfaces;  // by scene.object_index
  std::vector<int> category_ids;                                        // by scene.object_index
  std::vector<int> finger_counts;                                       // 2, 3 or both
  trial::TrialSetup setup;
};

std::string record_path(const fs::path& out, int index) {
  return (out / kStateDir / "done" / (dataset_image_stem(index) + ".json")).string();
}

// A record of an earlier run, trusted only if it parses, belongs to this configuration and every
// file it names still hashes to the recorded value.
std::optional<ImageRecord> load_record(const fs::path& out, int index,
                                       const std::string& identity) {
  const auto text = read_if_exists(record_path(out, index));
  if (!text) return std::nullopt;
  const json j = json::parse(*text, nullptr, false);
  if (!j.is_object() || j.value("schema", 0) != kDatasetSchema ||
      j.value("image_id", -1) != index || j.value("config_identity_sha256", "") != identity ||
      !j.contains("label_row") || !j["label_row"].is_string() || !j.contains("files") ||
      !j["files"].is_object() || !j.contains("annotation") ||
      !(j["annotation"].is_null() || j["annotation"].is_object())) {
    return std::nullopt;
  }
  ImageRecord r;
  for (const auto& [rel, sha] : j["files"].items()) {
    if (!sha.is_string()) return std::nullopt;
    const auto bytes = read_if_exists(out / rel);
    if (!bytes || sha256_hex(*bytes) != sha.get<std::string>()) return std::nullopt;
    r.files.emplace_back(rel, sha.get<std::string>());
  }
  if (r.files.size() != 3) return std::nullopt;
  r.label_row = j["label_row"].get<std::string>();
  r.annotation = j["annotation"].is_null() ? std::string() : j["annotation"].dump();
  r.done = true;
  r.resumed = true;
  return r;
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
  const Segmentation& seg = obs.segmentation;
  const double hand_x = obs.hand_center_xy.x(), hand_y = obs.hand_center_xy.y();
  rec.render_seconds = seconds_since(t0);

  t0 = std::chrono::steady_clock::now();
  struct Done {
    int fingers;
    physics::GraspResult result;
  };
  std::vector<Done> grasps;
  for (int fingers : ctx.finger_counts) {
    grasps.push_back({fingers, trial::run_native_trial(ctx.setup, ts, obs, fingers).grasp});
  }
  rec.grasp_seconds = seconds_since(t0);
  rec.grasps = static_cast<int>(grasps.size());
  size_t best = 0;
  for (size_t i = 1; i < grasps.size(); ++i) {
    if (better_grasp(grasps[i].result, grasps[i].fingers, grasps[best].result,
                     grasps[best].fingers)) {
      best = i;
    }
  }

  // The image triple, each file atomically.
  const std::string stem = dataset_image_stem(scene.index);
  const std::pair<std::string, std::string> outputs[3] = {
      {"images/" + stem + ".png", encode_png(obs.rgb)},
      {"depth/" + stem + ".png", encode_png(obs.depth_mm)},
      {"masks/" + stem + ".png", encode_png(obs.mask)}};
  for (const auto& [rel, bytes] : outputs) {
    write_file_atomic(req.out / rel, bytes);
    rec.files.emplace_back(rel, sha256_hex(bytes));
  }

  // COCO annotation (none when the object is out of view).
  int bbox[4] = {0, 0, 0, 0};
  int64_t area = 0;
  const bool visible = mask_bbox(obs.mask, bbox, &area);
  const int category = ctx.category_ids[scene.object_index];
  if (visible) {
    json a;
    a["id"] = scene.index + 1;  // COCOeval uses 0 as "unmatched": annotation ids start at 1
    a["image_id"] = scene.index;
    a["category_id"] = category;
    a["bbox"] = {bbox[0], bbox[1], bbox[2], bbox[3]};
    a["area"] = area;
    a["iscrowd"] = 0;
    a["segmentation"] = {{"size", {obs.mask.height, obs.mask.width}},
                         {"counts", mask_to_rle_counts(obs.mask)}};
    rec.annotation = a.dump();
  }

  // labels.csv row.
  const physics::GraspResult& primary = grasps[best].result;
  auto mu0_text = [](const physics::GraspResult& r) {
    return r.mu0 ? num(*r.mu0, 6) : std::string();
  };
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
      num(hand_x, 6),
      num(hand_y, 6),
      seg.found ? "1" : "0",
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
  rec.label_row = join_row(f);

  // The done marker, written last: its presence (with matching hashes) means the triple is
  // complete.
  json r;
  r["schema"] = kDatasetSchema;
  r["image_id"] = scene.index;
  r["config_identity_sha256"] = ctx.identity;
  r["label_row"] = rec.label_row;
  r["annotation"] = rec.annotation.empty() ? json() : json::parse(rec.annotation);
  json files = json::object();
  for (const auto& [rel, sha] : rec.files) files[rel] = sha;
  r["files"] = files;
  write_file_atomic(record_path(req.out, scene.index), r.dump() + "\n");
  rec.done = true;
  return rec;
}

}  // namespace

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

DatasetSummary write_dataset(const DatasetRequest& request) {
  const auto t_start = std::chrono::steady_clock::now();
  const ExperimentConfig& config = request.config;
  const fs::path& out = request.out;

  // Everything that can be bad input is checked before any work or output.
  Context ctx;
  ctx.request = &request;
  ctx.identity = identity_of(config);
  ctx.renderer = std::make_unique<render::Renderer>(config.render);
  ctx.setup = trial_setup(config);
  const char up = config.scene.mesh_up.empty() ? 'z' : config.scene.mesh_up[0];
  std::vector<std::string> category_names;
  for (size_t i = 0; i < config.scene.objects.size(); ++i) {
    const std::string& name = config.scene.objects[i];
    const double scale = is_builtin_object(name) ? 1.0 : config.scene.mesh_scale;
    ctx.objects.push_back(mesh::resolve_object(name, scale, up, "scene.objects"));
    ctx.surfaces.push_back(physics::build_object_surface(*ctx.objects.back()));
    // One category per distinct configured object, ids from 1 in configuration order.
    auto it = std::find(category_names.begin(), category_names.end(), name);
    if (it == category_names.end()) {
      category_names.push_back(name);
      ctx.category_ids.push_back(static_cast<int>(category_names.size()));
    } else {
      ctx.category_ids.push_back(static_cast<int>(it - category_names.begin()) + 1);
    }
  }
  if (config.fingers.choose()) {
    ctx.finger_counts = {2, 3};
  } else {
    ctx.finger_counts = {config.fingers.value};
  }
  const std::vector<Scene> scenes = plan_scenes(config);

  prepare_out_dir(out);
  const fs::path state = out / kStateDir;
  make_dirs(state / "done");
  const FolderLock lock = lock_dataset(state / "lock");
  check_identity(out, ctx.identity);
  for (const char* sub : {"images", "depth", "masks"}) make_dirs(out / sub);
  remove_stale_temporaries(out);
  write_file_atomic(state / "config.sha256", ctx.identity + "\n");
  // A fresh (non-resumed) run starts over: earlier records of this configuration are dropped.
  if (!request.resume) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(state / "done", ec)) fs::remove(e.path(), ec);
  }

  const int n = static_cast<int>(scenes.size());
  std::vector<ImageRecord> records(static_cast<size_t>(n));
  const int jobs = std::max(1, std::min(resolve_jobs(request.jobs), n));

  std::atomic<int> finished{0};
  parallel_for(jobs, static_cast<size_t>(n), [&](size_t i) {
    std::optional<ImageRecord> kept;
    if (request.resume) kept = load_record(out, static_cast<int>(i), ctx.identity);
    records[i] = kept ? std::move(*kept) : make_image(ctx, scenes[i]);
    const int k = finished.fetch_add(1) + 1;
    log_info("dataset: ", k, "/", n, " images");
  });

  // Assemble labels.csv, coco.json and the manifest from the records, in scene order.
  DatasetSummary summary;
  summary.images = n;
  summary.jobs = jobs;
  std::string labels = join_row(dataset_label_columns());
  json images = json::array(), annotations = json::array(), categories = json::array();
  json files = json::object();
  for (int i = 0; i < n; ++i) {
    const ImageRecord& r = records[static_cast<size_t>(i)];
    labels += r.label_row;
    json im;
    im["id"] = i;
    im["file_name"] = dataset_image_stem(i) + ".png";
    im["width"] = config.render.width;
    im["height"] = config.render.height;
    im["depth_file"] = "depth/" + dataset_image_stem(i) + ".png";
    im["mask_file"] = "masks/" + dataset_image_stem(i) + ".png";
    images.push_back(std::move(im));
    if (!r.annotation.empty()) {
      annotations.push_back(json::parse(r.annotation));
      ++summary.annotations;
    }
    for (const auto& [rel, sha] : r.files) files[rel] = sha;
    if (r.resumed) {
      ++summary.resumed;
    } else {
      ++summary.written;
    }
    summary.grasps += r.grasps;
    summary.render_seconds += r.render_seconds;
    summary.grasp_seconds += r.grasp_seconds;
  }
  for (size_t c = 0; c < category_names.size(); ++c) {
    categories.push_back({{"id", static_cast<int>(c) + 1},
                          {"name", category_names[c]},
                          {"supercategory", "object"}});
  }
  json coco;
  coco["info"] = {{"description", "graspcue dataset"},
                  {"version", kVersion},
                  {"schema", kDatasetSchema},
                  {"seed", config.seed}};
  coco["licenses"] = json::array();
  coco["images"] = std::move(images);
  coco["annotations"] = std::move(annotations);
  coco["categories"] = std::move(categories);
  const std::string coco_text = coco.dump() + "\n";
  write_file_atomic(out / "labels.csv", labels);
  write_file_atomic(out / "coco.json", coco_text);
  files["labels.csv"] = sha256_hex(labels);
  files["coco.json"] = sha256_hex(coco_text);

  summary.seconds = seconds_since(t_start);
  json m;
  m["schema"] = kDatasetSchema;
  m["kind"] = kKind;
  m["program"] = "graspcue";
  m["program_version"] = kVersion;
  m["seed"] = config.seed;
  m["config"] = request.config_toml;
  m["config_origin"] = request.config_origin;
  m["config_identity_sha256"] = ctx.identity;
  m["images"] = n;
  m["annotations"] = summary.annotations;
  m["fingers"] = ctx.finger_counts;
  m["rgb"] = {{"folder", "images"}, {"format", "PNG, 8-bit sRGB, 3 channels (RGB)"}};
  m["depth"] = {{"folder", "depth"},
                {"format", "PNG, 16-bit unsigned, 1 channel"},
                {"units", "mm"},
                {"scale_m_per_unit", 0.001},
                {"meaning", "distance from the camera along the optical axis, pixel-centre ray"}};
  m["masks"] = {{"folder", "masks"}, {"format", "PNG, 8-bit, 1 channel, 255 on the object"}};
  m["files"] = std::move(files);
  m["created_utc"] = utc_now();
  m["out"] = fs::absolute(out).string();
  m["jobs"] = jobs;
  m["seconds"] = summary.seconds;
  m["resumed_images"] = summary.resumed;
  write_file_atomic(out / "manifest.json", m.dump(2) + "\n");
  return summary;
}

}  // namespace graspcue::app
