#pragma once
// The pieces of `graspcue dataset` (docs/datasets.md) shared by its files, not for other callers:
// dataset_folder.cpp keeps the output folder and the per-image records, dataset_image.cpp makes
// one image, dataset.cpp runs the scenes and assembles labels.csv, coco.json and the manifest.
#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/lib/dataset.h"
#include "app/lib/run_store.h"
#include "app/lib/scene_placement.h"
#include "app/lib/scene_plan.h"
#include "app/trial/trial.h"
#include "render/renderer.h"

namespace graspcue::app::dataset_parts {

inline constexpr const char* kStateDir = ".graspcue";
inline constexpr const char* kKind = "graspcue-dataset";

inline constexpr const char* kBopScene = "bop/train_pbr/000000";

// What one image contributed: its labels.csv rows, its entries of coco.json and the BOP scene
// files, and its files.
struct ImageRecord {
  bool done = false;
  bool resumed = false;
  std::string label_row;  // one row per instance, each ending in "\n"
  // {"camera": {cam_K, cam_R_w2c, cam_t_w2c (mm), camera_tilt_deg, camera_yaw_deg},
  //  "annotations": [COCO annotation without "id", one per instance in view],
  //  "bop_gt": [scene_gt.json entries], "bop_gt_info": [scene_gt_info.json entries]}
  // (the bop_* only when dataset.format has "bop"). Annotation ids are given at assembly.
  nlohmann::json meta = nlohmann::json::object();
  std::vector<std::pair<std::string, std::string>> files;  // relative path, sha256
  int grasps = 0;
  double render_seconds = 0, grasp_seconds = 0;
};

// What every image of a run shares.
struct Context {
  const DatasetRequest* request = nullptr;
  std::string identity;
  std::unique_ptr<render::Renderer> renderer;
  std::vector<ObjectPtr> objects;                                       // by scene.object_index
  std::vector<std::shared_ptr<const physics::ObjectSurface>> surfaces;  // by scene.object_index
  // COCO category id = BOP obj_id, 1-based per distinct configured object, by scene.object_index
  std::vector<int> category_ids;
  std::vector<int> finger_counts;  // 2, 3 or both
  trial::TrialSetup setup;
  // Each scene's objects (by scene index; scene_placement.h): one, the planned object at its
  // planned pose, unless scene.objects_per_scene asks for more.
  std::vector<std::vector<PlacedSlot>> placements;
};

// ---- Text (fixed formatting, so equal values always print equally) ----------------------------

std::string join_row(const std::vector<std::string>& fields);
double seconds_since(std::chrono::steady_clock::time_point t0);

// ---- The output folder and the per-image records (dataset_folder.cpp) --------------------------

// What a dataset's bytes depend on: the program version and the resolved configuration without
// the render thread count (which never changes an image).
std::string identity_of(ExperimentConfig config);
void prepare_out_dir(const std::filesystem::path& out);
// The dataset folder's lock (DIR/.graspcue/lock, run_store.h), held for the lifetime of the run.
FolderLock lock_dataset(const std::filesystem::path& lock_path);
// Refuses a folder that holds (part of) a dataset of another configuration.
void check_identity(const std::filesystem::path& out, const std::string& identity);
// Temporary files of write_file_atomic (".NAME.tmp.XXXXXX") that a killed run left behind; safe to
// remove while we hold the lock.
void remove_stale_temporaries(const std::filesystem::path& out);
// A record of an earlier run, trusted only if it parses, belongs to this configuration, holds
// every entry assembly reads and every file it names still hashes to the recorded value.
// `bop`: whether the configuration writes BOP (its records then carry the BOP entries).
std::optional<ImageRecord> load_record(const std::filesystem::path& out, int index,
                                       const std::string& identity, bool bop);
// The done marker of image `index`, written last: its presence (with matching hashes) means the
// triple is complete.
void write_record(const std::filesystem::path& out, int index, const std::string& identity,
                  const ImageRecord& rec);

// ---- One image (dataset_image.cpp) ------------------------------------------------------------

ImageRecord make_image(const Context& ctx, const Scene& scene);

// The camera of image `index`: empty (the straight-down camera) unless dataset.camera_* vary it;
// then tilt and yaw are drawn uniformly from Rng(seed, index, kDatasetCamera) in that order.
std::optional<render::Camera> dataset_camera(const ExperimentConfig& config, int index);

// Folders of the image files of the configured formats, relative to DIR.
std::vector<std::string> image_folders(const DatasetOptions& options);

}  // namespace graspcue::app::dataset_parts
