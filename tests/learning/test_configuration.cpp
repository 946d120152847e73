// The configuration record and its recommendation (learning/configuration.h, docs/learning.md,
// "The configuration"): the record in a feature's frame in closed form and its invariance to
// turning and shifting the scene; the weighted maximum-likelihood fit on hand-worked numbers; and a
// synthetic learner world with a known configuration per mode, which the recommendation recovers
// (offset within 1 mm, azimuths within 2 degrees), also after the model file's round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/angles.h"
#include "core/rng.h"
#include "learning/configuration.h"
#include "learning/learner.h"
#include "tests/learning/test_util.h"

namespace graspcue::learning {
namespace {
using testing::by_id;
using testing::sample_von_mises_deg;

TEST(ConfigurationRecord, IsTheHandOffsetTurnedIntoTheFeaturesFrame) {
  // A feature at (0.1, 0.2) turned 90 deg; the hand 5 cm along +y from it lies 5 cm along the
  // feature's own x axis; a finger at 135 deg lies at 45 deg in its frame.
  const GraspConfiguration c{0.1, 0.25, {135.0, 315.0}};
  const ConfigurationRecord r = record_in_feature_frame(c, 0.1, 0.2, 90.0);
  EXPECT_NEAR(r.offset_x_m, 0.05, 1e-12);
  EXPECT_NEAR(r.offset_y_m, 0.0, 1e-12);
  ASSERT_EQ(r.azimuths_deg.size(), 2u);
  EXPECT_NEAR(r.azimuths_deg[0], 45.0, 1e-12);
  EXPECT_NEAR(r.azimuths_deg[1], 225.0, 1e-12);
  const GraspConfiguration back = configuration_from_record(r, 0.1, 0.2, 90.0);
  EXPECT_NEAR(back.hand_x_m, 0.1, 1e-12);
  EXPECT_NEAR(back.hand_y_m, 0.25, 1e-12);
  EXPECT_NEAR(back.finger_azimuths_deg[0], 135.0, 1e-12);
}

TEST(ConfigurationRecord, TurningAndShiftingTheSceneKeepsTheRecord) {
  const GraspConfiguration c{0.031, -0.012, {17.0, 137.0, 257.0}};
  const double fx = 0.01, fy = 0.02, theta_f = 33.0;
  const ConfigurationRecord r0 = record_in_feature_frame(c, fx, fy, theta_f);
  for (const double turn : {-170.0, -45.0, 10.0, 90.0, 181.0}) {
    const double a = deg_to_rad(turn);
    const double sx = 0.04, sy = -0.07;  // the turn is about the origin, then this shift
    auto move = [&](double x, double y, double* ox, double* oy) {
      *ox = std::cos(a) * x - std::sin(a) * y + sx;
      *oy = std::sin(a) * x + std::cos(a) * y + sy;
    };
    GraspConfiguration moved = c;
    move(c.hand_x_m, c.hand_y_m, &moved.hand_x_m, &moved.hand_y_m);
    for (double& az : moved.finger_azimuths_deg) az += turn;
    double mfx = 0, mfy = 0;
    move(fx, fy, &mfx, &mfy);
    const ConfigurationRecord r = record_in_feature_frame(moved, mfx, mfy, theta_f + turn);
    EXPECT_NEAR(r.offset_x_m, r0.offset_x_m, 1e-12) << turn;
    EXPECT_NEAR(r.offset_y_m, r0.offset_y_m, 1e-12) << turn;
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(dist_deg(r.azimuths_deg[k], r0.azimuths_deg[k]), 0.0, 1e-9) << turn;
    }
  }
}

TEST(ConfigurationFit, WeightedMaximumLikelihoodByHand) {
  // Offsets (0, 0) and (0.02, 0) with weights 1 and 3: mean 0.015, variance
  // (1 x 0.015^2 + 3 x 0.005^2) / 4 = 7.5e-5. Azimuths 350 and 10 deg: mean 0 deg; 90 and 90: 90.
  const std::vector<ConfigurationRecord> records = {{0.0, 0.0, {350.0, 90.0}},
                                                    {0.02, 0.0, {10.0, 90.0}}};
  const ConfigurationModel m = fit_configuration(records, {1.0, 3.0}, 500.0);
  ASSERT_TRUE(m.valid);
  EXPECT_NEAR(m.weight, 4.0, 1e-12);
  EXPECT_NEAR(m.mean_x_m, 0.015, 1e-12);
  EXPECT_NEAR(m.mean_y_m, 0.0, 1e-12);
  EXPECT_NEAR(m.var_xx, 7.5e-5, 1e-15);
  EXPECT_NEAR(m.var_xy, 0.0, 1e-15);
  // The weighted mean direction of 350 (weight 1) and 10 (weight 3): atan2(2 sin 10, 4 cos 10).
  EXPECT_NEAR(
      m.azimuth_mean_deg[0],
      rad_to_deg(std::atan2(2 * std::sin(deg_to_rad(10.0)), 4 * std::cos(deg_to_rad(10.0)))), 1e-9);
  EXPECT_NEAR(m.azimuth_mean_deg[1], 90.0, 1e-9);
  EXPECT_NEAR(m.azimuth_kappa[1], 500.0, 1e-9);  // identical angles: the cap
  EXPECT_FALSE(fit_configuration(records, {0.0, 0.0}, 500.0).valid);
  EXPECT_FALSE(fit_configuration({{0, 0, {1.0}}, {0, 0, {1.0, 2.0}}}, {1.0, 1.0}, 500.0).valid);
}

// The synthetic world: five noise features and one that fires (strength above 0.7) in 70 % of the
// grasps, at a random place on the table with theta_f = theta_H - Delta, Delta 40 deg in two
// thirds of them (mode A, kappa about 800) and 220 deg in the rest (mode B, kappa about 80). Each
// mode has its own configuration in the feature's frame, which the grasp ends at up to noise
// (0.5 mm per axis, 1 deg per finger).
struct Mode {
  double delta_deg, kappa, offset_x_m, offset_y_m;
  std::vector<double> azimuths_deg;
};
const Mode kModeA{40.0, 800.0, 0.02, -0.01, {30.0, 210.0}};
const Mode kModeB{220.0, 80.0, -0.015, 0.005, {100.0, 300.0}};

FingerModel learn_world(int trials) {
  LearnerOptions o;
  o.prune_unused_after = 10000000;
  FingerModel m(2, o);
  for (int f = 0; f < 6; ++f) m.add_feature({{"synthetic", f}});
  for (int t = 0; t < trials; ++t) {
    Rng rng(7, t, Purpose::kTest, 0);
    const double theta_hand = 360 * rng.uniform();
    std::vector<FeatureResponse> resp;
    for (int f = 0; f < 5; ++f) {
      resp.push_back({rng.uniform(), 360 * rng.uniform(), 0.2 * rng.uniform() - 0.1,
                      0.2 * rng.uniform() - 0.1});
    }
    GraspConfiguration config{0.2 * rng.uniform() - 0.1, 0.2 * rng.uniform() - 0.1, {0.0, 180.0}};
    if (rng.uniform() < 0.7) {
      const Mode& mode = rng.uniform() < 2.0 / 3.0 ? kModeA : kModeB;
      const double theta_f = sample_von_mises_deg(rng, theta_hand - mode.delta_deg, mode.kappa);
      const double fx = 0.1 * rng.uniform() - 0.05, fy = 0.1 * rng.uniform() - 0.05;
      ConfigurationRecord truth{
          mode.offset_x_m + 0.0005 * rng.normal(),
          mode.offset_y_m + 0.0005 * rng.normal(),
          {mode.azimuths_deg[0] + rng.normal(), mode.azimuths_deg[1] + rng.normal()}};
      config = configuration_from_record(truth, fx, fy, theta_f);
      resp.push_back({0.7 + 0.3 * rng.uniform(), theta_f, fx, fy});
    } else {
      resp.push_back({0.5 * rng.uniform(), 360 * rng.uniform(), 0.0, 0.0});
    }
    Recommendation exact;
    exact.has_value = true;
    exact.theta_hand_deg = theta_hand;
    m.learn(by_id(m, resp), theta_hand, 0.1, exact, rng, std::nullopt, config);
  }
  m.reestimate_all();
  return m;
}

void expect_mode_a_at(const Recommendation& rec, double fx, double fy, double theta_f) {
  ASSERT_TRUE(rec.has_value);
  EXPECT_EQ(rec.feature_id, 5);
  EXPECT_LT(dist_deg(rec.delta_theta_deg, kModeA.delta_deg), 1.0);
  ASSERT_TRUE(rec.has_configuration);
  ConfigurationRecord truth{kModeA.offset_x_m, kModeA.offset_y_m, kModeA.azimuths_deg};
  const GraspConfiguration want = configuration_from_record(truth, fx, fy, theta_f);
  EXPECT_LT(std::hypot(rec.configuration.hand_x_m - want.hand_x_m,
                       rec.configuration.hand_y_m - want.hand_y_m),
            0.001);
  ASSERT_EQ(rec.configuration.finger_azimuths_deg.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_LT(dist_deg(rec.configuration.finger_azimuths_deg[k], want.finger_azimuths_deg[k]), 2.0)
        << k;
  }
}

TEST(ConfigurationRecommendation, RecoversTheKnownConfigurationOfTheRecommendedMode) {
  FingerModel m = learn_world(240);
  const FeatureSummary s = m.feature_summary(5);
  ASSERT_GE(s.best_mode, 0);
  ASSERT_GE(s.mixture.k, 2);  // both modes found: the records are weighted by mode
  for (const auto& [fx, fy, theta_f] :
       {std::tuple<double, double, double>{0.05, -0.03, 70.0}, {-0.02, 0.04, 250.0}}) {
    std::vector<FeatureResponse> r(6, {0.1, 0.0, 0.0, 0.0});
    r[5] = {0.95, theta_f, fx, fy};
    expect_mode_a_at(m.recommend(by_id(m, r)), fx, fy, theta_f);
  }
  // Without a location on this image there is no configuration, only the orientation.
  std::vector<FeatureResponse> r(6, {0.1, 0.0, 0.0, 0.0});
  r[5] = {0.95, 70.0};
  const Recommendation bare = m.recommend(by_id(m, r));
  ASSERT_TRUE(bare.has_value);
  EXPECT_FALSE(bare.has_configuration);
}

TEST(ConfigurationRecommendation, SurvivesTheModelFilesRoundTrip) {
  FingerModel m = learn_world(120);
  const FingerModel back = FingerModel::from_json(m.to_json(), m.options());
  std::vector<FeatureResponse> r(6, {0.1, 0.0, 0.0, 0.0});
  r[5] = {0.95, 10.0, 0.01, 0.02};
  const Recommendation a = m.recommend(by_id(m, r));
  const Recommendation b = back.recommend(by_id(back, r));
  ASSERT_TRUE(a.has_configuration);
  ASSERT_TRUE(b.has_configuration);
  EXPECT_EQ(a.configuration.hand_x_m, b.configuration.hand_x_m);
  EXPECT_EQ(a.configuration.hand_y_m, b.configuration.hand_y_m);
  EXPECT_EQ(a.configuration.finger_azimuths_deg, b.configuration.finger_azimuths_deg);
  EXPECT_EQ(m.to_json(), back.to_json());
}

// --- Combining the firing features (learning.configuration_combine = "precision").

TEST(ConfigurationPrediction, TurnsTheModesGaussianIntoTheWorld) {
  ConfigurationModel m;
  m.valid = true;
  m.mean_x_m = 0.02;
  m.var_xx = 4e-4;
  m.var_yy = 1e-4;
  m.azimuth_mean_deg = {10.0, 190.0};
  m.azimuth_kappa = {50.0, 60.0};
  // Turned 90 deg at (0.1, 0): the mean 2 cm along +y, the axes' variances swapped.
  const ConfigurationPrediction p = predict_configuration(m, 0.1, 0.0, 90.0);
  EXPECT_NEAR(p.x_m, 0.1, 1e-12);
  EXPECT_NEAR(p.y_m, 0.02, 1e-12);
  EXPECT_NEAR(p.var_xx, 1e-4, 1e-15);
  EXPECT_NEAR(p.var_yy, 4e-4, 1e-15);
  EXPECT_NEAR(p.var_xy, 0.0, 1e-15);
  EXPECT_NEAR(p.azimuth_deg[0], 100.0, 1e-9);
  EXPECT_NEAR(p.azimuth_deg[1], 280.0, 1e-9);
  EXPECT_EQ(p.azimuth_kappa, m.azimuth_kappa);
  // Turned 45 deg: var_xy = (4e-4 - 1e-4) / 2, the trace kept.
  const ConfigurationPrediction q = predict_configuration(m, 0.0, 0.0, 45.0);
  EXPECT_NEAR(q.var_xy, 1.5e-4, 1e-15);
  EXPECT_NEAR(q.var_xx + q.var_yy, 5e-4, 1e-15);
}

ConfigurationPrediction at(double x, double y, double vxx, double vyy, double vxy,
                           std::vector<double> az, std::vector<double> kappa) {
  ConfigurationPrediction p;
  p.x_m = x;
  p.y_m = y;
  p.var_xx = vxx;
  p.var_yy = vyy;
  p.var_xy = vxy;
  p.azimuth_deg = std::move(az);
  p.azimuth_kappa = std::move(kappa);
  return p;
}

TEST(ConfigurationCombine, IsTheProductOfTheGaussiansAndOfTheVonMises) {
  // Isotropic variances 1e-4 and 4e-4 at x = 0 and 1 cm: the mean is (4 * 0 + 1 * 0.01) / 5.
  const GraspConfiguration iso = combine_predictions(
      {at(0, 0, 1e-4, 1e-4, 0, {0.0}, {1.0}), at(0.01, 0, 4e-4, 4e-4, 0, {90.0}, {1.0})}, 0.0);
  EXPECT_NEAR(iso.hand_x_m, 0.002, 1e-12);
  EXPECT_NEAR(iso.hand_y_m, 0.0, 1e-12);
  EXPECT_NEAR(iso.finger_azimuths_deg[0], 45.0, 1e-9);  // equal kappa: the bisector
  // One knows x well, the other y: the combination takes each from the one that knows it.
  const GraspConfiguration cross = combine_predictions(
      {at(0.03, 0.5, 1e-8, 1.0, 0, {350.0}, {3.0}), at(0.5, -0.02, 1.0, 1e-8, 0, {170.0}, {1.0})},
      0.0);
  EXPECT_NEAR(cross.hand_x_m, 0.03, 1e-6);
  EXPECT_NEAR(cross.hand_y_m, -0.02, 1e-6);
  EXPECT_NEAR(cross.finger_azimuths_deg[0], 350.0, 1e-9);  // 3 against 1 the opposite way
  // A correlated Gaussian against an isotropic one, worked by hand: S1 = [[2, 1], [1, 2]] e-4
  // (precision [[2, -1], [-1, 2]] / 3e-4) at (0, 0), S2 = 1e-4 I at (0.01, 0). Sum of precisions
  // [[5, -1], [-1, 5]] / 3e-4, right side (0.03, 0) / 3e-4: mean = [[5, 1], [1, 5]] / 24 * (0.03,
  // 0) = (0.00625, 0.00125).
  const GraspConfiguration corr = combine_predictions(
      {at(0, 0, 2e-4, 2e-4, 1e-4, {0.0}, {1.0}), at(0.01, 0, 1e-4, 1e-4, 0, {0.0}, {1.0})}, 0.0);
  EXPECT_NEAR(corr.hand_x_m, 0.00625, 1e-12);
  EXPECT_NEAR(corr.hand_y_m, 0.00125, 1e-12);
  // Two exact fits (variance 0) are kept finite by the floor and meet halfway.
  const GraspConfiguration exact = combine_predictions(
      {at(0, 0, 0, 0, 0, {0.0}, {1.0}), at(0.02, 0.01, 0, 0, 0, {0.0}, {1.0})}, 1e-3);
  EXPECT_NEAR(exact.hand_x_m, 0.01, 1e-12);
  EXPECT_NEAR(exact.hand_y_m, 0.005, 1e-12);
  // One prediction is itself.
  const GraspConfiguration one =
      combine_predictions({at(0.07, -0.03, 1e-4, 2e-4, 5e-5, {12.0, 250.0}, {5.0, 9.0})}, 1e-3);
  EXPECT_NEAR(one.hand_x_m, 0.07, 1e-12);
  EXPECT_NEAR(one.hand_y_m, -0.03, 1e-12);
  EXPECT_NEAR(one.finger_azimuths_deg[1], 250.0, 1e-9);
  EXPECT_THROW(combine_predictions({}, 1e-3), std::invalid_argument);
  EXPECT_THROW(combine_predictions({at(0, 0, 1e-4, 1e-4, 0, {0.0}, {1.0}),
                                    at(0, 0, 1e-4, 1e-4, 0, {0.0, 180.0}, {1.0, 1.0})},
                                   1e-3),
               std::invalid_argument);
}

// Two features fire on the same grasp, each matching 4 mm (per axis) off its true place on the
// object, independently. The winner's prediction is off by its own noise; the product of the two
// features' Gaussians averages two independent errors, so its mean squared error is about half
// (the variance of the precision-weighted mean of two equal-variance estimates). The other
// features fire at random and predict other orientations, so the combination leaves them out.
TEST(ConfigurationCombine, TwoFeaturesThatFireTogetherHalveTheWinnersSquaredError) {
  constexpr double kSigma = 0.004;
  const double offsets[2][2] = {{0.03, 0.0}, {-0.01, 0.02}};  // hand - match, feature frame
  const double deltas[2] = {40.0, 130.0};                     // theta_H - theta_f
  auto scene = [&](Rng& rng, bool object, double hx, double hy, double theta_hand) {
    std::vector<FeatureResponse> resp;
    for (int f = 0; f < 4; ++f) {
      resp.push_back({0.6 * rng.uniform(), 360 * rng.uniform(), 0.2 * rng.uniform() - 0.1,
                      0.2 * rng.uniform() - 0.1});
    }
    for (int f = 0; f < 2; ++f) {
      if (!object) {
        resp.push_back({0.5 * rng.uniform(), 360 * rng.uniform(), 0.0, 0.0});
        continue;
      }
      const double theta_f = sample_von_mises_deg(rng, theta_hand - deltas[f], 2000.0);
      const double a = deg_to_rad(theta_f);
      // The match lies where the hand minus the turned offset is, plus the match's noise.
      const double mx =
          hx - (std::cos(a) * offsets[f][0] - std::sin(a) * offsets[f][1]) + kSigma * rng.normal();
      const double my =
          hy - (std::sin(a) * offsets[f][0] + std::cos(a) * offsets[f][1]) + kSigma * rng.normal();
      resp.push_back({0.8 + 0.2 * rng.uniform(), theta_f, mx, my});
    }
    return resp;
  };
  LearnerOptions o;
  o.prune_unused_after = 10000000;
  FingerModel m(2, o);
  for (int f = 0; f < 6; ++f) m.add_feature({{"synthetic", f}});
  for (int t = 0; t < 300; ++t) {
    Rng rng(11, t, Purpose::kTest, 0);
    const double theta_hand = 360 * rng.uniform();
    const double hx = 0.1 * rng.uniform() - 0.05, hy = 0.1 * rng.uniform() - 0.05;
    const bool object = rng.uniform() < 0.7;
    const GraspConfiguration config{hx, hy, {theta_hand, theta_hand + 180.0}};
    Recommendation exact;
    exact.has_value = true;
    exact.theta_hand_deg = theta_hand;
    m.learn(by_id(m, scene(rng, object, hx, hy, theta_hand)), theta_hand, 0.1, exact, rng,
            std::nullopt, config);
  }
  m.reestimate_all();
  LearnerOptions po = m.options();
  po.configuration_combine = ConfigurationCombine::kPrecision;
  const FingerModel p = FingerModel::from_json(m.to_json(), po);
  double se_winner = 0, se_combined = 0;
  int n = 0;
  for (int t = 0; t < 200; ++t) {
    Rng rng(12, t, Purpose::kTest, 0);
    const double theta_hand = 360 * rng.uniform();
    const double hx = 0.1 * rng.uniform() - 0.05, hy = 0.1 * rng.uniform() - 0.05;
    const std::vector<FeatureResponse> resp = scene(rng, true, hx, hy, theta_hand);
    const Recommendation w = m.recommend(by_id(m, resp));
    const Recommendation c = p.recommend(by_id(p, resp));
    ASSERT_TRUE(w.has_configuration && c.has_configuration);
    ASSERT_EQ(w.feature_id, c.feature_id);  // the orientation is the winner's either way
    ASSERT_EQ(w.theta_hand_deg, c.theta_hand_deg);
    se_winner +=
        std::pow(w.configuration.hand_x_m - hx, 2) + std::pow(w.configuration.hand_y_m - hy, 2);
    se_combined +=
        std::pow(c.configuration.hand_x_m - hx, 2) + std::pow(c.configuration.hand_y_m - hy, 2);
    ++n;
  }
  // Expected: 2 sigma^2 = 3.2e-5 m^2 per grasp for the winner, half of it combined.
  const double mse_winner = se_winner / n, mse_combined = se_combined / n;
  EXPECT_NEAR(mse_winner, 2 * kSigma * kSigma, 0.5 * kSigma * kSigma);
  EXPECT_NEAR(mse_combined / mse_winner, 0.5, 0.15);
}

}  // namespace
}  // namespace graspcue::learning
