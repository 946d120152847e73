// Features: sampling and expansion reproduce their source, the edgel compound's known answer
// cos(theta_l - theta_p), JSON round trips and bad JSON, thread-count independence.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>

#include "core/angles.h"
#include "core/errors.h"
#include "tests/vision/synthetic.h"
#include "vision/vision.h"

namespace graspcue::vision {
namespace {

TEST(VisionFeatures, SampledPrimitiveMatchesWithStrengthOneAtItsSource) {
  VisionOptions o;
  const ImagePlanes p = compute_planes(testing::rendered_like(160, 120, 1), o);
  for (PrimitiveKind kind : {PrimitiveKind::kEdgel, PrimitiveKind::kTexel}) {
    for (uint64_t i = 0; i < 20; ++i) {
      Rng rng(7, i, Purpose::kTest, 0);
      int sx = -1, sy = -1;
      const Feature f = sample_primitive(p, kind, rng, o, &sx, &sy);
      ASSERT_EQ(f.order(), 1);
      EXPECT_EQ(f.parts[0].prim.pattern.size(), kind == PrimitiveKind::kEdgel ? 2u : 18u);
      EXPECT_TRUE(p.is_salient(sy * p.width() + sx));
      const Match at = evaluate_at(f, p, sx, sy, o);
      EXPECT_NEAR(at.strength, 1.0, 1e-5);
      EXPECT_EQ(at.orientation_deg, p.orientation_deg(sx, sy));
      const Match best = evaluate(f, p, o);
      EXPECT_NEAR(best.strength, 1.0, 1e-5);
      EXPECT_TRUE(best.found);
    }
  }
}

TEST(VisionFeatures, SamplingIsAPureFunctionOfTheStream) {
  VisionOptions o;
  const ImagePlanes p = compute_planes(testing::photo_like(120, 100, 2), o);
  Rng a(3, 4, Purpose::kFeaturePrimitive, 5), b(3, 4, Purpose::kFeaturePrimitive, 5);
  EXPECT_EQ(sample_primitive(p, PrimitiveKind::kTexel, a, o).to_json(),
            sample_primitive(p, PrimitiveKind::kTexel, b, o).to_json());
}

TEST(VisionFeatures, WindowSamplingStaysInTheWindowAndFallsBackToTheWholeImage) {
  VisionOptions o;
  const ImagePlanes p = compute_planes(testing::rendered_like(160, 120, 1), o);
  ASSERT_FALSE(p.salient().empty());
  // A window around a salient pixel: every draw is salient and inside the radius.
  const int centre = p.salient()[p.salient().size() / 2];
  const double cx = centre % p.width(), cy = centre / p.width(), radius = 12.0;
  for (uint64_t i = 0; i < 30; ++i) {
    Rng rng(4, i, Purpose::kTest, 0);
    int sx = -1, sy = -1;
    sample_primitive_in_window(p, PrimitiveKind::kTexel, cx, cy, radius, rng, o, &sx, &sy);
    EXPECT_TRUE(p.is_salient(sy * p.width() + sx));
    EXPECT_LE(std::hypot(sx - cx, sy - cy), radius) << sx << "," << sy;
  }
  // No window (radius 0), or a window holding no salient pixel: the whole-image draw, from the
  // same stream.
  int far = -1;
  for (int i = 0; i < p.width() * p.height() && far < 0; ++i) {
    bool clear = true;
    for (int s : p.salient()) {
      const double dx = s % p.width() - i % p.width(), dy = s / p.width() - i / p.width();
      if (dx * dx + dy * dy <= 4.0) clear = false;
    }
    if (clear) far = i;
  }
  ASSERT_GE(far, 0);
  for (double r : {0.0, 2.0}) {
    const double fx = r > 0 ? far % p.width() : cx, fy = r > 0 ? far / p.width() : cy;
    Rng a(8, 1, Purpose::kTest, 0), b(8, 1, Purpose::kTest, 0);
    int ax, ay, bx, by;
    sample_primitive_in_window(p, PrimitiveKind::kTexel, fx, fy, r, a, o, &ax, &ay);
    sample_primitive(p, PrimitiveKind::kTexel, b, o, &bx, &by);
    EXPECT_EQ(ax, bx);
    EXPECT_EQ(ay, by);
  }
}

TEST(VisionFeatures, ExpandedCompoundMatchesItsSourceAndStopsAtMaxOrder) {
  VisionOptions o;
  const ImagePlanes p = compute_planes(testing::rendered_like(160, 120, 1), o);
  for (uint64_t i = 0; i < 10; ++i) {
    Rng rng(9, i, Purpose::kTest, 0);
    int sx, sy;
    Feature f = sample_primitive(p, i % 2 ? PrimitiveKind::kEdgel : PrimitiveKind::kTexel, rng, o,
                                 &sx, &sy);
    const Match anchor = evaluate_at(f, p, sx, sy, o);
    for (int order = 2; order <= o.max_order; ++order) {
      std::optional<Feature> g = expand(f, anchor, p, rng, o);
      ASSERT_TRUE(g.has_value()) << "order " << order;
      ASSERT_EQ(g->order(), order);
      const auto& added = g->parts.back();
      EXPECT_GE(added.d_px, o.expand_min_radius_px);
      EXPECT_LE(added.d_px, o.expand_radius_px);
      EXPECT_GE(added.phi_deg, 0);
      EXPECT_LT(added.phi_deg, 360);
      const Match m = evaluate_at(*g, p, sx, sy, o);
      EXPECT_NEAR(m.strength, 1.0, 1e-5) << "order " << order;
      EXPECT_NEAR(evaluate(*g, p, o).strength, 1.0, 1e-5);
      f = *g;
    }
    EXPECT_FALSE(expand(f, anchor, p, rng, o).has_value()) << "max_order reached";
  }
  Rng rng(1, 0, Purpose::kTest, 0);
  Feature f = sample_primitive(p, PrimitiveKind::kTexel, rng, o);
  EXPECT_FALSE(expand(f, Match{}, p, rng, o).has_value()) << "no match to expand from";
}

// A straight step edge with normal theta: every pixel on it has orientation theta. A compound of
// two edgels, the second placed d px along the edge with expected relative orientation psi, has
// strength min(1, cos psi) there (the paper's s = max(0, cos(theta_l - theta_p)) for edgels).
ImageF edge_image(double theta_deg) {
  ImageF img(101, 101, 1);
  const double t = deg_to_rad(theta_deg);
  for (int r = 0; r < 101; ++r)
    for (int c = 0; c < 101; ++c) {
      const double s = (c - 50) * std::cos(t) - (r - 50) * std::sin(t);
      img.at(c, r) = static_cast<float>(100 + 60 * std::tanh(s / 1.5));
    }
  return img;
}

Feature edgel_pair(double psi_deg, double psi2_deg = -1) {
  Feature f = Feature::primitive(PrimitiveKind::kEdgel, {5.f, 0.f});
  f.parts.push_back({Primitive{PrimitiveKind::kEdgel, {3.f, 0.f}}, 12.0, 90.0, psi_deg});
  if (psi2_deg >= 0)
    f.parts.push_back({Primitive{PrimitiveKind::kEdgel, {1.f, 0.f}}, 9.0, 270.0, psi2_deg});
  return f;
}

TEST(VisionFeatures, EdgelCompoundStrengthIsCosineOfOrientationDeviation) {
  VisionOptions o;
  for (double theta : {0.0, 37.0, 123.0, 260.0}) {
    const ImagePlanes p = compute_planes(edge_image(theta), o);
    for (double psi : {0.0, 20.0, 45.0, 80.0, 300.0}) {
      const Match m = evaluate_at(edgel_pair(psi), p, 50, 50, o);
      EXPECT_NEAR(m.strength, std::max(0.0, std::cos(deg_to_rad(psi))), 2e-3)
          << theta << " " << psi;
      EXPECT_LT(dist_deg(m.orientation_deg, theta), 1.0);
    }
    EXPECT_EQ(evaluate_at(edgel_pair(120), p, 50, 50, o).strength, 0.0)
        << "opposite sides clamp to 0";
    if (theta == 0.0) {
      // An axis-aligned edge stays straight through the mirrored border, so every salient pixel
      // sees the same thing: the best match has the edge's orientation and strength cos 30.
      const Match best = evaluate(edgel_pair(30), p, o);
      EXPECT_NEAR(best.strength, std::cos(deg_to_rad(30)), 2e-3);
      EXPECT_LT(dist_deg(best.orientation_deg, theta), 1.0);
    }
    // Product rule: cos(psi1) cos(psi2); min rule: the smaller.
    VisionOptions prod = o;
    prod.compound_rule = "product";
    EXPECT_NEAR(evaluate_at(edgel_pair(20, 40), p, 50, 50, prod).strength,
                std::cos(deg_to_rad(20)) * std::cos(deg_to_rad(40)), 3e-3);
    EXPECT_NEAR(evaluate_at(edgel_pair(20, 40), p, 50, 50, o).strength, std::cos(deg_to_rad(40)),
                2e-3);
  }
}

TEST(VisionFeatures, ConstituentsOffTheImageContributeZero) {
  VisionOptions o;
  const ImagePlanes p = compute_planes(edge_image(0), o);
  Feature f = edgel_pair(0);
  f.parts[1].d_px = 500;
  EXPECT_EQ(evaluate_at(f, p, 50, 50, o).strength, 0.0);
}

TEST(VisionFeatures, JsonRoundTripAndAtOutputIsAPrimitive) {
  VisionOptions o;
  const ImagePlanes p = compute_planes(testing::rendered_like(160, 120, 1), o);
  Rng rng(5, 0, Purpose::kTest, 0);
  int sx, sy;
  Feature f = sample_primitive(p, PrimitiveKind::kTexel, rng, o, &sx, &sy);
  const Match anchor = evaluate_at(f, p, sx, sy, o);
  Feature g = *expand(*expand(f, anchor, p, rng, o), anchor, p, rng, o);
  for (const Feature& x : {f, g}) {
    const std::string text = x.to_json().dump();
    const Feature y = Feature::from_json(nlohmann::json::parse(text));
    ASSERT_EQ(y.order(), x.order());
    for (int i = 0; i < x.order(); ++i) {
      EXPECT_EQ(y.parts[i].prim.kind, x.parts[i].prim.kind);
      EXPECT_EQ(y.parts[i].prim.pattern,
                x.parts[i].prim.pattern);  // float -> double -> float exact
      EXPECT_EQ(y.parts[i].d_px, x.parts[i].d_px);
      EXPECT_EQ(y.parts[i].phi_deg, x.parts[i].phi_deg);
      EXPECT_EQ(y.parts[i].psi_deg, x.parts[i].psi_deg);
    }
    EXPECT_EQ(y.to_json().dump(), text);
  }
  // What `features --at --json` prints is a primitive feature.
  double theta;
  const std::vector<float> v = response_at(p, sx, sy, PrimitiveKind::kTexel, &theta);
  nlohmann::json at = {{"kind", "texel"}, {"vector", v}, {"orientation_deg", theta}};
  const Feature h = Feature::from_json(at);
  EXPECT_EQ(h.order(), 1);
  EXPECT_EQ(h.parts[0].prim.pattern, v);
  EXPECT_NEAR(evaluate_at(h, p, sx, sy, o).strength, 1.0, 1e-5);
}

TEST(VisionFeatures, MalformedJsonIsBadInput) {
  const char* bad[] = {
      "[]",
      "{}",
      R"({"kind": "texel"})",
      R"({"kind": "corner", "vector": [1, 0]})",
      R"({"kind": "edgel", "vector": [1, 0, 0]})",
      R"({"kind": "edgel", "vector": [1, "a"]})",
      R"({"kind": 3, "vector": [1, 0]})",
      R"({"parts": []})",
      R"({"parts": [{"kind": "edgel", "vector": [1, 0]}, {"kind": "edgel", "vector": [1, 0]}]})",
      R"({"parts": [{"kind": "edgel", "vector": [1, 0]}, {"kind": "edgel", "vector": [1, 0], "d_px": -1, "phi_deg": 0, "psi_deg": 0}]})",
      R"({"order": 3, "parts": [{"kind": "edgel", "vector": [1, 0]}, {"kind": "edgel", "vector": [1, 0], "d_px": 2, "phi_deg": 0, "psi_deg": 0}]})",
  };
  for (const char* text : bad) {
    EXPECT_THROW(Feature::from_json(nlohmann::json::parse(text)), BadInput) << text;
  }
  // A zero vector is well-formed: it matches nowhere.
  VisionOptions o;
  const ImagePlanes p = compute_planes(testing::rendered_like(80, 60, 1), o);
  const Feature zero = Feature::from_json(nlohmann::json::parse(
      R"({"kind": "texel", "vector": [0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0]})"));
  EXPECT_EQ(evaluate(zero, p, o).strength, 0.0);
}

std::vector<Feature> model(const ImagePlanes& p, const VisionOptions& o, int n) {
  std::vector<Feature> fs;
  for (int i = 0; i < n; ++i) {
    Rng rng(21, static_cast<uint64_t>(i), Purpose::kFeaturePrimitive, 0);
    int sx, sy;
    Feature f = sample_primitive(p, i % 3 ? PrimitiveKind::kTexel : PrimitiveKind::kEdgel, rng, o,
                                 &sx, &sy);
    const Match anchor = evaluate_at(f, p, sx, sy, o);
    for (int k = 0; k < i % 4; ++k) {
      if (auto g = expand(f, anchor, p, rng, o)) f = *g;
    }
    fs.push_back(f);
  }
  return fs;
}

bool same(const Match& a, const Match& b) {
  return std::memcmp(&a.strength, &b.strength, sizeof(double)) == 0 && a.x == b.x && a.y == b.y &&
         a.orientation_deg == b.orientation_deg && a.found == b.found;
}

TEST(VisionFeatures, EvaluateAllIsIndependentOfThreadCountAndEqualsEvaluate) {
  VisionOptions o;
  // Features learnt on one image, evaluated on another (the usual case: partial matches).
  const ImagePlanes src = compute_planes(testing::rendered_like(160, 120, 1), o);
  const ImagePlanes img = compute_planes(testing::photo_like(160, 120, 6), o);
  const std::vector<Feature> fs = model(src, o, 70);
  std::vector<Match> one, many;
  {
    tbb::task_arena arena(1);
    arena.execute([&] { one = evaluate_all(fs, img, o); });
  }
  {
    tbb::task_arena arena(4);
    arena.execute([&] { many = evaluate_all(fs, img, o); });
  }
  ASSERT_EQ(one.size(), fs.size());
  for (size_t i = 0; i < fs.size(); ++i) {
    EXPECT_TRUE(same(one[i], many[i])) << i;
    EXPECT_TRUE(same(one[i], evaluate(fs[i], img, o))) << i;
    // The maximum really is the maximum over the salient pixels (brute force), first in row-major
    // order among equals.
    if (i % 7 == 0) {
      double best = -1;
      int best_i = -1;
      for (int idx : img.salient()) {
        const double s = evaluate_at(fs[i], img, idx % img.width(), idx / img.width(), o).strength;
        if (s > best) best = s, best_i = idx;
      }
      EXPECT_NEAR(one[i].strength, best, 1e-6) << i;
      if (std::fabs(one[i].strength - best) < 1e-7) {
        EXPECT_EQ(one[i].y * img.width() + one[i].x, best_i) << i;
      }
    }
  }
}

// A scene with several objects evaluates each grasp's features within its region's window: the
// match is then the maximum over the salient pixels inside the window (brute force), located
// inside it; an empty window finds nothing.
TEST(VisionFeatures, RestrictedEvaluationIsTheMaximumInsideTheWindow) {
  VisionOptions o;
  const ImagePlanes src = compute_planes(testing::rendered_like(160, 120, 1), o);
  ImagePlanes img = compute_planes(testing::photo_like(160, 120, 6), o);
  const std::vector<Feature> fs = model(src, o, 21);
  const double cx = 40.0, cy = 70.0, radius = 25.0;
  restrict_evaluation(&img, cx, cy, radius);
  ASSERT_GT(img.eval_count(), 0);
  for (const int idx : img.eval_pixels()) {
    EXPECT_LE(std::hypot(idx % img.width() - cx, idx / img.width() - cy), radius);
  }
  const std::vector<Match> got = evaluate_all(fs, img, o);
  for (size_t i = 0; i < fs.size(); ++i) {
    double best = -1;
    int best_i = -1;
    for (const int idx : img.salient()) {
      const int x = idx % img.width(), y = idx / img.width();
      if (std::hypot(x - cx, y - cy) > radius) continue;
      const double s = evaluate_at(fs[i], img, x, y, o).strength;
      if (s > best) best = s, best_i = idx;
    }
    ASSERT_TRUE(got[i].found) << i;
    EXPECT_NEAR(got[i].strength, best, 1e-6) << i;
    EXPECT_LE(std::hypot(got[i].x - cx, got[i].y - cy), radius) << i;
    if (std::fabs(got[i].strength - best) < 1e-7) {
      EXPECT_EQ(got[i].y * img.width() + got[i].x, best_i) << i;
    }
  }
  restrict_evaluation(&img, -500.0, -500.0, 3.0);
  EXPECT_EQ(img.eval_count(), 0);
  EXPECT_FALSE(evaluate(fs[0], img, o).found);
}

TEST(VisionFeatures, AllPixelsModeScansEveryPixel) {
  VisionOptions o;
  o.salient_only = false;
  const ImagePlanes p = compute_planes(testing::rendered_like(80, 60, 1), o);
  EXPECT_EQ(p.eval_count(), 80 * 60);
  Rng rng(2, 0, Purpose::kTest, 0);
  const Feature f = sample_primitive(p, PrimitiveKind::kTexel, rng, o);
  EXPECT_NEAR(evaluate(f, p, o).strength, 1.0, 1e-5);
}

}  // namespace
}  // namespace graspcue::vision
