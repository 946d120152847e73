// The recommender and finger choice on synthetic instance lists (plain data, no images): a
// consistent feature beats noisy ones; a threshold keeps another object's weak responses out; a
// multi-modal mixture gives the most concentrated supported mode; diffuse modes are not used;
// Eq. 5 on a hand-worked example; the versioned model file round-trips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/angles.h"
#include "core/errors.h"
#include "core/rng.h"
#include "learning/learner.h"
#include "tests/learning/test_util.h"

namespace graspcue::learning {
namespace {
using testing::by_id;

// One grasp of the synthetic world: theta_H and every feature's response.
struct Trial {
  double theta_hand_deg;
  double mu0;
  std::vector<FeatureResponse> responses;
};

// Feeds trials as correctly predicted grasps (no re-estimation inside learn), then re-estimates
// once: the instance list is exactly the trials given.
LearnerOptions no_pruning() {
  LearnerOptions o;
  o.prune_unused_after = 10000000;  // the synthetic "exact" recommendations use no feature
  return o;
}

FingerModel build(int n_features, int n_trials, const std::function<Trial(Rng&, int)>& make) {
  FingerModel m(2, no_pruning());
  for (int f = 0; f < n_features; ++f) m.add_feature({{"synthetic", f}});
  for (int t = 0; t < n_trials; ++t) {
    Rng rng(21, t, Purpose::kTest, 0);
    const Trial tr = make(rng, t);
    Recommendation exact;
    exact.has_value = true;
    exact.theta_hand_deg = tr.theta_hand_deg;
    const LearnOutcome out = m.learn(by_id(m, tr.responses), tr.theta_hand_deg, tr.mu0, exact, rng);
    EXPECT_TRUE(out.was_correct);
    EXPECT_FALSE(out.reestimated);
  }
  m.reestimate_all();
  return m;
}

FeatureResponse noise(Rng& rng) { return {rng.uniform(), 360 * rng.uniform()}; }

TEST(Recommender, ConsistentFeatureBeatsNoisyOnes) {
  // Features 0-4 are noise; feature 5 responds strongly and consistently (theta_f = theta_H - 40)
  // in 60% of the trials and weakly with a random orientation otherwise.
  FingerModel m = build(6, 150, [](Rng& rng, int) {
    Trial t{360 * rng.uniform(), 0.1, {}};
    for (int f = 0; f < 5; ++f) t.responses.push_back(noise(rng));
    if (rng.uniform() < 0.6) {
      t.responses.push_back({0.7 + 0.3 * rng.uniform(), t.theta_hand_deg - 40 + 2 * rng.normal()});
    } else {
      t.responses.push_back({0.5 * rng.uniform(), 360 * rng.uniform()});
    }
    return t;
  });
  const FeatureSummary good = m.feature_summary(5);
  ASSERT_TRUE(good.has_threshold);
  EXPECT_GE(good.threshold, 0.45);
  EXPECT_LT(good.threshold, 0.7);
  EXPECT_GT(good.ksd, 0.8);
  EXPECT_TRUE(good.correct_above);
  ASSERT_GE(good.best_mode, 0);
  EXPECT_LT(dist_deg(good.mixture.components[good.best_mode].mu_deg, 40.0), 1.5);
  for (int f = 0; f < 5; ++f) EXPECT_LT(m.feature_summary(f).ksd, good.ksd) << f;
  // Every feature responds strongly: the consistent one is consulted.
  std::vector<FeatureResponse> r(6, {0.95, 100.0});
  r[5] = {0.95, 200.0};
  const Recommendation rec = m.recommend(by_id(m, r));
  ASSERT_TRUE(rec.has_value);
  EXPECT_EQ(rec.feature_id, 5);
  EXPECT_LT(dist_deg(rec.theta_hand_deg, 240.0), 1.5);
  EXPECT_NEAR(rec.delta_theta_deg, good.mixture.components[good.best_mode].mu_deg, 1e-12);
  EXPECT_GE(rec.mode_points, 3);
  // Below its threshold it is not consulted.
  r[5] = {0.2, 200.0};
  const Recommendation none = m.recommend(by_id(m, r));
  EXPECT_TRUE(!none.has_value || none.feature_id != 5);
}

TEST(Recommender, ThresholdKeepsAnotherObjectsWeakResponsesOut) {
  // Object A: theta_H = yaw + 30; object B: theta_H = yaw - 70. Feature 0 responds strongly to A
  // (theta_f = yaw) and weakly but *consistently* to B (theta_f = yaw + 45: offset -115, wrong for
  // A's mode); feature 1 responds strongly to B (theta_f = yaw + 10) and weakly at random to A.
  auto make = [](Rng& rng, int t) {
    const bool is_a = t % 2 == 0;
    const double yaw = 360 * rng.uniform();
    Trial tr{wrap_deg(yaw + (is_a ? 30 : -70)), 0.1, {}};
    if (is_a) {
      tr.responses.push_back({0.85 + 0.15 * rng.uniform(), yaw + 1.5 * rng.normal()});
      tr.responses.push_back({0.3 + 0.4 * rng.uniform(), 360 * rng.uniform()});
    } else {
      tr.responses.push_back({0.4 + 0.35 * rng.uniform(), yaw + 45 + 1.5 * rng.normal()});
      tr.responses.push_back({0.85 + 0.15 * rng.uniform(), yaw + 10 + 1.5 * rng.normal()});
    }
    return tr;
  };
  FingerModel m = build(2, 120, make);
  const FeatureSummary fa = m.feature_summary(0), fb = m.feature_summary(1);
  ASSERT_TRUE(fa.has_threshold);
  ASSERT_TRUE(fb.has_threshold);
  EXPECT_GE(fa.threshold, 0.74);
  EXPECT_LT(fa.threshold, 0.86);
  EXPECT_GE(fb.threshold, 0.69);
  EXPECT_LT(fb.threshold, 0.86);
  // Feature 0's mixture holds only A's offset: B's weak responses were left out.
  ASSERT_GE(fa.best_mode, 0);
  EXPECT_LT(dist_deg(fa.mixture.components[fa.best_mode].mu_deg, 30.0), 1.5);
  for (const auto& c : fa.mixture.components) EXPECT_GT(dist_deg(c.mu_deg, -115.0), 30.0);
  // Fresh trials of each object get the right feature and a correct orientation.
  int right = 0;
  for (int t = 1000; t < 1100; ++t) {
    Rng rng(99, t, Purpose::kTest, 1);
    const Trial tr = make(rng, t);
    const Recommendation rec = m.recommend(by_id(m, tr.responses));
    ASSERT_TRUE(rec.has_value);
    EXPECT_EQ(rec.feature_id, t % 2 == 0 ? 0 : 1);
    if (dist_deg(rec.theta_hand_deg, tr.theta_hand_deg) < 15) ++right;
  }
  EXPECT_EQ(right, 100);
}

TEST(Recommender, MultiModalMixturePicksTheMostConcentratedSupportedMode) {
  // Like a symmetric object: half the grasps end at theta_f + 30 (spread 1.5 deg), half at
  // theta_f + 210 (spread 6 deg). Another object's trials give weak random responses (so the
  // feature sees false predictions and gets a threshold).
  FingerModel m = build(1, 160, [](Rng& rng, int t) {
    const double yaw = 360 * rng.uniform();
    if (t % 4 == 3) return Trial{360 * rng.uniform(), 0.3, {{0.4 * rng.uniform(), yaw}}};
    const bool first = rng.uniform() < 0.5;
    const double off = first ? 30 + 1.5 * rng.normal() : 210 + 6 * rng.normal();
    return Trial{wrap_deg(yaw + off), 0.1, {{0.8 + 0.2 * rng.uniform(), yaw}}};
  });
  const FeatureSummary f = m.feature_summary(0);
  ASSERT_TRUE(f.has_threshold);
  int supported = 0;
  for (const auto& c : f.mixture.components) {
    if (c.n_points >= 3 && c.kappa >= 15) ++supported;
  }
  EXPECT_GE(supported, 2);
  ASSERT_GE(f.best_mode, 0);
  const VonMisesComponent& best = f.mixture.components[f.best_mode];
  EXPECT_LT(dist_deg(best.mu_deg, 30.0), 1.5);
  for (const auto& c : f.mixture.components) {
    if (c.n_points >= 3 && c.kappa >= 15) {
      EXPECT_LE(c.kappa, best.kappa);
    }
  }
  const Recommendation rec = m.recommend(by_id(m, {{0.95, 100.0}}));
  ASSERT_TRUE(rec.has_value);
  EXPECT_LT(dist_deg(rec.theta_hand_deg, 130.0), 1.5);
}

TEST(Recommender, DiffuseModesAreNotUsed) {
  // Offsets spread by 25 degrees (kappa ~ 5 < kappa_min = 15): a threshold exists but no mode is
  // usable, so the feature is never consulted.
  FingerModel m = build(1, 120, [](Rng& rng, int t) {
    const double yaw = 360 * rng.uniform();
    if (t % 3 == 2) return Trial{360 * rng.uniform(), 0.3, {{0.3 * rng.uniform(), yaw}}};
    return Trial{wrap_deg(yaw + 50 + 25 * rng.normal()), 0.1, {{0.9, yaw}}};
  });
  const FeatureSummary f = m.feature_summary(0);
  EXPECT_EQ(f.best_mode, -1);
  EXPECT_FALSE(m.recommend(by_id(m, {{0.95, 0.0}})).has_value);
}

TEST(Recommender, NoFeaturesOrNoDataRecommendNothing) {
  FingerModel m(3, LearnerOptions{});
  EXPECT_FALSE(m.recommend(by_id(m, {})).has_value);
  const int id = m.add_feature({{"x", 1}});
  EXPECT_EQ(id, 0);
  EXPECT_FALSE(m.recommend(by_id(m, {{1.0, 0.0}})).has_value);
  EXPECT_THROW(m.recommend(by_id(m, {})), std::invalid_argument);  // misaligned responses
}

TEST(Eq5, HandWorkedExample) {
  // Offsets 0, 90, 180 with mu0 0.1, 0.5, 0.9; mode at 0 with kappa 1: weights e, 1, 1/e, so
  // E = (0.1 e + 0.5 + 0.9/e) / (e + 1 + 1/e) = 0.2699158469582235.
  EXPECT_NEAR(expected_mu0({0, 90, 180}, {0.1, 0.5, 0.9}, 0.0, 1.0), 0.2699158469582235, 1e-14);
  // kappa = 0: the plain mean; a NaN mu0 is skipped; nothing left: NaN.
  EXPECT_NEAR(expected_mu0({0, 90, 180}, {0.1, 0.5, 0.9}, 0.0, 0.0), 0.5, 1e-15);
  EXPECT_NEAR(expected_mu0({0, 90, 180}, {0.1, NAN, 0.9}, 0.0, 0.0), 0.5, 1e-15);
  EXPECT_TRUE(std::isnan(expected_mu0({0}, {NAN}, 0.0, 1.0)));
  // Huge kappa: the weight concentrates on the instance at the mode, without overflow.
  EXPECT_NEAR(expected_mu0({0, 90, 180}, {0.1, 0.5, 0.9}, 90.0, 1e5), 0.5, 1e-12);
}

TEST(Eq5, FingerChoiceTakesTheLowerExpectedMu0) {
  Recommendation two, three;
  EXPECT_EQ(choose_fingers(two, three), 0);
  two.has_value = true;
  two.expected_mu0 = 0.3;
  EXPECT_EQ(choose_fingers(two, three), 2);
  three.has_value = true;
  three.expected_mu0 = 0.05;
  EXPECT_EQ(choose_fingers(two, three), 3);
  three.expected_mu0 = 0.3;
  EXPECT_EQ(choose_fingers(two, three), 2);  // tie: two fingers
  three.expected_mu0 = NAN;
  EXPECT_EQ(choose_fingers(two, three), 2);  // no estimate counts as worse
  two.has_value = false;
  EXPECT_EQ(choose_fingers(two, three), 3);
}

TEST(Eq5, LearnerChoosesFingersFromTheInstanceLists) {
  // The same visual feature in both models; two-finger grasps achieved mu0 ~ 0.6 near the mode,
  // three-finger grasps ~ 0.05 (a triangle). Eq. 5 must pick 3.
  LearnerOptions eq5 = no_pruning();
  eq5.finger_neighbours = 0;
  Learner learner(eq5);
  for (int fingers : {2, 3}) {
    FingerModel& m = learner.model(fingers);
    m.add_feature({{"synthetic", 0}});
    for (int t = 0; t < 80; ++t) {
      Rng rng(5, t, Purpose::kTest, fingers);
      const double yaw = 360 * rng.uniform();
      const bool object = t % 4 != 3;
      const double theta_hand =
          object ? wrap_deg(yaw + 60 + 2 * rng.normal()) : 360 * rng.uniform();
      const double mu0 = fingers == 2 ? 0.6 + 0.05 * rng.uniform() : 0.05 + 0.02 * rng.uniform();
      Recommendation exact;
      exact.has_value = true;
      exact.theta_hand_deg = theta_hand;
      m.learn(by_id(m, {{object ? 0.9 : 0.2 * rng.uniform(), yaw}}), theta_hand, mu0, exact, rng);
    }
    m.reestimate_all();
  }
  const FingerChoice c = learner.choose(by_id(learner.model(2), {{0.95, 10.0}}),
                                        by_id(learner.model(3), {{0.95, 10.0}}));
  ASSERT_TRUE(c.two.has_value);
  ASSERT_TRUE(c.three.has_value);
  EXPECT_NEAR(c.two.expected_mu0, 0.625, 0.03);
  EXPECT_NEAR(c.three.expected_mu0, 0.06, 0.01);
  EXPECT_EQ(c.fingers, 3);
  EXPECT_LT(dist_deg(c.recommendation.theta_hand_deg, 70.0), 2.0);
}

// Feeds one grasp as a correctly predicted one (no re-estimation inside learn).
void learn_exact(FingerModel& m, const std::vector<FeatureResponse>& responses, double theta_hand,
                 double mu0, Rng& rng) {
  Recommendation exact;
  exact.has_value = true;
  exact.theta_hand_deg = theta_hand;
  m.learn(by_id(m, responses), theta_hand, mu0, exact, rng);
}

TEST(NearestImages, HandWorkedExample) {
  FingerModel m(2, no_pruning());
  m.add_feature({{"synthetic", 0}});
  m.add_feature({{"synthetic", 1}});
  Rng rng(1, 0, Purpose::kTest, 0);
  // Two groups of images: A (strengths ~0.9, 0.2; mu0 0.01-0.03), B (~0.3, 0.9; mu0 0.6-0.62),
  // and one A-like image without a mu0 (infeasible grasp: never a neighbour).
  learn_exact(m, {{0.9, 0}, {0.2, 0}}, 0, 0.01, rng);
  learn_exact(m, {{0.3, 0}, {0.9, 0}}, 0, 0.60, rng);
  learn_exact(m, {{0.85, 0}, {0.25, 0}}, 0, 0.02, rng);
  learn_exact(m, {{0.25, 0}, {0.95, 0}}, 0, 0.61, rng);
  learn_exact(m, {{0.96, 0}, {0.14, 0}}, 0, 0.03, rng);
  learn_exact(m, {{0.35, 0}, {0.85, 0}}, 0, 0.62, rng);
  learn_exact(m, {{0.9, 0}, {0.2, 0}}, 0, NAN, rng);
  const std::vector<FeatureResponse> a = {{0.9, 0}, {0.2, 0}}, b = {{0.3, 0}, {0.9, 0}};
  // From a: distances 0, 0.05, 0.06 to the A grasps, >= 0.6 to the B grasps.
  EXPECT_DOUBLE_EQ(m.nearest_images_mu0(by_id(m, a), 1), 0.01);
  EXPECT_DOUBLE_EQ(m.nearest_images_mu0(by_id(m, a), 2), (0.01 + 0.02) / 2);
  EXPECT_DOUBLE_EQ(m.nearest_images_mu0(by_id(m, a), 3), (0.01 + 0.02 + 0.03) / 3);
  EXPECT_DOUBLE_EQ(m.nearest_images_mu0(by_id(m, b), 3), (0.60 + 0.61 + 0.62) / 3);
  EXPECT_NEAR(m.nearest_images_mu0(by_id(m, a), 100), (0.01 + 0.02 + 0.03 + 0.60 + 0.61 + 0.62) / 6,
              1e-15);
  // A feature added later observed only the later grasps: the distance to a grasp uses only the
  // features that observed it, and an exact tie goes to the earlier grasp.
  m.add_feature({{"synthetic", 2}});
  learn_exact(m, {{0.3, 0}, {0.9, 0}, {0.5, 0}}, 0, 0.70, rng);
  EXPECT_DOUBLE_EQ(m.nearest_images_mu0(by_id(m, {{0.9, 0}, {0.2, 0}, {0.2, 0}}), 1), 0.01);
  EXPECT_DOUBLE_EQ(m.nearest_images_mu0(by_id(m, {{0.3, 0}, {0.9, 0}, {0.5, 0}}), 1),
                   0.60);  // tie at 0
  // 0.02 / 3 to the new grasp, 0.02 / 2 to the first B grasp:
  EXPECT_DOUBLE_EQ(m.nearest_images_mu0(by_id(m, {{0.32, 0}, {0.9, 0}, {0.5, 0}}), 1), 0.70);
  // 0.4 / 3 to the new grasp (feature 2 disagrees), 0 to the first B grasp:
  EXPECT_DOUBLE_EQ(m.nearest_images_mu0(by_id(m, {{0.3, 0}, {0.9, 0}, {0.9, 0}}), 1), 0.60);
  EXPECT_THROW(m.nearest_images_mu0(by_id(m, a), 1),
               std::invalid_argument);  // wrong response count
  EXPECT_THROW(m.nearest_images_mu0(by_id(m, {{0.9, 0}, {0.2, 0}, {0.2, 0}}), 0),
               std::invalid_argument);
  FingerModel empty(2, no_pruning());
  empty.add_feature({{"synthetic", 0}});
  EXPECT_TRUE(std::isnan(empty.nearest_images_mu0(by_id(empty, {{0.5, 0}}), 3)));
}

// The failure of Eq. 5 that finger_neighbours addresses: the feature that recommends fires on
// both objects, so its instance list mixes box grasps (2 fingers good, 3 bad) and triangle
// grasps (the opposite) and Eq. 5 gives both counts about the same E^[M0]. A second feature
// responds strongly only to boxes; the nearest images then separate the two objects.
TEST(NearestImages, ChooseTheFingersThatEq5CannotSeparate) {
  auto train = [](Learner& learner) {
    for (int fingers : {2, 3}) {
      FingerModel& m = learner.model(fingers);
      m.add_feature({{"edge", 0}});
      m.add_feature({{"corner", 1}});
      for (int t = 0; t < 120; ++t) {
        Rng rng(9, t, Purpose::kTest, fingers);
        const double yaw = 360 * rng.uniform();
        const int object = t % 3;  // 0 box, 1 triangle, 2 nothing recognisable
        const double theta_hand =
            object < 2 ? wrap_deg(yaw + 60 + 2 * rng.normal()) : 360 * rng.uniform();
        const bool good = (object == 0) == (fingers == 2);
        const double mu0 = good ? 0.01 + 0.01 * rng.uniform() : 0.58 + 0.01 * rng.uniform();
        const double edge = object < 2 ? 0.9 + 0.05 * rng.uniform() : 0.2 * rng.uniform();
        const double corner = object == 0 ? 0.9 + 0.05 * rng.uniform() : 0.3 * rng.uniform();
        learn_exact(m, {{edge, yaw}, {corner, 360 * rng.uniform()}}, theta_hand, mu0, rng);
      }
      m.reestimate_all();
    }
  };
  const std::vector<FeatureResponse> box = {{0.93, 10.0}, {0.92, 200.0}};
  const std::vector<FeatureResponse> triangle = {{0.93, 10.0}, {0.1, 200.0}};
  LearnerOptions eq5 = no_pruning();
  eq5.finger_neighbours = 0;
  Learner paper(eq5);
  train(paper);
  const FingerChoice p = paper.choose(by_id(paper.model(2), box), by_id(paper.model(3), box));
  ASSERT_TRUE(p.two.has_value && p.three.has_value);
  EXPECT_EQ(p.two.feature_id, 0);  // the edge recommends (the corner has no consistent offset)
  EXPECT_NEAR(p.two.expected_mu0, 0.3, 0.1);  // box and triangle grasps mixed
  EXPECT_NEAR(p.three.expected_mu0, 0.3, 0.1);

  LearnerOptions knn = no_pruning();
  knn.finger_neighbours = 5;
  Learner neighbours(knn);
  train(neighbours);
  const FingerChoice on_box =
      neighbours.choose(by_id(neighbours.model(2), box), by_id(neighbours.model(3), box));
  EXPECT_EQ(on_box.fingers, 2);
  EXPECT_LT(on_box.two.expected_mu0, 0.03);
  EXPECT_GT(on_box.three.expected_mu0, 0.55);
  EXPECT_LT(dist_deg(on_box.recommendation.theta_hand_deg, 70.0), 2.0);
  const FingerChoice on_triangle =
      neighbours.choose(by_id(neighbours.model(2), triangle), by_id(neighbours.model(3), triangle));
  EXPECT_EQ(on_triangle.fingers, 3);
  EXPECT_GT(on_triangle.two.expected_mu0, 0.55);
  EXPECT_LT(on_triangle.three.expected_mu0, 0.03);
}

TEST(ModelFile, RoundTripsAndRejectsForeignFiles) {
  Learner learner;
  FingerModel& m = learner.model(2);
  m.add_feature({{"kind", "edgel"}, {"vector", {1.0, 0.0}}});
  m.add_feature({{"kind", "texel"}});
  for (int t = 0; t < 40; ++t) {
    Rng rng(8, t, Purpose::kTest, 0);
    const double yaw = 360 * rng.uniform();
    const bool object = t % 3 != 0;
    const double theta_hand = object ? wrap_deg(yaw + 10) : 360 * rng.uniform();
    Recommendation used = m.recommend(by_id(m, {{object ? 0.9 : 0.1, yaw}, noise(rng)}));
    m.learn(by_id(m, {{object ? 0.9 : 0.1, yaw}, noise(rng)}), theta_hand, t % 5 == 0 ? NAN : 0.2,
            used, rng);
  }
  const nlohmann::json j = learner.to_json();
  EXPECT_EQ(j["schema"], "graspcue-learner");
  EXPECT_EQ(j["version"], 1);
  const Learner back = Learner::from_json(j, LearnerOptions{});
  EXPECT_EQ(back.to_json(), j);
  EXPECT_EQ(back.model(2).feature_definition(0), m.feature_definition(0));
  const std::vector<FeatureResponse> probe = {{0.95, 33.0}, {0.5, 1.0}};
  const Recommendation a = m.recommend(by_id(m, probe)),
                       b = back.model(2).recommend(by_id(back.model(2), probe));
  EXPECT_EQ(a.has_value, b.has_value);
  EXPECT_EQ(a.theta_hand_deg, b.theta_hand_deg);
  // Through a file.
  const auto path = std::filesystem::temp_directory_path() / "graspcue-learning-model-test.json";
  learner.save(path);
  EXPECT_EQ(Learner::load(path, LearnerOptions{}).to_json(), j);
  std::filesystem::remove(path);
  // Foreign or damaged content.
  nlohmann::json wrong = j;
  wrong["schema"] = "something-else";
  EXPECT_THROW(Learner::from_json(wrong, LearnerOptions{}), BadInput);
  wrong = j;
  wrong["version"] = 2;
  EXPECT_THROW(Learner::from_json(wrong, LearnerOptions{}), BadInput);
  wrong = j;
  wrong["models"][0]["features"][0]["observations"]["instance"][0] = 100000;
  EXPECT_THROW(Learner::from_json(wrong, LearnerOptions{}), BadInput);
  wrong = j;
  wrong["models"][0].erase("instances");
  EXPECT_THROW(Learner::from_json(wrong, LearnerOptions{}), BadInput);
  EXPECT_THROW(Learner::load("/nonexistent/model.json", LearnerOptions{}), BadInput);
}

// A model read on its own runs with the options of the run that learned it: every field comes
// back from the file, a field the file lacks keeps its default, and a wrong one is bad input.
TEST(ModelFile, StoresTheOptionsItWasLearnedWith) {
  LearnerOptions o;
  o.error_threshold_deg = 7.5;
  o.kappa_min = 30;
  o.kappa_max = 800;
  o.kmax = 3;
  o.min_points_per_mode = 4;
  o.mixture_restarts = 2;
  o.mixture_stop_after_worse = 0;
  o.em_passes = 2;
  o.require_correct_above = false;
  o.prune_every = 10;
  o.prune_unused_after = 50;
  o.max_features = 77;
  o.finger_neighbours = 0;
  o.recommend = RecommendWhat::kConfiguration;
  const nlohmann::json j = Learner(o).to_json();
  EXPECT_EQ(j["options"]["recommend"], "configuration");
  const LearnerOptions back = Learner::stored_options(j);
  EXPECT_EQ(back.error_threshold_deg, 7.5);
  EXPECT_EQ(back.kappa_min, 30);
  EXPECT_EQ(back.kappa_max, 800);
  EXPECT_EQ(back.kmax, 3);
  EXPECT_EQ(back.min_points_per_mode, 4);
  EXPECT_EQ(back.mixture_restarts, 2);
  EXPECT_EQ(back.mixture_stop_after_worse, 0);
  EXPECT_EQ(back.em_passes, 2);
  EXPECT_FALSE(back.require_correct_above);
  EXPECT_EQ(back.prune_every, 10);
  EXPECT_EQ(back.prune_unused_after, 50);
  EXPECT_EQ(back.max_features, 77);
  EXPECT_EQ(back.finger_neighbours, 0);
  EXPECT_EQ(back.recommend, RecommendWhat::kConfiguration);
  EXPECT_EQ(Learner::from_json(j, back).to_json(), j);
  // Older files: no "recommend" (it keeps its default), or the enum as its number.
  nlohmann::json old = j;
  old["options"].erase("recommend");
  EXPECT_EQ(Learner::stored_options(old).recommend, RecommendWhat::kOrientation);
  EXPECT_EQ(Learner::stored_options(old).kmax, 3);
  old["options"]["recommend"] = 1;
  EXPECT_EQ(Learner::stored_options(old).recommend, RecommendWhat::kConfiguration);
  // Wrong types, values out of range, broken rules between fields.
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, nlohmann::json>>{{"kappa_min", "x"},
                                                           {"kmax", 2.5},
                                                           {"require_correct_above", 1},
                                                           {"kmax", 0},
                                                           {"kappa_min", 900.0},
                                                           {"recommend", "everything"},
                                                           {"recommend", 7},
                                                           // 2^32 + 3 and 2^32 + 1 would wrap
                                                           // to 3 and 1, both in range.
                                                           {"kmax", int64_t{4294967299}},
                                                           {"recommend", int64_t{4294967297}},
                                                           {"em_passes", UINT64_MAX}}) {
    nlohmann::json wrong = j;
    wrong["options"][key] = value;
    try {
      Learner::stored_options(wrong, "m.json");
      ADD_FAILURE() << key << " = " << value.dump() << " was accepted";
    } catch (const BadInput& e) {
      EXPECT_NE(std::string(e.what()).find("m.json: options." + key), std::string::npos)
          << e.what();
    }
  }
}

TEST(Pruning, DropsFeaturesUnusedForAWhile) {
  LearnerOptions o;
  o.prune_every = 10;
  o.prune_unused_after = 30;
  FingerModel m(2, o);
  m.add_feature({{"f", 0}});
  m.add_feature({{"f", 1}});
  for (int t = 0; t < 60; ++t) {
    Rng rng(6, t, Purpose::kTest, 0);
    if (t == 25) m.add_feature({{"f", 2}}, InstanceResponse{m.num_instances() - 1, {0.5, 0.0}});
    std::vector<FeatureResponse> r(m.feature_ids().size(), FeatureResponse{0.5, 10.0});
    Recommendation used;  // pretend feature 0 made every recommendation, and it was right
    used.has_value = true;
    used.feature_id = 0;
    used.theta_hand_deg = 40;
    const LearnOutcome out = m.learn(by_id(m, r), 40, 0.1, used, rng);
    if (t == 29) {  // 30 grasps: feature 1, never used, goes; feature 2 is too young
      EXPECT_EQ(out.pruned, std::vector<int>{1});
    }
  }
  // Feature 2 was created after grasp 25 and never used: gone at grasp 60 (35 >= 30).
  EXPECT_EQ(m.feature_ids(), std::vector<int>{0});
  EXPECT_EQ(m.feature_summary(0).uses, 60);
}

// Section 4.2: features are made when the hand "needs to be corrected by more than t_e". Without a
// recommendation the grasp began from an arbitrary start: if the controller did not need to turn
// the hand by t_e from there, there is nothing to learn; otherwise the missing prediction was as
// bad as a wrong one.
TEST(Learn, AnUnrecommendedGraspTeachesOnlyWhenItsStartNeededCorrecting) {
  for (const double start : {37.0, 80.0}) {
    FingerModel m(2, LearnerOptions{});
    m.add_feature({{"f", 0}});
    Rng rng(8, 1, Purpose::kTest, 0);
    const Recommendation none;  // nothing fired
    const std::vector<FeatureResponse> r = {{0.1, 0.0}};
    const LearnOutcome out = m.learn(by_id(m, r), 40.0, 0.1, none, rng, start);
    const bool needed_correcting = std::abs(start - 40.0) >= LearnerOptions{}.error_threshold_deg;
    EXPECT_NEAR(out.error_deg, std::abs(start - 40.0), 1e-9);
    EXPECT_EQ(out.was_correct, !needed_correcting) << start;
    EXPECT_EQ(out.reestimated, needed_correcting) << start;
    EXPECT_EQ(out.new_features.empty(), !needed_correcting) << start;
  }
  // Without the start the grasp counts as mispredicted (the learner has nothing to judge it by).
  FingerModel m(2, LearnerOptions{});
  m.add_feature({{"f", 0}});
  Rng rng(8, 2, Purpose::kTest, 0);
  const LearnOutcome out = m.learn(by_id(m, {{0.1, 0.0}}), 40.0, 0.1, Recommendation{}, rng);
  EXPECT_FALSE(out.was_correct);
  EXPECT_FALSE(out.new_features.empty());
}

TEST(Reestimation, DoesNotDependOnTheThreadCount) {
  auto make = [](int threads) {
    FingerModel m(2, LearnerOptions{});
    m.set_max_threads(threads);
    for (int f = 0; f < 12; ++f) m.add_feature({{"f", f}});
    for (int t = 0; t < 40; ++t) {
      Rng rng(4, t, Purpose::kTest, 0);
      const double yaw = 360 * rng.uniform();
      std::vector<FeatureResponse> r;
      for (int f = 0; f < 12; ++f) {
        r.push_back(f % 3 == 0 ? FeatureResponse{0.9, yaw + 7.0 * f} : noise(rng));
      }
      m.learn(by_id(m, r), wrap_deg(yaw + 20), 0.1, m.recommend(by_id(m, r)), rng);
    }
    return m.to_json();
  };
  EXPECT_EQ(make(1), make(2));
}

}  // namespace
}  // namespace graspcue::learning
