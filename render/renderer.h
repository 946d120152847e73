#pragma once
// Overhead camera images of objects on a textured table: a small path tracer over Embree 3
// (wrapped privately in render/embree_scene.cpp) followed by a sensor model.
//
// Conventions (CONTRACT.md): a pinhole camera hangs camera_height_m above the world origin and
// looks straight down; world +x is image right (columns), world +y is image up (towards row 0), yaw
// is counterclockwise seen from above. At the defaults, 320 x 240 pixels see 0.32 m x 0.24 m of the
// table surface (1 mm per pixel at z = 0).
//
// Determinism: every random number is drawn from a stream keyed by (seed, trial, exposure index,
// pixel, sample), so the same keys give the same bytes whatever the thread count. A trial takes two
// exposures: 0, the scene, and 1, the empty table that visual servoing differences against. They
// are two real exposures: neither path samples nor sensor noise are shared, so |image - empty|
// carries the noise of two independent draws away from the object (docs/rendering.md,
// "Determinism").
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/image.h"
#include "core/object.h"
#include "core/options.h"

namespace graspcue::render {

struct RenderOptions {
  // Image and sampling.
  int width = 320;
  int height = 240;
  int spp = 16;         // samples per pixel (stratified)
  int max_bounces = 3;  // indirect bounces at most (Russian roulette from the second one)
  int threads = 0;      // 0 = all hardware threads; results never depend on it
  // Sensor model (applied after rendering; noise = 0 turns all of it off).
  double noise = 4.0;            // read noise: std of additive Gaussian noise, 8-bit grey levels
  double photon_gain = 10000.0;  // electrons at full scale (linear 1.0): photon (Poisson) noise
  double blur_sigma_px = 0.5;    // optical blur before the sensor (Gaussian, pixels; 0 = none)
  double exposure = 1.0;         // linear scale from scene radiance to sensor full scale
  // Camera intrinsics.
  double camera_height_m = 1.0;
  double view_width_m = 0.32;    // width of table surface (z = 0) seen across the image width
  double principal_dx_px = 0.0;  // principal point offset from the image centre (+ = right)
  double principal_dy_px = 0.0;  // (+ = down)
  // Light: a square emitter facing down, roughly above the table (soft shadows).
  double light_height_m = 1.2;
  double light_size_m = 0.6;
  double light_x_m = -0.03;  // slightly offset so the shadow falls a little to the lower right
  double light_y_m = 0.04;
  double light_radiance = 9.0;     // white emitter radiance (linear)
  double ambient_radiance = 0.12;  // the room: radiance of every ray that escapes upwards
  // Materials.
  std::string table_texture = "wood";   // "wood" | "cloth" | "flat"
  double table_albedo = 0.14;           // mean luma albedo of the table (dark, for object contrast)
  double texture_contrast = 0.35;       // relative albedo variation of the table texture
  double object_gloss = 0.02;           // weight of the glossy (Phong) lobe of object materials
  double object_gloss_exponent = 40.0;  // Phong exponent of the glossy lobe

  template <class V>
  void visit(V& v) {
    v.field("width", width, "image width, pixels", 8, 4096);
    v.field("height", height, "image height, pixels", 8, 4096);
    v.field("spp", spp, "path-traced samples per pixel (stratified)", 1, 4096);
    v.field("max_bounces", max_bounces,
            "indirect bounces at most (Russian roulette after the first)", 1, 16);
    v.field("threads", threads, "render threads (0 = all); images do not depend on it", 0, 256);
    v.field("noise", noise, "read noise std in 8-bit grey levels; 0 turns the sensor model off",
            0.0, 64.0);
    v.field("photon_gain", photon_gain, "electrons at full scale (photon noise ~ 1/sqrt)", 10.0,
            1e8);
    v.field("blur_sigma_px", blur_sigma_px, "optical blur (Gaussian sigma, pixels; 0 = none)", 0.0,
            8.0);
    v.field("exposure", exposure, "scale from scene radiance to sensor full scale", 0.01, 100.0);
    v.field("camera_height_m", camera_height_m, "camera height above the table", 0.1, 10.0);
    v.field("view_width_m", view_width_m, "table width seen across the image width", 0.01, 10.0);
    v.field("principal_dx_px", principal_dx_px, "principal point offset, pixels right", -4096.0,
            4096.0);
    v.field("principal_dy_px", principal_dy_px, "principal point offset, pixels down", -4096.0,
            4096.0);
    v.field("light_height_m", light_height_m, "height of the area light", 0.2, 10.0);
    v.field("light_size_m", light_size_m, "side of the square area light (soft shadows)", 0.01,
            5.0);
    v.field("light_x_m", light_x_m, "area light centre x", -5.0, 5.0);
    v.field("light_y_m", light_y_m, "area light centre y", -5.0, 5.0);
    v.field("light_radiance", light_radiance, "area light radiance (linear)", 0.0, 1e4);
    v.field("ambient_radiance", ambient_radiance, "radiance of the room (escaped rays)", 0.0,
            100.0);
    v.field("table_texture", table_texture, "procedural table texture",
            std::vector<std::string>{"wood", "cloth", "flat"});
    v.field("table_albedo", table_albedo, "mean albedo (luma) of the table", 0.0, 1.0);
    v.field("texture_contrast", texture_contrast, "relative albedo variation of the table", 0.0,
            1.0);
    v.field("object_gloss", object_gloss, "weight of the objects' glossy lobe", 0.0, 1.0);
    v.field("object_gloss_exponent", object_gloss_exponent, "Phong exponent of the glossy lobe",
            1.0, 10000.0);
  }

  // The ranges of visit() and the rules between fields (width x height x spp at most 2e9
  // samples); false with *error naming `prefix`key (docs/configuration.md, "Validation").
  bool IsValid(std::string* error, const std::string& prefix = "render.") const;
};

// The exposures of one trial (the exposure index keys the path samples and the sensor noise).
constexpr uint32_t kSceneExposure = 0;       // the scene image the learner sees
constexpr uint32_t kEmptyTableExposure = 1;  // the empty table, for segmentation by differencing

// The index of a per-pixel stream of one exposure: the exposure in the high 32 bits, the pixel
// (row * width + col, below 2^24) in the low ones; exposure 0 is the pixel index itself.
constexpr uint64_t exposure_stream_index(uint32_t exposure_index, uint64_t pixel) {
  return (static_cast<uint64_t>(exposure_index) << 32) | pixel;
}

struct RenderOutput {
  Image8 rgb;        // 3 channels, sRGB-encoded, degraded by the sensor model
  Image16 depth_mm;  // distance along the optical axis, millimetres (pixel-centre rays)
  Image8 mask;       // 255 where the pixel-centre ray hits an object, else 0
  // The hit id of the pixel-centre ray: 0 = the table (or nothing), k = the scene's object k - 1
  // (SceneDesc::object is 1, further_objects[j] is j + 2). The dataset's visible masks come from
  // it.
  Image16 hit_id;
  double seconds = 0.0;
  uint64_t rays = 0;  // rays traced (primary, shadow, bounce); 0 for a cached empty table
};

// The pinhole camera of a set of options: projections both ways. Pixel (col, row) has its centre at
// continuous image coordinates (col + 0.5, row + 0.5).
//
// Pose (docs/rendering.md, "Camera"): the options' camera hangs height_m above the world origin
// and looks straight down (world +x image right, world +y image up). looking_at_table() gives a
// camera turned by a yaw about the vertical and tilted away from it, still looking at the table
// origin from height_m away (datasets only). Frames as OpenCV and BOP: camera x = image right,
// y = image down, z = the optical axis; a world point p has camera coordinates R_w2c p + t_w2c.
struct Camera {
  double height_m = 1.0, focal_px = 1000.0, cx = 160.0, cy = 120.0;
  int width = 320, height = 240;
  // The straight-down camera keeps its own (exactly the old) formulas in project, pixel_to_table
  // and the renderer, so default images stay byte-identical; any other pose uses the general ones.
  bool straight_down = true;
  double tilt_deg = 0.0, yaw_deg = 0.0;
  std::array<double, 9> r_w2c = {1, 0, 0, 0, -1, 0, 0, 0, -1};  // row-major; rows = camera axes
  std::array<double, 3> position = {0, 0, 1};                   // camera centre, world (m)

  explicit Camera(const RenderOptions& o);
  // The options' camera turned by yaw_deg (counterclockwise seen from above: the image content
  // turns clockwise) and tilted by tilt_deg away from straight down, towards the image's lower
  // edge, about the horizontal axis through the table origin: it stays height_m from the origin,
  // looks at it, and its image x axis stays horizontal (no roll). tilt = yaw = 0 is Camera(o).
  static Camera looking_at_table(const RenderOptions& o, double tilt_deg, double yaw_deg);

  // Continuous image coordinates (u right, v down) of a world point.
  void project(double x, double y, double z, double* u, double* v) const;
  // Camera coordinates (m) of a world point: z is the depth along the optical axis.
  void to_camera(double x, double y, double z, double cam[3]) const;
  // t_w2c = -R_w2c * position (m).
  std::array<double, 3> t_w2c() const;
  // The table point (z = 0) seen at the centre of pixel (col, row); fractional indices allowed (an
  // image centroid given as mean column / row index maps to the table point under it). A pixel
  // whose ray misses the table (none within the supported tilt) gives the point at infinity's
  // direction clamped far away.
  void pixel_to_table(double col, double row, double* x, double* y) const;
};

// An object of a scene at its pose on the table (resting on it).
struct PlacedObject {
  ObjectPtr object;
  Pose2D pose;
};

struct SceneDesc {
  SceneDesc() = default;
  SceneDesc(ObjectPtr object_in, Pose2D pose_in, std::optional<Camera> camera_in = std::nullopt)
      : object(std::move(object_in)), pose(pose_in), camera(camera_in) {}
  ObjectPtr object;  // nullptr = the empty table (further_objects is then ignored)
  Pose2D pose;
  // The scene's further objects (datasets with several objects per scene,
  // docs/datasets.md, "Several objects per scene"): object k of this list is the scene's object
  // k + 1, hit id k + 2. Empty = one object, rendered exactly as always.
  std::vector<PlacedObject> further_objects;
  // The camera of this image; empty = the options' camera (Renderer::camera()). An image with
  // another camera is never taken from or put into the empty-table cache.
  std::optional<Camera> camera;
};

// The renderer's labels alone, from one pixel-centre ray per pixel (no path tracing): what the
// dataset's full (unoccluded) masks are rendered with, one instance at a time.
struct LabelRender {
  Image16 depth_mm;
  Image8 mask;
  Image16 hit_id;
};

// The linear image before the sensor (3 channels, scene radiance times exposure; 1.0 = full scale).
struct LinearRender {
  ImageF rgb;
  Image16 depth_mm;
  Image8 mask;
  Image16 hit_id;
  uint64_t rays = 0;
};

// Sensor model: blur, photon noise, sRGB encoding, read noise (the same draw in all three channels,
// so grey and every channel get `noise` grey levels), quantisation; seeded by (seed, trial,
// exposure index, pixel). noise == 0: no blur and no noise, only encoding and rounding.
Image8 apply_sensor(const ImageF& linear, const RenderOptions& options, uint64_t seed,
                    uint64_t trial, uint32_t exposure_index = kSceneExposure);

class LinearCache;

class Renderer {
 public:
  // Throws BadInput unless options.IsValid. With `cache` (linear_cache.h), path-traced images are
  // looked up there before they are traced and stored after: the bytes are the same either way.
  explicit Renderer(const RenderOptions& options,
                    std::shared_ptr<const LinearCache> cache = nullptr);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Thread-safe; the same (scene, seed, trial, exposure index) gives the same bytes for any thread
  // count. The object's BVH is built once per object (cached) and reused for every pose. The path
  // tracer's samples depend on (seed, exposure index, pixel, sample), the sensor noise on (seed,
  // trial, exposure index, pixel): the empty table (scene.object == nullptr) is path-traced once
  // per (seed, exposure index) and cached, so it costs only the sensor model (~15 ms at 320 x 240)
  // for every further trial, and its sensor noise is still its own in every trial.
  RenderOutput render(const SceneDesc& scene, uint64_t seed, uint64_t trial,
                      uint32_t exposure_index = kSceneExposure) const;
  // The path-traced linear image before the sensor model (never cached).
  LinearRender render_linear(const SceneDesc& scene, uint64_t seed,
                             uint32_t exposure_index = kSceneExposure) const;
  // render_linear through the cache given to the constructor (render_linear without one).
  LinearRender cached_linear(const SceneDesc& scene, uint64_t seed,
                             uint32_t exposure_index = kSceneExposure) const;
  const LinearCache* cache() const { return cache_.get(); }
  // Depth, mask and hit id of the pixel-centre rays only (exactly those of render()), without
  // the path tracer: about one ray per pixel.
  LabelRender render_labels(const SceneDesc& scene) const;
  // render_labels(scene).mask, tracing only the pixels whose centres can see an object: those
  // within a pixel of the box around the objects' projected vertices (a triangle in front of the
  // camera projects inside its vertices' hull). The dataset's full masks, one instance at a time.
  Image8 render_mask(const SceneDesc& scene) const;

  const RenderOptions& options() const { return options_; }
  const Camera& camera() const { return camera_; }

 private:
  // Pixels [x0, x1) x [y0, y1).
  struct PixelWindow {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  };
  // render_linear, or only the pixel-centre labels (render_labels) of the pixels in `window`
  // (nullptr: all; the others stay zero, and no colour image is made).
  LinearRender trace_image(const SceneDesc& scene, uint64_t seed, uint32_t exposure_index,
                           bool labels_only, const PixelWindow* window = nullptr) const;
  struct Impl;
  RenderOptions options_;
  Camera camera_;
  std::shared_ptr<const LinearCache> cache_;
  std::unique_ptr<Impl> impl_;
};

// Raw-Embree throughput limit for docs/performance.md: the same scene (table quad + object)
// entirely in Embree, primary + shadow + one bounce ray per sample, no shading. Returns rays
// traced.
struct RawTraceResult {
  uint64_t rays = 0;
  double seconds = 0.0;
  double checksum = 0.0;  // keeps the work observable
};
RawTraceResult trace_raw_embree(const SceneDesc& scene, const RenderOptions& options, uint64_t seed,
                                bool packets);

}  // namespace graspcue::render
