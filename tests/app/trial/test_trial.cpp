// The trial pipeline's stages (app/trial) on known cases: servoing centres on the object, the
// feature store follows its model, the learn stage fulfils the learner's requests with features
// observed on the requesting instance, and the random start is the documented stream.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "app/trial/trial.h"
#include "core/angles.h"
#include "core/object.h"
#include "core/rng.h"
#include "learning/configuration.h"
#include "render/renderer.h"
#include "tests/app/trial/centring_error.h"
#include "vision/features.h"

namespace graspcue::trial {
namespace {

render::RenderOptions cheap_render() {
  render::RenderOptions o;
  o.width = 160;
  o.height = 120;
  o.spp = 2;
  o.threads = 1;
  return o;
}

TEST(Observe, CentresTheHandOnTheObjectAndFindsNothingOnAnEmptyTable) {
  const render::Renderer renderer(cheap_render());
  const TrialScene scene{3, 7, make_builtin_object("box"), Pose2D{0.02, -0.015, 30.0}, nullptr};
  const Observation obs = observe(renderer, scene, ServoOptions{});
  ASSERT_TRUE(obs.segmentation.found);
  // The box's footprint is centred on its pose; its image region (a symmetric top face seen from
  // above, plus shadowed sides) centres within a few millimetres of it.
  EXPECT_NEAR(obs.hand_center_xy.x(), 0.02, 0.004);
  EXPECT_NEAR(obs.hand_center_xy.y(), -0.015, 0.004);
  EXPECT_TRUE(obs.mask.empty());  // labels only when asked for
  const Observation labelled = observe(renderer, scene, ServoOptions{}, true);
  EXPECT_FALSE(labelled.mask.empty());
  EXPECT_EQ(labelled.rgb.data, obs.rgb.data);  // the same exposure either way

  const TrialScene empty{3, 7, nullptr, Pose2D{}, nullptr};
  const Observation none = observe(renderer, empty, ServoOptions{});
  EXPECT_FALSE(none.segmentation.found);
  EXPECT_EQ(none.hand_center_xy.x(), 0.0);
  EXPECT_EQ(none.hand_center_xy.y(), 0.0);
}

// The region's extent, counted by hand: 1 mm pixels at the default camera, a row of 21 pixels
// seen from its middle pixel reaches 10 mm, plus the one-pixel diagonal the definition adds.
TEST(Observe, RegionRadiusIsTheFarthestPixelPlusOnePixelDiagonal) {
  const render::Camera camera{render::RenderOptions{}};
  std::vector<int> row;
  for (int col = 100; col <= 120; ++col) row.push_back(50 * camera.width + col);
  double x = 0, y = 0;
  camera.pixel_to_table(110, 50, &x, &y);
  EXPECT_NEAR(region_radius_m(camera, row, {x, y}), 0.010 + std::sqrt(2.0) * 0.001, 1e-12);
  EXPECT_NEAR(region_radius_m(camera, {50 * camera.width + 110}, {x, y}), std::sqrt(2.0) * 0.001,
              1e-12);
}

// The farthest corner of a box of footprint (length x width) at `pose`, from `from`: the object's
// known geometry, independent of the image.
double farthest_corner_m(double length, double width, const Pose2D& pose,
                         const Eigen::Vector2d& from) {
  double farthest = 0;
  for (double sx : {-0.5, 0.5}) {
    for (double sy : {-0.5, 0.5}) {
      const Eigen::Vector3d c = pose_point(pose, Eigen::Vector3d(sx * length, sy * width, 0));
      farthest = std::max(farthest, (c.head<2>() - from).norm());
    }
  }
  return farthest;
}

// The hand opens to what the image shows: the box's region reaches further than the smaller
// cube's, and each opening clears the true footprint as seen from the centroid the hand is
// centred on (the fingertip's surface starts outside every corner), without opening far wider.
TEST(Act, TheOpeningFollowsTheSegmentedRegionsExtent) {
  const render::Renderer renderer(cheap_render());
  const physics::GraspOptions grasp;
  const Pose2D pose{0.02, -0.015, 30.0};
  const Observation box =
      observe(renderer, {3, 7, make_builtin_object("box"), pose, nullptr}, ServoOptions{});
  const Observation cube =
      observe(renderer, {3, 7, make_builtin_object("cube"), pose, nullptr}, ServoOptions{});
  ASSERT_TRUE(box.region_radius_m.has_value());
  ASSERT_TRUE(cube.region_radius_m.has_value());
  const double box_true = farthest_corner_m(0.08, 0.05, pose, box.hand_center_xy);
  const double cube_true = farthest_corner_m(0.05, 0.05, pose, cube.hand_center_xy);
  EXPECT_GT(*box.region_radius_m, *cube.region_radius_m + 0.005);  // 4.7 cm against 3.5 cm
  for (const auto& [obs, footprint] : {std::pair{&box, box_true}, std::pair{&cube, cube_true}}) {
    SCOPED_TRACE(footprint);
    const std::optional<double> opening = sensed_open_radius_m(*obs, grasp);
    ASSERT_TRUE(opening.has_value());
    EXPECT_DOUBLE_EQ(*opening,
                     *obs->region_radius_m + grasp.fingertip_radius_m + grasp.open_clearance_m);
    EXPECT_GT(*obs->region_radius_m, footprint);
    EXPECT_GT(*opening - grasp.fingertip_radius_m, footprint + grasp.open_clearance_m);
    // Perspective of the top face, the shadow's rim and 2 mm pixels: under 1 cm more.
    EXPECT_LT(*obs->region_radius_m, footprint + 0.01);
  }
  // Nothing segmented: no sensed opening, the grasp opens to grasp.open_radius_m.
  const Observation none = observe(renderer, {3, 7, nullptr, Pose2D{}, nullptr}, ServoOptions{});
  EXPECT_FALSE(none.region_radius_m.has_value());
  EXPECT_FALSE(sensed_open_radius_m(none, grasp).has_value());
}

// Centring as it really is (docs/physics.md, "Centring accuracy"): the hand centre against the
// centroid of the renderer's true object mask on the table, a reference segmentation never sees,
// at the default read noise (4 grey levels) with the empty table a second exposure of its own.
// The project aims at about 1 mm; the median must stay below it.
TEST(Observe, MedianCentringErrorAtDefaultNoiseIsBelowOneMillimetre) {
  render::RenderOptions o;  // 320 x 240 at 1 mm per pixel, noise 4
  o.spp = 4;
  const render::Renderer renderer(o);
  for (const char* name : {"box", "triangle"}) {
    const ObjectPtr object = make_builtin_object(name);
    std::vector<double> vs_mask, vs_pose;
    for (int i = 0; i < 10; ++i) {
      const TrialScene scene{17, i, object, testing::random_pose(17, static_cast<uint64_t>(i)),
                             nullptr};
      const testing::CentringError e = testing::centring_error(renderer, scene);
      ASSERT_TRUE(e.found) << name << " pose " << i;
      vs_mask.push_back(e.vs_mask_mm);
      vs_pose.push_back(e.vs_pose_mm);
    }
    EXPECT_LT(testing::quantile(vs_mask, 0.5), 1.0) << name;
    // Against the pose centre the camera's perspective adds up to 0.83 mm at 2 cm off axis
    // (docs/rendering.md, "Camera").
    EXPECT_LT(testing::quantile(vs_pose, 0.5), 1.5) << name;
  }
}

// Much more noise than the default: the empty table alone still yields nothing, and the object is
// still found near its true mask's centroid (the difference is averaged before thresholding).
TEST(Observe, HighNoiseFindsTheObjectAndNothingOnAnEmptyTable) {
  render::RenderOptions o = cheap_render();
  o.width = 320;
  o.height = 240;
  o.noise = 32.0;
  const render::Renderer renderer(o);
  const TrialScene empty{5, 2, nullptr, Pose2D{}, nullptr};
  EXPECT_FALSE(observe(renderer, empty, ServoOptions{}).segmentation.found);
  const TrialScene box{5, 3, make_builtin_object("box"), Pose2D{0.01, 0.005, 20.0}, nullptr};
  const testing::CentringError e = testing::centring_error(renderer, box);
  ASSERT_TRUE(e.found);
  EXPECT_LT(e.vs_mask_mm, 2.0);
}

// The act stage's start from a recommended configuration (docs/learning.md, "The configuration"):
// the hand at the recommended point, at most the region's extent from the servoing centre, the
// opening grown by the shift, the world azimuths turned into the hand frame; nominal azimuths when
// the recommended ones are too close to start; the servoing centre without the option.
TEST(Act, PlaceHandStartsFromTheRecommendedConfigurationWithinTheRegion) {
  physics::GraspOptions options;
  Observation obs;
  obs.hand_center_xy = {0.01, 0.02};
  obs.region_radius_m = 0.04;
  const double sensed = 0.04 + options.fingertip_radius_m + options.open_clearance_m;
  Decision d;
  d.fingers = 2;
  d.start_deg = 30.0;
  d.recommendation.has_value = true;
  d.recommendation.has_configuration = true;
  d.recommendation.configuration = {0.025, 0.02, {40.0, 220.0}};
  d.start_from_configuration = true;
  const HandPlacement p = place_hand(obs, d, options);
  EXPECT_NEAR(p.hand_xy.x(), 0.025, 1e-12);
  EXPECT_NEAR(p.hand_xy.y(), 0.02, 1e-12);
  ASSERT_TRUE(p.open_radius_m.has_value());
  EXPECT_NEAR(*p.open_radius_m, sensed + 0.015, 1e-12);
  ASSERT_EQ(p.azimuths_deg.size(), 2u);
  EXPECT_NEAR(p.azimuths_deg[0], 10.0, 1e-9);
  EXPECT_NEAR(p.azimuths_deg[1], 190.0, 1e-9);
  // 10 cm off along +y: held to the region's 4 cm.
  d.recommendation.configuration = {0.01, 0.12, {40.0, 220.0}};
  const HandPlacement far = place_hand(obs, d, options);
  EXPECT_NEAR(far.hand_xy.x(), 0.01, 1e-12);
  EXPECT_NEAR(far.hand_xy.y(), 0.06, 1e-12);
  // Fingers 1 degree apart would overlap at the opening: the nominal azimuths.
  d.recommendation.configuration = {0.025, 0.02, {40.0, 41.0}};
  EXPECT_TRUE(place_hand(obs, d, options).azimuths_deg.empty());
  // learning.recommend = "orientation": the servoing centre and the sensed opening.
  d.start_from_configuration = false;
  const HandPlacement plain = place_hand(obs, d, options);
  EXPECT_EQ(plain.hand_xy, obs.hand_center_xy);
  EXPECT_NEAR(*plain.open_radius_m, sensed, 1e-12);
  EXPECT_TRUE(plain.azimuths_deg.empty());
}

TEST(Act, TheFinalConfigurationIsEachContactsDirectionFromThePalmAxis) {
  physics::GraspResult g;
  g.final_hand_xy = {0.01, 0.0};
  g.contacts.push_back({1, {0.01, -0.03, 0.02}, {0, 1, 0}});
  g.contacts.push_back({0, {0.04, 0.0, 0.02}, {-1, 0, 0}});
  const std::optional<learning::GraspConfiguration> c = final_configuration(g, 2);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->hand_x_m, 0.01);
  EXPECT_EQ(c->hand_y_m, 0.0);
  ASSERT_EQ(c->finger_azimuths_deg.size(), 2u);
  EXPECT_NEAR(c->finger_azimuths_deg[0], 0.0, 1e-9);  // the thumb first
  EXPECT_NEAR(c->finger_azimuths_deg[1], 270.0, 1e-9);
  EXPECT_FALSE(final_configuration(g, 3).has_value());  // a finger without a contact
}

// The configuration record through the pipeline (docs/learning.md, "The configuration"): a
// texel sampled at the outer corner of the hammer's head, evaluated there (the pixel the corner
// projects to) on a second image of the hammer turned by 60 degrees and shifted by 3.6 cm, the
// grasp started at the same turn from the feature's orientation in both: the final
// configurations, seen from the feature, agree to within the image's pixel rounding (1 mm per
// pixel: the corner's pixel and the servoing centroid, each within a pixel or two, and the
// corner's parallax, 2 cm above the table) and a few degrees. The feature is evaluated at the
// corner rather than matched: a rotation-invariant texel matches every right-angled corner of the
// head alike, and one on the uniform handle anywhere along it, so where its best match lies is no
// property of the record (docs/learning.md, "The configuration").
TEST(Act, TheSameSceneTurnedAndShiftedGivesTheSameConfigurationRecord) {
  render::RenderOptions ro;
  ro.spp = 4;
  ro.threads = 1;
  const render::Renderer renderer(ro);
  physics::GraspOptions grasp;
  grasp.hold_test = false;
  const vision::VisionOptions vision;
  const ObjectPtr hammer = make_builtin_object("hammer");
  struct Seen {
    learning::ConfigurationRecord record;
    learning::ConfigurationRecord region_record;  // learning.configuration_anchor = "region"
    vision::Match match;
  };
  std::optional<vision::Feature> feature;
  auto see = [&](const Pose2D& pose, int index) {
    const TrialScene scene{9, index, hammer, pose, nullptr};
    const Observation obs = observe(renderer, scene, ServoOptions{});
    EXPECT_TRUE(obs.segmentation.found);
    const vision::ImagePlanes planes = perceive(obs, vision);
    // The head's outer corner (17, 3) cm on the footprint, whose area centroid (10.326, 0) cm is
    // the pose's origin, on the top face, 3 mm inside both edges.
    const Eigen::Vector3d corner = pose_point(pose, {0.167 - 0.475 / 4.6, 0.027, 0.02});
    double u = 0, v = 0;
    renderer.camera().project(corner.x(), corner.y(), corner.z(), &u, &v);
    const int col = static_cast<int>(std::lround(u)), row = static_cast<int>(std::lround(v));
    if (!feature) {
      Rng rng(9, 0, Purpose::kTest, 0);
      feature = vision::sample_primitive_in_window(planes, vision::PrimitiveKind::kTexel, col, row,
                                                   1.0, rng, vision);
    }
    Seen s;
    s.match = vision::evaluate_at(*feature, planes, col, row, vision);
    s.match.found = true;
    double fx = 0, fy = 0;
    locate_on_table(s.match, &obs, &fx, &fy);
    Decision d;
    d.fingers = 2;
    d.start_deg = wrap_deg(s.match.orientation_deg + 90.0);
    const physics::GraspResult g = act(scene, obs, d, grasp);
    const std::optional<learning::GraspConfiguration> c = final_configuration(g, 2);
    EXPECT_TRUE(c.has_value());
    if (c) s.record = learning::record_in_feature_frame(*c, fx, fy, s.match.orientation_deg);
    // The region anchor is the servoing centre, whatever the match: the record turns with the
    // feature's orientation about the region's centroid.
    double rx = 0, ry = 0;
    anchor_on_table(s.match, &obs, learning::ConfigurationAnchor::kRegion, &rx, &ry);
    EXPECT_EQ(rx, obs.hand_center_xy.x());
    EXPECT_EQ(ry, obs.hand_center_xy.y());
    double mx = 0, my = 0;
    anchor_on_table(s.match, &obs, learning::ConfigurationAnchor::kMatch, &mx, &my);
    EXPECT_EQ(mx, fx);
    EXPECT_EQ(my, fy);
    if (c) {
      s.region_record = learning::record_in_feature_frame(*c, rx, ry, s.match.orientation_deg);
    }
    // Not found, or nothing segmented: no anchor.
    vision::Match lost = s.match;
    lost.found = false;
    anchor_on_table(lost, &obs, learning::ConfigurationAnchor::kRegion, &rx, &ry);
    EXPECT_TRUE(std::isnan(rx) && std::isnan(ry));
    Observation unsegmented = obs;
    unsegmented.segmentation.found = false;
    anchor_on_table(s.match, &unsegmented, learning::ConfigurationAnchor::kRegion, &rx, &ry);
    EXPECT_TRUE(std::isnan(rx) && std::isnan(ry));
    return s;
  };
  const Seen a = see({0.0, 0.0, 10.0}, 1);
  const Seen b = see({0.03, -0.02, 70.0}, 2);
  SCOPED_TRACE("match a at (" + std::to_string(a.match.x) + ", " + std::to_string(a.match.y) +
               ") " + std::to_string(a.match.orientation_deg) + " deg, b at (" +
               std::to_string(b.match.x) + ", " + std::to_string(b.match.y) + ") " +
               std::to_string(b.match.orientation_deg) + " deg");
  EXPECT_LT(dist_deg(b.match.orientation_deg, a.match.orientation_deg + 60.0), 3.0);
  EXPECT_LT(std::hypot(a.record.offset_x_m - b.record.offset_x_m,
                       a.record.offset_y_m - b.record.offset_y_m),
            0.003);
  EXPECT_LT(std::hypot(a.region_record.offset_x_m - b.region_record.offset_x_m,
                       a.region_record.offset_y_m - b.region_record.offset_y_m),
            0.003);
  ASSERT_EQ(a.record.azimuths_deg.size(), 2u);
  ASSERT_EQ(b.record.azimuths_deg.size(), 2u);
  // A contact's direction from a palm axis placed 1.5 pixels (1.5 mm) off, the fingertips 1 cm
  // from it across the handle: up to atan(1.5 / 10) = 8.5 degrees.
  const double azimuth_tolerance_deg = rad_to_deg(std::atan(0.0015 / 0.01));
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_LT(dist_deg(a.record.azimuths_deg[k], b.record.azimuths_deg[k]), azimuth_tolerance_deg)
        << k;
  }
}

TEST(Recommend, EmptyModelStartsFromTheNativeStartStream) {
  const learning::FingerModel model(3, learning::LearnerOptions{});
  const TrialScene scene{11, 4, make_builtin_object("box"), Pose2D{}, nullptr};
  const Decision d = recommend(model, ModelResponses{}, Observation{}, scene);
  EXPECT_FALSE(d.recommendation.has_value);
  EXPECT_EQ(d.fingers, 3);
  Rng r(11, 4, Purpose::kNativeStart, 3);
  EXPECT_DOUBLE_EQ(d.start_deg, 360.0 * r.uniform());
}

// A training trial on an empty model must miss (nothing can fire), so the learner asks for a
// primitive; the learn stage makes it from this image, and model and store agree.
TEST(Learn, FulfilsRequestsAndKeepsTheStoreInStepWithTheModel) {
  const render::Renderer renderer(cheap_render());
  TrialSetup setup;
  setup.grasp.max_probes = 6;
  LearnedModel model{learning::LearnerOptions{}};
  int64_t instances = 0;
  for (int i = 0; i < 3; ++i) {
    const TrialScene scene{5, i, make_builtin_object("triangle"), Pose2D{0.0, 0.0, 40.0 * i},
                           nullptr};
    const Observation obs = observe(renderer, scene, setup.servo);
    const vision::ImagePlanes planes = perceive(obs, setup.vision);
    const TrialResult t = run_training_trial(setup, scene, obs, planes, model, 2, 2);
    ASSERT_TRUE(t.learned.has_value());
    EXPECT_EQ(t.learned->outcome.instance, instances++);
    if (i == 0) {
      EXPECT_FALSE(t.decision.recommendation.has_value);
      ASSERT_FALSE(t.learned->outcome.new_features.empty());
      EXPECT_EQ(t.learned->outcome.new_features[0].kind,
                learning::FeatureRequest::Kind::kPrimitive);
      EXPECT_GE(t.learned->features_added, 1);
    }
    // The store holds exactly the model's features, parsed equal to their stored definitions.
    const learning::FingerModel& fm = model.model(2);
    const FeatureStore& store = model.store(2);
    ASSERT_EQ(store.features().size(), fm.feature_ids().size());
    for (int id : fm.feature_ids()) {
      EXPECT_EQ(store.at(id).to_json(), fm.feature_definition(id));
    }
  }
  // A model rebuilt from the learner's JSON (a checkpoint) has the same store.
  const LearnedModel back(
      learning::Learner::from_json(model.learner().to_json(), learning::LearnerOptions{}));
  for (int id : model.model(2).feature_ids()) {
    EXPECT_EQ(back.store(2).at(id).to_json(), model.store(2).at(id).to_json());
  }
}

TEST(Learn, TrainingSignalIsTheFinalOrientationWithoutNoiseOrOutliers) {
  const TrialScene scene{1, 2, nullptr, Pose2D{}, nullptr};
  TrainingSignalOptions clean;
  const TrainingSignal s = training_signal(scene, 2, 123.5, clean);
  EXPECT_EQ(s.recorded_deg, 123.5);
  EXPECT_FALSE(s.outlier);
  TrainingSignalOptions all_outliers;
  all_outliers.outlier_fraction = 1.0;
  const TrainingSignal o = training_signal(scene, 2, 123.5, all_outliers);
  EXPECT_TRUE(o.outlier);
  EXPECT_GE(o.recorded_deg, 0.0);
  EXPECT_LT(o.recorded_deg, 360.0);
}

// A scene with several objects (docs/physics.md, "Grasping in clutter"): a box (80 x 50 mm) and a
// cylinder (50 mm across, half the box's footprint) well apart. Largest first, the first image's
// grasp meets the box with the hand centred on it, the second image shows the cylinder alone; the
// smallest-first order reverses that. Each image is a fresh exposure of what is on the table.
TrialScene two_object_scene() {
  TrialScene scene{3, 7, make_builtin_object("box"), Pose2D{-0.06, 0.0, 20.0}, nullptr};
  scene.further_objects.push_back(
      {make_builtin_object("cylinder"), Pose2D{0.06, 0.02, 0.0}, nullptr});
  return scene;
}

TEST(ObserveScene, GraspsTheLargestRegionFirstAndReimagesWhatIsLeft) {
  const render::Renderer renderer(cheap_render());
  const TrialScene scene = two_object_scene();
  const SceneObservation all =
      observe_scene(renderer, scene, ServoOptions{}, GraspOrder::kLargestFirst);
  ASSERT_EQ(all.stages.size(), 2u);
  const Observation& first = all.stages[0];
  EXPECT_EQ(first.on_table, (std::vector<int>{0, 1}));
  EXPECT_EQ(first.scene_object, 0);  // the box
  // Off the image centre the region's centroid moves outward (parallax of the top face and the
  // shadow, docs/physics.md): within 5 mm at 6 cm from the centre.
  EXPECT_NEAR(first.hand_center_xy.x(), -0.06, 0.005);
  EXPECT_NEAR(first.hand_center_xy.y(), 0.0, 0.005);
  ASSERT_TRUE(first.window_radius_px.has_value());
  const render::Camera& camera = renderer.camera();
  // The window holds the box's region and not the cylinder: the cylinder's centre is further
  // from the box's centroid than the window reaches.
  double col = 0, row = 0;
  camera.project(0.06, 0.02, 0.0, &col, &row);
  EXPECT_GT(
      std::hypot(col - first.segmentation.centroid_col, row - first.segmentation.centroid_row),
      *first.window_radius_px);
  const Observation& second = all.stages[1];
  EXPECT_EQ(second.on_table, (std::vector<int>{1}));
  EXPECT_EQ(second.scene_object, 1);
  EXPECT_NEAR(second.hand_center_xy.x(), 0.06, 0.005);
  EXPECT_NEAR(second.hand_center_xy.y(), 0.02, 0.005);
  EXPECT_LT(second.segmentation.pixels, first.segmentation.pixels);
  // The box was lifted away: the second grasp meets the cylinder alone.
  const TrialScene second_scene = stage_scene(scene, second, 1);
  EXPECT_EQ(second_scene.object->name, "cylinder");
  EXPECT_TRUE(second_scene.further_objects.empty());
  EXPECT_EQ(second_scene.stage, 1);
  EXPECT_NE(second_scene.key(), scene.key());
  const TrialScene first_scene = stage_scene(scene, first, 0);
  EXPECT_EQ(first_scene.object->name, "box");
  ASSERT_EQ(first_scene.further_objects.size(), 1u);
  EXPECT_EQ(first_scene.further_objects[0].object->name, "cylinder");
  EXPECT_EQ(first_scene.key(), scene.key());  // the first image keeps the scene's keys
  // The last image alone, as the report re-renders it from a trials.csv row: the same bytes,
  // servoing and window.
  TrialScene last{3, 7, make_builtin_object("cylinder"), Pose2D{0.06, 0.02, 0.0}, nullptr};
  last.stage = 1;
  const Observation again =
      observe_stage(renderer, last, ServoOptions{}, GraspOrder::kLargestFirst);
  EXPECT_EQ(again.rgb.data, second.rgb.data);
  EXPECT_EQ(again.hand_center_xy, second.hand_center_xy);
  EXPECT_EQ(again.window_radius_px, second.window_radius_px);

  const SceneObservation reversed =
      observe_scene(renderer, scene, ServoOptions{}, GraspOrder::kSmallestFirst);
  ASSERT_EQ(reversed.stages.size(), 2u);
  EXPECT_EQ(reversed.stages[0].scene_object, 1);
  EXPECT_EQ(reversed.stages[1].scene_object, 0);
  EXPECT_NEAR(reversed.stages[1].hand_center_xy.x(), -0.06, 0.005);
}

// Off the image centre the segmented centroid moves outward (docs/physics.md, "Grasping in
// clutter"): the cylinder's top face, 4 cm up under a camera 1 m up, is seen 4 cm / 96 cm = 4.2 %
// further out, its visible side between 0 and that, so at 10 cm from the centre the hand stands
// 1.5 to 6 mm outward and hardly sideways; at the centre within 1 mm.
TEST(Observe, TheCentroidMovesOutwardWithTheDistanceFromTheImageCentre) {
  const render::Renderer renderer(cheap_render());
  for (const double angle_deg : {0.0, 150.0, 250.0}) {
    const double a = angle_deg * kPi / 180.0;
    const Eigen::Vector2d at(0.10 * std::cos(a), 0.10 * std::sin(a));
    const TrialScene scene{3, 9, make_builtin_object("cylinder"), Pose2D{at.x(), at.y(), 0.0},
                           nullptr};
    const Observation obs = observe(renderer, scene, ServoOptions{});
    ASSERT_TRUE(obs.segmentation.found);
    const Eigen::Vector2d off = obs.hand_center_xy - at;
    const Eigen::Vector2d outward = at.normalized();
    const double along = off.dot(outward);
    const double across = std::fabs(off.x() * outward.y() - off.y() * outward.x());
    EXPECT_GT(along, 0.0015) << angle_deg;
    EXPECT_LT(along, 0.006) << angle_deg;
    EXPECT_LT(across, 0.0015) << angle_deg;
  }
  const TrialScene centred{3, 9, make_builtin_object("cylinder"), Pose2D{0.0, 0.0, 0.0}, nullptr};
  EXPECT_LT(observe(renderer, centred, ServoOptions{}).hand_center_xy.norm(), 0.001);
}

TEST(ObserveScene, OneObjectIsOneObservation) {
  const render::Renderer renderer(cheap_render());
  const TrialScene scene{3, 7, make_builtin_object("box"), Pose2D{0.02, -0.015, 30.0}, nullptr};
  const SceneObservation all =
      observe_scene(renderer, scene, ServoOptions{}, GraspOrder::kLargestFirst);
  ASSERT_EQ(all.stages.size(), 1u);
  const Observation one = observe(renderer, scene, ServoOptions{});
  EXPECT_EQ(all.stages[0].rgb.data, one.rgb.data);
  EXPECT_EQ(all.stages[0].hand_center_xy, one.hand_center_xy);
  EXPECT_FALSE(all.stages[0].window_radius_px.has_value());
  EXPECT_EQ(stage_scene(scene, all.stages[0], 0).object, scene.object);
}

}  // namespace
}  // namespace graspcue::trial
