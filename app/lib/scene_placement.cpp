// Several objects per scene (docs/datasets.md, "Several objects per scene"): footprints, the
// separating-axis test with a gap, and the seeded placement of an image's objects.
#include "app/lib/scene_placement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "app/lib/dataset_parts.h"
#include "core/angles.h"
#include "core/errors.h"
#include "core/rng.h"

namespace graspcue::app {
namespace {

// The projections of a polygon's vertices onto `axis`: [lo, hi].
void project(const Polygon2& p, const Eigen::Vector2d& axis, double* lo, double* hi) {
  *lo = std::numeric_limits<double>::infinity();
  *hi = -*lo;
  for (const Eigen::Vector2d& v : p) {
    const double s = v.dot(axis);
    *lo = std::min(*lo, s);
    *hi = std::max(*hi, s);
  }
}

// Whether an edge normal of `a` separates the two polygons (their projections do not overlap).
bool edge_separates(const Polygon2& a, const Polygon2& b) {
  const size_t n = a.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = a[(i + 1) % n] - a[i];
    const Eigen::Vector2d axis(e.y(), -e.x());  // outward for a counterclockwise polygon
    double a_lo, a_hi, b_lo, b_hi;
    project(a, axis, &a_lo, &a_hi);
    project(b, axis, &b_lo, &b_hi);
    if (a_hi < b_lo || b_hi < a_lo) return true;
  }
  return false;
}

double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                              const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// The smallest distance from a vertex of `a` to an edge of `b`.
double vertex_edge_distance(const Polygon2& a, const Polygon2& b) {
  double best = std::numeric_limits<double>::infinity();
  const size_t n = b.size();
  for (const Eigen::Vector2d& p : a) {
    for (size_t i = 0; i < n; ++i) {
      best = std::min(best, point_segment_distance(p, b[i], b[(i + 1) % n]));
    }
  }
  return best;
}

}  // namespace

Polygon2 object_footprint(const ObjectModel& object) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(object.mesh.vertices.size());
  for (const Eigen::Vector3d& v : object.mesh.vertices) points.emplace_back(v.x(), v.y());
  return convex_hull(std::move(points));
}

Polygon2 posed_polygon(const Polygon2& polygon, const Pose2D& pose) {
  const double yaw = deg_to_rad(pose.yaw_deg);
  const double c = std::cos(yaw), s = std::sin(yaw);
  Polygon2 out;
  out.reserve(polygon.size());
  for (const Eigen::Vector2d& p : polygon) {
    out.emplace_back(c * p.x() - s * p.y() + pose.x, s * p.x() + c * p.y() + pose.y);
  }
  return out;
}

namespace {
// No separating axis among the edge normals: the convex polygons overlap or touch.
bool overlap(const Polygon2& a, const Polygon2& b) {
  return !edge_separates(a, b) && !edge_separates(b, a);
}
}  // namespace

double convex_polygon_distance(const Polygon2& a, const Polygon2& b) {
  if (overlap(a, b)) return 0.0;
  return std::min(vertex_edge_distance(a, b), vertex_edge_distance(b, a));
}

bool convex_polygons_apart(const Polygon2& a, const Polygon2& b, double gap) {
  return !overlap(a, b) && convex_polygon_distance(a, b) >= gap;
}

VisibleTable::VisibleTable(const render::RenderOptions& options,
                           std::optional<render::Camera> image_camera)
    : camera(image_camera) {
  const render::Camera cam(options);
  // The table under the image's outer corners (pixel_to_table takes pixel-centre indices).
  cam.pixel_to_table(-0.5, cam.height - 0.5, &x_min, &y_min);
  cam.pixel_to_table(cam.width - 0.5, -0.5, &x_max, &y_max);
  camera_height_m = cam.height_m;
}

bool VisibleTable::holds(const Polygon2& footprint, double top_m) const {
  if (camera) {
    // The prism is convex and a projection keeps segments straight: its corners in front of the
    // camera and inside the image [0, width] x [0, height] put all of it there.
    for (const Eigen::Vector2d& p : footprint) {
      for (const double z : {0.0, top_m}) {
        double c[3];
        camera->to_camera(p.x(), p.y(), z, c);
        if (!(c[2] > 1e-6)) return false;
        double u = 0, v = 0;
        camera->project(p.x(), p.y(), z, &u, &v);
        if (!(u >= 0 && u <= camera->width && v >= 0 && v <= camera->height)) return false;
      }
    }
    return true;
  }
  if (!(top_m < camera_height_m)) return false;
  // A point at height z appears where (x, y) * h / (h - z) meets the table; between z = 0 and the
  // top that moves along a segment, so the footprint and its image at the top suffice.
  const double scale = camera_height_m / (camera_height_m - top_m);
  for (const Eigen::Vector2d& p : footprint) {
    for (const double s : {1.0, scale}) {
      const double x = s * p.x(), y = s * p.y();
      if (x < x_min || x > x_max || y < y_min || y > y_max) return false;
    }
  }
  return true;
}

std::vector<PlacementObject> placement_objects(const std::vector<ObjectPtr>& objects) {
  std::vector<PlacementObject> out;
  for (const ObjectPtr& o : objects) {
    double top = 0;
    for (const Eigen::Vector3d& v : o->mesh.vertices) top = std::max(top, v.z());
    out.push_back({object_footprint(*o), top});
  }
  return out;
}

namespace {

// The placement of one image's slots (place_objects, place_touching): each slot draws poses until
// one is in view and 2 mm clear of the slots before it; with `touching` it then slides towards the
// nearest of them until their footprints touch. nullopt, with *failed the slot (0-based), when a
// slot finds no pose in kPlacementDraws draws.
std::optional<std::vector<PlacedSlot>> place_slots(const std::vector<PlacementObject>& objects,
                                                   const VisibleTable& table, int first, int count,
                                                   Rng& rng, bool touching, int* failed) {
  const int n = static_cast<int>(objects.size());
  std::vector<PlacedSlot> slots;
  std::vector<Polygon2> placed;
  const auto apart_from_all = [&](const Polygon2& footprint, double gap) {
    return std::all_of(placed.begin(), placed.end(), [&](const Polygon2& other) {
      return convex_polygons_apart(footprint, other, gap);
    });
  };
  for (int k = 0; k < count; ++k) {
    const int index = (first + k) % n;
    const PlacementObject& obj = objects[static_cast<size_t>(index)];
    bool ok = false;
    for (int draw = 0; draw < kPlacementDraws && !ok; ++draw) {
      Pose2D pose;
      pose.x = rng.uniform(table.x_min, table.x_max);
      pose.y = rng.uniform(table.y_min, table.y_max);
      pose.yaw_deg = 360.0 * rng.uniform();
      if (!table.holds(posed_polygon(obj.footprint, pose), obj.top_m)) continue;
      if (!apart_from_all(posed_polygon(obj.footprint, pose), kPlacementGapM)) continue;
      if (touching && !placed.empty()) {
        // Towards the centre of the nearest slot before it, up to the last position still clear
        // of every footprint (bisection to 1e-6 of the way): the two then touch.
        size_t nearest = 0;
        for (size_t j = 1; j < slots.size(); ++j) {
          if (std::hypot(slots[j].pose.x - pose.x, slots[j].pose.y - pose.y) <
              std::hypot(slots[nearest].pose.x - pose.x, slots[nearest].pose.y - pose.y)) {
            nearest = j;
          }
        }
        const Pose2D from = pose;
        const Pose2D to = slots[nearest].pose;
        double clear = 0.0, blocked = 1.0;
        while (blocked - clear > 1e-6) {
          const double mid = 0.5 * (clear + blocked);
          const Pose2D at{from.x + mid * (to.x - from.x), from.y + mid * (to.y - from.y),
                          from.yaw_deg};
          (apart_from_all(posed_polygon(obj.footprint, at), 0.0) ? clear : blocked) = mid;
        }
        pose.x = from.x + clear * (to.x - from.x);
        pose.y = from.y + clear * (to.y - from.y);
        if (!table.holds(posed_polygon(obj.footprint, pose), obj.top_m)) continue;
      }
      ok = true;
      slots.push_back({index, pose});
      placed.push_back(posed_polygon(obj.footprint, pose));
    }
    if (!ok) {
      *failed = k;
      return std::nullopt;
    }
  }
  return slots;
}

}  // namespace

std::vector<PlacedSlot> place_objects(const std::vector<PlacementObject>& objects,
                                      const VisibleTable& table, int first, int count,
                                      uint64_t seed, int image) {
  Rng rng(seed, static_cast<uint64_t>(image), Purpose::kScenePlacement);
  int failed = 0;
  std::optional<std::vector<PlacedSlot>> slots =
      place_slots(objects, table, first, count, rng, false, &failed);
  if (!slots) {
    throw BadInput("scene.objects_per_scene: " + std::to_string(count) +
                   " objects do not fit on the visible table (image " + std::to_string(image) +
                   ": object " + std::to_string(failed + 1) + " found no place 2 mm clear of the " +
                   "others in " + std::to_string(kPlacementDraws) + " draws)");
  }
  return std::move(*slots);
}

std::optional<std::vector<PlacedSlot>> place_touching(const std::vector<PlacementObject>& objects,
                                                      const VisibleTable& table, int first,
                                                      int count, Rng& rng) {
  int failed = 0;
  return place_slots(objects, table, first, count, rng, true, &failed);
}

std::vector<std::vector<PlacedSlot>> place_scenes(const ExperimentConfig& config,
                                                  const std::vector<Scene>& scenes,
                                                  const std::vector<ObjectPtr>& objects,
                                                  const std::vector<SurfacePtr>& surfaces) {
  std::vector<std::vector<PlacedSlot>> out;
  out.reserve(scenes.size());
  const int count = config.scene.objects_per_scene;
  if (count == 1) {
    for (const Scene& s : scenes) out.push_back({{s.object_index, s.pose}});
    return out;
  }
  const std::vector<PlacementObject> placement = placement_objects(objects);
  if (!config.scene.allow_contact) {
    for (const Scene& s : scenes) {
      const VisibleTable table(config.render, dataset_parts::dataset_camera(config, s.index));
      out.push_back(place_objects(placement, table, s.object_index, count,
                                  static_cast<uint64_t>(config.seed), s.index));
    }
    return out;
  }
  if (surfaces.size() != objects.size()) {
    throw std::invalid_argument("place_scenes: one simulated surface per object");
  }
  for (const Scene& s : scenes) {
    const VisibleTable table(config.render, dataset_parts::dataset_camera(config, s.index));
    Rng rng(static_cast<uint64_t>(config.seed), static_cast<uint64_t>(s.index),
            Purpose::kScenePlacement, 1);
    std::optional<std::vector<PlacedSlot>> settled;
    for (int attempt = 0; attempt < kPlacementDraws && !settled; ++attempt) {
      std::optional<std::vector<PlacedSlot>> slots =
          place_touching(placement, table, s.object_index, count, rng);
      if (!slots) break;  // an object found no place at all: more attempts would not help
      std::vector<physics::SettleObject> drop;
      for (const PlacedSlot& slot : *slots) {
        const auto k = static_cast<size_t>(slot.object_index);
        drop.push_back({objects[k].get(), surfaces[k].get(), slot.pose});
      }
      const physics::SettleOutcome rest = physics::settle_on_table(drop, config.grasp);
      if (!settle_kept(rest)) continue;
      for (size_t k = 0; k < slots->size(); ++k) (*slots)[k].pose = rest.poses[k];
      const bool in_view = std::all_of(slots->begin(), slots->end(), [&](const PlacedSlot& slot) {
        const PlacementObject& obj = placement[static_cast<size_t>(slot.object_index)];
        return table.holds(posed_polygon(obj.footprint, slot.pose), obj.top_m);
      });
      if (in_view) settled = std::move(slots);
    }
    if (!settled) {
      throw BadInput("scene.objects_per_scene: " + std::to_string(count) +
                     " objects do not fit on the visible table touching each other (image " +
                     std::to_string(s.index) + ": no placement settled upright in view)");
    }
    out.push_back(std::move(*settled));
  }
  return out;
}

bool settle_kept(const physics::SettleOutcome& rest) {
  return rest.max_tilt_deg < kSettledTiltDeg && rest.max_height_m < kSettledHeightM &&
         rest.max_speed_mps < kSettledSpeedMps;
}

}  // namespace graspcue::app
