#pragma once
// Scenes with several objects (scene.objects_per_scene > 1, datasets only; docs/datasets.md,
// "Several objects per scene"): which objects an image holds and where they stand. Slot k of the
// image whose planned object is scene.objects[i] holds scene.objects[(i + k) mod n]; each object
// rests on the table at a yaw and a position drawn from Rng(seed, image, kScenePlacement), in slot
// order, and is kept when its whole outline stays in the image's view and its
// footprint is at least kPlacementGapM from every footprint placed before it. An object that
// finds no such pose in kPlacementDraws draws is bad input (the objects do not fit).
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "app/lib/experiment_config.h"
#include "app/lib/scene_plan.h"
#include "core/object.h"
#include "core/polygon.h"
#include "core/rng.h"
#include "physics/object_surface.h"
#include "physics/settle.h"
#include "render/renderer.h"

namespace graspcue::app {

// The smallest distance between the footprints of two objects of a scene.
inline constexpr double kPlacementGapM = 0.002;
// Pose draws per object before the placement gives up.
inline constexpr int kPlacementDraws = 200;

// An object's footprint: the convex hull of its vertices projected onto the table (object frame).
Polygon2 object_footprint(const ObjectModel& object);

// A polygon in the object frame moved to `pose` (rotated by the yaw, then shifted).
Polygon2 posed_polygon(const Polygon2& polygon, const Pose2D& pose);

// Whether two convex counterclockwise polygons are disjoint and at least `gap` apart: a
// separating-axis test on the edge normals of both (exact for convex polygons) rules out overlap,
// then the distance of disjoint convex polygons is the smallest distance from a vertex of one to
// an edge of the other.
bool convex_polygons_apart(const Polygon2& a, const Polygon2& b, double gap);
// The distance between two disjoint convex polygons (0 when they overlap or touch).
double convex_polygon_distance(const Polygon2& a, const Polygon2& b);

// The table seen by the straight-down camera of a set of render options: a point (x, y, z) of an
// object is in view when (x, y) * height_m / (height_m - z) lies in [x_min, x_max] x [y_min,
// y_max].
// With an image's own (tilted, turned) camera, positions are still drawn over the straight-down
// view, and a point is in view when the camera projects it into the image (docs/datasets.md,
// "Several objects per scene").
struct VisibleTable {
  double x_min = 0, x_max = 0, y_min = 0, y_max = 0;
  double camera_height_m = 1.0;
  std::optional<render::Camera> camera;  // the image's own camera, when it is not straight down
  explicit VisibleTable(const render::RenderOptions& options,
                        std::optional<render::Camera> image_camera = std::nullopt);
  // Whether every point of the prism over `footprint` (world) up to `top_m` is in view.
  bool holds(const Polygon2& footprint, double top_m) const;
};

// One object of an image: its index into scene.objects and its pose on the table.
struct PlacedSlot {
  int object_index = 0;
  Pose2D pose;
};

// What the placement knows of each configured object (by index into scene.objects).
struct PlacementObject {
  Polygon2 footprint;  // object_footprint()
  double top_m = 0;    // its height above the table
};
std::vector<PlacementObject> placement_objects(const std::vector<ObjectPtr>& objects);

// The `count` objects of image `image` whose slot 0 holds objects[first]: poses as described
// above. Throws BadInput naming scene.objects_per_scene when an object cannot be placed.
std::vector<PlacedSlot> place_objects(const std::vector<PlacementObject>& objects,
                                      const VisibleTable& table, int first, int count,
                                      uint64_t seed, int image);

// scene.allow_contact: slot 0 as in place_objects(); every later slot draws a pose as there (2 mm
// clear of the others, in view), then slides straight towards the centre of the nearest object
// placed before it until their footprints touch. Draws from `rng`; nullopt when an object finds
// no pose in kPlacementDraws draws.
std::optional<std::vector<PlacedSlot>> place_touching(const std::vector<PlacementObject>& objects,
                                                      const VisibleTable& table, int first,
                                                      int count, Rng& rng);

// What a settled scene must be to be kept: every object upright on its base and at rest
// (physics::SettleOutcome's largest tilt, height and speed below these).
inline constexpr double kSettledTiltDeg = 0.5;
inline constexpr double kSettledHeightM = 0.001;
inline constexpr double kSettledSpeedMps = 0.005;
bool settle_kept(const physics::SettleOutcome& rest);

// Every scene's objects (by scene index): with objects_per_scene = 1 the scene's planned object
// at its planned pose, else place_objects(); with scene.allow_contact, place_touching() dropped
// onto the table by physics::settle_on_table and kept when it settles upright in view (else
// placed anew from the same stream, Rng(seed, image, kScenePlacement, 1), up to kPlacementDraws
// times): the settled poses are the labels. Done before a dataset writes anything, so an image
// whose objects do not fit is bad input with nothing written. `surfaces[i]` is the simulated
// surface of objects[i] (the caller's, built once; the drop uses it).
using SurfacePtr = std::shared_ptr<const physics::ObjectSurface>;
std::vector<std::vector<PlacedSlot>> place_scenes(const ExperimentConfig& config,
                                                  const std::vector<Scene>& scenes,
                                                  const std::vector<ObjectPtr>& objects,
                                                  const std::vector<SurfacePtr>& surfaces);

}  // namespace graspcue::app
