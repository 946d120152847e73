#pragma once
// Settling a scene with several objects that may touch (scene.allow_contact; docs/datasets.md,
// "Several objects per scene"): the objects are dropped together onto the table from just above
// their placed poses and simulated until they rest, in the same Bullet world as a grasp's (table,
// object bodies, contact settings; implemented in physics/hand_sim.cpp beside it). Plain data in
// and out; Bullet stays inside physics/*.cpp.
#include <vector>

#include "core/object.h"
#include "physics/grasp_options.h"
#include "physics/object_surface.h"

namespace graspcue::physics {

struct SettleObject {
  const ObjectModel* object = nullptr;
  const ObjectSurface* surface = nullptr;  // built from `object`
  Pose2D pose;                             // where it is placed (resting on the table)
};

struct SettleOutcome {
  std::vector<Pose2D> poses;  // where each object came to rest: its frame's x, y and yaw
  // The largest over the objects at the end: tilt of the object's z axis from the vertical, height
  // of its frame's origin above the table (0 resting on its base), speed, and shift from the
  // placed position.
  double max_tilt_deg = 0;
  double max_height_m = 0;
  double max_speed_mps = 0;
  double max_shift_m = 0;
};

// Drops `objects` from drop_m above their poses and simulates `seconds` (the grasp options' time
// step, solver and friction). A pure function of its arguments. Throws std::invalid_argument for
// an object without its surface.
SettleOutcome settle_on_table(const std::vector<SettleObject>& objects, const GraspOptions& options,
                              double drop_m = 0.001, double seconds = 0.5);

}  // namespace graspcue::physics
