// The whole section 4.2 alternation on synthetic feature data (no images, no physics).
//
// The simulated world has two object types with different offsets between the object's yaw and
// a good hand orientation: A (offset 30 deg, 180-degree symmetric, like a box with two fingers)
// and B (offset 100 deg, no symmetry). The simulated haptic controller ends at the good orientation
// nearest to where the hand started, plus 1 deg of noise. Features are defined by the simulation,
// hidden from the learner: "noise" features respond at random; a feature "consistent for type T"
// responds strongly on T with theta_f = yaw + c (+ 180 at random on the symmetric A: it may lock
// onto either of two symmetric parts) and weakly at a random orientation on the other type. When
// the learner asks for new features, the simulation creates a sampled primitive (consistent for the
// current trial's type with probability 0.35, noise otherwise) and an expansion of the feature the
// learner names (consistent for the current type with probability 0.5). The learner must learn
// from the stream until its test predictions are right at least 90% of the time.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include "core/angles.h"
#include "core/rng.h"
#include "learning/learner.h"

namespace graspcue::learning {
namespace {

struct SimFeature {
  bool consistent = false;
  int type = 0;  // the object type it is consistent for
  double c = 0;  // theta_f = yaw + c on that type
};

struct World {
  static constexpr double kOffset[2] = {30.0, 100.0};
  static constexpr double kSymmetry[2] = {180.0, 360.0};
  std::map<int, SimFeature> features;  // by learner feature id

  static double good_nearest(int type, double yaw, double start) {
    const double base = yaw + kOffset[type];
    // The duplicate base + j * symmetry nearest to start.
    const double d = diff_deg(start, base, kSymmetry[type]);
    return wrap_deg(start - d);
  }

  static FeatureResponse respond(const SimFeature& f, int type, double yaw, Rng& rng) {
    if (!f.consistent) return {rng.uniform(), 360 * rng.uniform()};
    if (type != f.type) return {0.1 + 0.5 * rng.uniform(), 360 * rng.uniform()};
    double theta = yaw + f.c + 1.5 * rng.normal();
    if (kSymmetry[type] == 180.0 && rng.uniform() < 0.5) theta += 180.0;
    return {0.8 + 0.2 * rng.uniform(), wrap_deg(theta)};
  }

  Responses measure(const FingerModel& m, int type, double yaw, Rng& rng) {
    Responses r;
    for (int id : m.feature_ids()) r[id] = respond(features.at(id), type, yaw, rng);
    return r;
  }
};

class Alternation : public ::testing::TestWithParam<uint64_t> {};

TEST_P(Alternation, LearnsTwoObjectTypesFromAStream) {
  LearnerOptions opts;
  opts.prune_every = 10;
  opts.prune_unused_after = 60;
  FingerModel model(2, opts);
  World world;
  const uint64_t seed = GetParam();
  // Start with a few random (noise) features, as if sampled before any grasp.
  for (int i = 0; i < 8; ++i) world.features[model.add_feature({{"sim", "initial"}})] = {};
  int train_right_late = 0, train_late = 0, requests = 0;
  const int n_train = 240;
  for (int t = 0; t < n_train; ++t) {
    Rng scene(seed, t, Purpose::kScene);
    const int type = scene.uniform() < 0.5 ? 0 : 1;
    const double yaw = 360 * scene.uniform();
    Rng feat(seed, t, Purpose::kFeaturePrimitive);
    const Responses resp = world.measure(model, type, yaw, feat);
    const Recommendation rec = model.recommend(resp);
    Rng start_rng(seed, t, Purpose::kNativeStart);
    const double start = rec.has_value ? rec.theta_hand_deg : 360 * start_rng.uniform();
    Rng noise(seed, t, Purpose::kContactNoise);
    const double theta_hand = wrap_deg(World::good_nearest(type, yaw, start) + noise.normal());
    Rng learn_rng(seed, t, Purpose::kFeatureChoice);
    const LearnOutcome out = model.learn(resp, theta_hand, 0.1, rec, learn_rng);
    for (int id : out.pruned) world.features.erase(id);
    if (t >= n_train - 60) {
      ++train_late;
      if (out.was_correct) ++train_right_late;
    }
    if (!out.new_features.empty()) ++requests;
    Rng gen(seed, t, Purpose::kFeaturePrimitive, 2);
    for (const FeatureRequest& q : out.new_features) {
      SimFeature made;
      nlohmann::json def = {{"sim", "primitive"}, {"trial", t}};
      if (q.kind == FeatureRequest::Kind::kPrimitive) {
        if (gen.uniform() < 0.35) made = {true, type, 360 * gen.uniform()};
      } else {
        const SimFeature& parent = world.features.at(q.expand_feature_id);
        if (parent.consistent && parent.type == type) {
          made = {true, type, parent.c + 20};
        } else if (gen.uniform() < 0.5) {
          made = {true, type, 360 * gen.uniform()};
        }
        def = {{"sim", "compound"}, {"parent", q.expand_feature_id}, {"trial", t}};
      }
      const int id = model.add_feature(
          def, InstanceResponse{out.instance, World::respond(made, type, yaw, gen)});
      world.features[id] = made;
    }
    // The learner's feature list and the simulation's agree.
    ASSERT_EQ(model.feature_ids().size(), world.features.size());
  }
  // Test trials: recommend only, no learning; the error is taken modulo the object's symmetry, as
  // the experiment reports it (the learner never sees it).
  int right = 0, recommended = 0;
  const int n_test = 200;
  for (int t = 0; t < n_test; ++t) {
    Rng scene(seed + 1, t, Purpose::kScene);
    const int type = scene.uniform() < 0.5 ? 0 : 1;
    const double yaw = 360 * scene.uniform();
    Rng feat(seed + 1, t, Purpose::kFeaturePrimitive);
    const Recommendation rec = model.recommend(world.measure(model, type, yaw, feat));
    if (!rec.has_value) continue;
    ++recommended;
    const double err =
        dist_deg(rec.theta_hand_deg, yaw + World::kOffset[type], World::kSymmetry[type]);
    if (err < opts.error_threshold_deg) ++right;
  }
  std::printf(
      "features %zu, requests %d, late training right %d/%d, test right %d/%d "
      "(recommended %d)\n",
      world.features.size(), requests, train_right_late, train_late, right, n_test, recommended);
  EXPECT_GE(right, 0.9 * n_test);
  EXPECT_GE(train_right_late, 0.85 * train_late);
  EXPECT_LT(world.features.size(), 120u);  // pruning keeps the model small
}

INSTANTIATE_TEST_SUITE_P(Seeds, Alternation, ::testing::Values(2024u, 7u, 99u, 31337u));

}  // namespace
}  // namespace graspcue::learning
