// The trial pipeline's stages (app/trial) on known cases: servoing centres on the object, the
// feature store follows its model, the learn stage fulfils the learner's requests with features
// observed on the requesting instance, and the random start is the documented stream.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "app/trial/trial.h"
#include "core/object.h"
#include "core/rng.h"
#include "render/renderer.h"
#include "tests/app/trial/centring_error.h"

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

// Centring as it really is (docs/physics.md, "Centring accuracy"): the hand centre against the
// centroid of the renderer's true object mask on the table, a reference segmentation never sees,
// at the default read noise (4 grey levels) with the empty table a second exposure of its own. The
// project aims at about 1 mm; the median must stay below it.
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

TEST(Recommend, EmptyModelStartsFromTheNativeStartStream) {
  const learning::FingerModel model(3, learning::LearnerOptions{});
  const TrialScene scene{11, 4, make_builtin_object("box"), Pose2D{}, nullptr};
  const Decision d = recommend(model, ModelResponses{}, scene);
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

}  // namespace
}  // namespace graspcue::trial
