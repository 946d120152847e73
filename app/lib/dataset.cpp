#include "app/lib/dataset.h"

// `graspcue dataset` (docs/datasets.md): sets up the run, makes (or keeps) every image in
// parallel and assembles labels.csv, coco.json and manifest.json from the records in scene order.
// The folder bookkeeping is in dataset_folder.cpp, one image in dataset_image.cpp.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/lib/dataset_parts.h"
#include "app/lib/parallel.h"
#include "app/version.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/log.h"
#include "core/sha256.h"
#include "physics/grasp.h"

namespace graspcue::app {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace dataset_parts;

namespace {

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// Everything that can be bad input, checked before any work or output: the renderer, the trial
// setup, every object with its surface and category (one per distinct configured object, ids from
// 1 in configuration order, named in `category_names`) and the finger counts.
void make_context(const DatasetRequest& request, Context& ctx,
                  std::vector<std::string>& category_names) {
  const ExperimentConfig& config = request.config;
  ctx.request = &request;
  ctx.identity = identity_of(config);
  ctx.renderer = std::make_unique<render::Renderer>(config.render);
  ctx.setup = trial_setup(config);
  for (size_t i = 0; i < config.scene.objects.size(); ++i) {
    const std::string& name = config.scene.objects[i];
    ctx.objects.push_back(resolve_scene_object(config, name));
    trial::check_tip_height(*ctx.objects.back(), config.grasp);
    ctx.surfaces.push_back(physics::build_object_surface(*ctx.objects.back()));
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
}

// The locked folder made ready: the image folders, no stale temporaries, this configuration's
// identity; a fresh (non-resumed) run starts over, so earlier records of this configuration are
// dropped.
void prepare_state(const fs::path& out, const ExperimentConfig& config, const std::string& identity,
                   bool resume) {
  const fs::path state = out / kStateDir;
  check_identity(out, identity);
  for (const std::string& sub : image_folders(config.dataset)) make_dirs(out / sub);
  remove_stale_temporaries(out);
  write_file_atomic(state / "config.sha256", identity + "\n");
  if (!resume) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(state / "done", ec)) fs::remove(e.path(), ec);
  }
}

// A JSON object keyed by image id (as text, in image order: BOP's scene files), one entry per
// line.
std::string keyed_by_image(const std::vector<std::pair<int, json>>& entries) {
  std::string text = "{";
  for (size_t i = 0; i < entries.size(); ++i) {
    text += (i ? ",\n  " : "\n  ") + json(std::to_string(entries[i].first)).dump() + ": " +
            entries[i].second.dump();
  }
  return text + (entries.empty() ? "}\n" : "\n}\n");
}

void put(const fs::path& out, const std::string& rel, const std::string& text, json& files) {
  write_file_atomic(out / rel, text);
  files[rel] = sha256_hex(text);
}

// The BOP files assembled at the end (docs/datasets.md, "BOP"): the scene's scene_camera.json,
// scene_gt.json and scene_gt_info.json from the records, camera.json, and the models.
void write_bop(const fs::path& out, const Context& ctx, const std::vector<ImageRecord>& records,
               json& files) {
  std::vector<std::pair<int, json>> cameras, gts, infos;
  for (size_t i = 0; i < records.size(); ++i) {
    const json& meta = records[i].meta;
    const int id = static_cast<int>(i);
    cameras.emplace_back(id, json{{"cam_K", meta["camera"]["cam_K"]},
                                  {"cam_R_w2c", meta["camera"]["cam_R_w2c"]},
                                  {"cam_t_w2c", meta["camera"]["cam_t_w2c"]},
                                  {"depth_scale", 1.0}});
    gts.emplace_back(id, meta["bop_gt"]);
    infos.emplace_back(id, meta["bop_gt_info"]);
  }
  const std::string scene = kBopScene;
  put(out, scene + "/scene_camera.json", keyed_by_image(cameras), files);
  put(out, scene + "/scene_gt.json", keyed_by_image(gts), files);
  put(out, scene + "/scene_gt_info.json", keyed_by_image(infos), files);

  const render::Camera& cam = ctx.renderer->camera();
  json camera;  // the straight-down camera's intrinsics (per-image ones in scene_camera.json)
  camera["cx"] = cam.cx;
  camera["cy"] = cam.cy;
  camera["depth_scale"] = 1.0;
  camera["fx"] = cam.focal_px;
  camera["fy"] = cam.focal_px;
  camera["height"] = cam.height;
  camera["width"] = cam.width;
  put(out, "bop/camera.json", camera.dump(2) + "\n", files);

  // One model per object id (the first configured object of each).
  std::vector<std::pair<int, json>> infos_by_id;
  for (size_t k = 0; k < ctx.objects.size(); ++k) {
    const int id = ctx.category_ids[k];
    if (std::any_of(infos_by_id.begin(), infos_by_id.end(),
                    [&](const auto& e) { return e.first == id; })) {
      continue;
    }
    char name[32];
    std::snprintf(name, sizeof name, "obj_%06d.ply", id);
    put(out, std::string("bop/models/") + name, bop_model_ply(*ctx.objects[k]), files);
    infos_by_id.emplace_back(id, bop_model_info(*ctx.objects[k]));
  }
  put(out, "bop/models/models_info.json", keyed_by_image(infos_by_id), files);
}

// labels.csv and coco.json (when configured) from the records, in scene order, with their hashes
// added to `files` (which collects every file of the dataset); fills the summary's counts.
void write_labels_and_coco(const fs::path& out, const ExperimentConfig& config,
                           const std::vector<ImageRecord>& records,
                           const std::vector<std::string>& category_names, json& files,
                           DatasetSummary& summary) {
  const int n = static_cast<int>(records.size());
  std::string labels = join_row(dataset_label_columns());
  json images = json::array(), annotations = json::array(), categories = json::array();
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
    im["instance_file"] = "instances/" + dataset_image_stem(i) + ".png";
    for (const auto& [key, value] : r.meta["camera"].items()) im[key] = value;
    images.push_back(std::move(im));
    for (const json& a : r.meta["annotations"]) {
      json an = a;
      an["id"] = ++summary.annotations;  // COCOeval uses 0 as "unmatched": ids start at 1
      annotations.push_back(std::move(an));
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
  write_file_atomic(out / "labels.csv", labels);
  files["labels.csv"] = sha256_hex(labels);
  if (!config.dataset.wants("coco")) return;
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
  write_file_atomic(out / "coco.json", coco_text);
  files["coco.json"] = sha256_hex(coco_text);
}

void write_manifest(const DatasetRequest& request, const Context& ctx,
                    const DatasetSummary& summary, json files) {
  const ExperimentConfig& config = request.config;
  json m;
  m["schema"] = kDatasetSchema;
  m["kind"] = kKind;
  m["program"] = "graspcue";
  m["program_version"] = kVersion;
  m["seed"] = config.seed;
  m["config"] = request.config_toml;
  m["config_origin"] = request.config_origin;
  m["config_identity_sha256"] = ctx.identity;
  m["images"] = summary.images;
  m["annotations"] = summary.annotations;
  m["fingers"] = ctx.finger_counts;
  m["formats"] = config.dataset.format;
  m["rgb"] = {{"folder", "images"}, {"format", "PNG, 8-bit sRGB, 3 channels (RGB)"}};
  m["depth"] = {{"folder", "depth"},
                {"format", "PNG, 16-bit unsigned, 1 channel"},
                {"units", "mm"},
                {"scale_m_per_unit", 0.001},
                {"meaning", "distance from the camera along the optical axis, pixel-centre ray"}};
  m["masks"] = {{"folder", "masks"},
                {"format",
                 "PNG, 8-bit, 1 channel, 255 on an object (the union of the visible "
                 "masks)"}};
  m["instances"] = {{"folder", "instances"},
                    {"format", "PNG, 16-bit unsigned, 1 channel: 0 = table, k = instance k - 1"}};
  if (config.dataset.wants("bop")) {
    m["bop"] = {{"root", "bop"},
                {"scene", kBopScene},
                {"depth_scale", 1.0},
                {"models", "bop/models"},
                {"units", "mm"}};
  }
  m["files"] = std::move(files);
  m["created_utc"] = utc_now();
  m["out"] = fs::absolute(request.out).string();
  m["jobs"] = summary.jobs;
  m["seconds"] = summary.seconds;
  m["resumed_images"] = summary.resumed;
  write_file_atomic(request.out / "manifest.json", m.dump(2) + "\n");
}

}  // namespace

DatasetSummary write_dataset(const DatasetRequest& request) {
  const auto t_start = std::chrono::steady_clock::now();
  const ExperimentConfig& config = request.config;
  const fs::path& out = request.out;
  if (!config.grasp.hold_test && config.dataset.grasps) {
    throw BadInput(
        "grasp.hold_test: a dataset labels every grasp's stability, so it must be true here "
        "(or set dataset.grasps = false)");
  }

  Context ctx;
  std::vector<std::string> category_names;
  make_context(request, ctx, category_names);
  const std::vector<Scene> scenes = plan_scenes(config);
  // Every image's objects, before anything is written: objects that do not fit are bad input.
  ctx.placements = place_scenes(config, scenes, ctx.objects, ctx.surfaces);

  prepare_out_dir(out);
  make_dirs(out / kStateDir / "done");
  const FolderLock lock = lock_dataset(out / kStateDir / "lock");
  prepare_state(out, config, ctx.identity, request.resume);

  const int n = static_cast<int>(scenes.size());
  std::vector<ImageRecord> records(static_cast<size_t>(n));
  const int jobs = std::max(1, std::min(resolve_jobs(request.jobs), n));

  std::atomic<int> finished{0};
  parallel_for(jobs, static_cast<size_t>(n), [&](size_t i) {
    std::optional<ImageRecord> kept;
    if (request.resume)
      kept = load_record(out, static_cast<int>(i), ctx.identity, config.dataset.wants("bop"));
    records[i] = kept ? std::move(*kept) : make_image(ctx, scenes[i]);
    const int k = finished.fetch_add(1) + 1;
    log_info("dataset: ", k, "/", n, " images");
  });

  DatasetSummary summary;
  summary.images = n;
  summary.jobs = jobs;
  json files = json::object();
  write_labels_and_coco(out, config, records, category_names, files, summary);
  if (config.dataset.wants("bop")) write_bop(out, ctx, records, files);
  summary.seconds = seconds_since(t_start);
  write_manifest(request, ctx, summary, std::move(files));
  return summary;
}

}  // namespace graspcue::app
