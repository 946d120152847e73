#pragma once
// `graspcue dataset`: a labelled image dataset for other tools (docs/datasets.md).
//
// For every scene of plan_scenes(config), photographed by the straight-down camera or one with a
// tilt and yaw drawn per image (dataset.camera_*): the overhead image (RGB), its depth map (16-bit
// PNG, millimetres along the optical axis), the renderer's object mask and instance-id mask; per
// object instance (today one per image) its id, pose, visible mask (the image's hit ids) and full
// mask (the instance rendered alone); the native grasp of every configured finger count
// (grasp.fingers 2 or 3; "choose" runs both), started at a random orientation from Rng(seed,
// scene, kNativeStart, fingers) with the hand centred by visual servoing (the image centroid, as
// inside an experiment); one labels.csv row per instance; COCO instances and/or the BOP format
// (dataset.format); a manifest with the SHA-256 of every file.
//
// Durability: each image's files are written atomically, then a per-image record
// (DIR/.graspcue/done/NNNNNN.json, also atomic) marks it done; --resume keeps every image whose
// record parses and whose files still hash to the recorded values, and redoes the rest.
// labels.csv, coco.json, BOP's scene files and models, and manifest.json are assembled from the
// records at the end, in scene order, so the result does not depend on --jobs, on interruptions or
// on the order of work.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/lib/experiment_config.h"
#include "core/image.h"
#include "render/renderer.h"

namespace graspcue::app {

// Version of the dataset layout (manifest.json "schema"); bump on any incompatible change.
// 2: instances (instance-id masks, one labels.csv row and COCO annotation per instance), BOP.
inline constexpr int kDatasetSchema = 2;

struct DatasetRequest {
  ExperimentConfig config;
  std::string config_toml;    // config_to_toml(config): saved in the manifest and the state
  std::string config_origin;  // what the config came from (file path or built-in), manifest only
  std::filesystem::path out;
  bool resume = false;
  int jobs = 0;  // scenes in parallel; 0 = hardware threads. Results never depend on it.
};

struct DatasetSummary {
  int images = 0;   // images in the dataset
  int written = 0;  // images computed by this run
  int resumed = 0;  // images kept from an earlier run (--resume)
  int annotations = 0;
  int grasps = 0;  // grasps simulated by this run
  double seconds = 0;
  double render_seconds = 0;  // summed over workers (scene + empty table renders)
  double grasp_seconds = 0;   // summed over workers
  int jobs = 1;
};

// Writes (or resumes) the dataset. Throws BadInput for an unusable --out (not a folder, not
// writable, another configuration's dataset, locked by a live process), RunFailure for I/O errors
// while writing.
DatasetSummary write_dataset(const DatasetRequest& request);

// --- Pieces with known answers (unit-tested) ----------------------------------------------------

// COCO uncompressed RLE of a mask (pixel != 0 is foreground): run lengths in column-major order
// (down the first column, then the next), starting with the background run (possibly 0), as
// pycocotools' frPyObjects / decode expect for {"size": [height, width], "counts": [...]}.
std::vector<uint32_t> mask_to_rle_counts(const Image8& mask);

// Tight bounding box of the foreground as COCO [x, y, w, h] in pixels (x = column of the first
// foreground column, w = number of columns spanned), and the foreground pixel count (COCO
// "area"). Returns false (and leaves the outputs alone) when the mask is empty.
bool mask_bbox(const Image8& mask, int bbox[4], int64_t* area);

// Column names of labels.csv, in order.
const std::vector<std::string>& dataset_label_columns();

// ---- BOP (docs/datasets.md, "BOP") -------------------------------------------------------------

// The BOP model frame of an object: its own frame shifted to the centre of the mesh's bounding
// box (BOP: z up, origin at the box centre), so the origin sits at half the object's height.
// Returns that centre in the object frame (metres).
Eigen::Vector3d bop_model_origin(const ObjectModel& object);

// The pose of the model in the camera: p_cam = r p_model + t_mm (BOP cam_R_m2c row-major, and
// cam_t_m2c in millimetres) for the object resting on the table at `pose`.
struct BopPose {
  std::array<double, 9> r{};
  std::array<double, 3> t_mm{};
};
BopPose bop_model_to_camera(const render::Camera& camera, const ObjectModel& object,
                            const Pose2D& pose);

// The object as an ASCII PLY in millimetres in the BOP model frame, with normals (each triangle
// with its own vertices and its face normal).
std::string bop_model_ply(const ObjectModel& object);

// The models_info.json entry: diameter (largest vertex distance), min_x/y/z, size_x/y/z (mm),
// symmetries_discrete (4 x 4 row-major, mm) and symmetries_continuous ({axis, offset}) where
// known (the convex built-ins; none for meshes and extruded polygons).
nlohmann::json bop_model_info(const ObjectModel& object);

// The intrinsic matrix K, row-major (pixels; BOP cam_K).
std::array<double, 9> camera_matrix(const render::Camera& camera);

// File stem of image i: six digits, zero-padded ("000042"); wider past 999999.
std::string dataset_image_stem(int index);

}  // namespace graspcue::app
