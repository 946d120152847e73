#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "app/default_experiment.h"
#include "app/lib/config.h"
#include "app/lib/scene_plan.h"
#include "core/errors.h"

namespace graspcue::app {
namespace {

ConfigSource text(const std::string& toml, std::vector<std::string> sets = {}) {
  ConfigSource s;
  s.text = toml;
  s.origin = "test.toml";
  s.sets = std::move(sets);
  return s;
}

std::string error_of(const ConfigSource& s) {
  try {
    resolve_config(s);
  } catch (const BadInput& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsMatchTheContract) {
  ExperimentConfig c = resolve_config(text(""));
  EXPECT_EQ(c.name, "default");
  EXPECT_EQ(c.seed, 1);
  EXPECT_EQ(c.kind, ExperimentKind::kCrossval);
  EXPECT_EQ(c.scene.objects, (std::vector<std::string>{"box", "triangle", "cylinder"}));
  EXPECT_EQ(c.scene.trials_per_object, 40);
  EXPECT_DOUBLE_EQ(c.scene.pose_jitter_m, 0.02);
  EXPECT_TRUE(c.fingers.choose());
  EXPECT_EQ(c.crossval.folds, 2);
  EXPECT_EQ(
      c.compare.controllers,
      (std::vector<Controller>{Controller::kNative2, Controller::kNative3, Controller::kVision}));
  EXPECT_DOUBLE_EQ(c.training.training_signal_noise_deg, 0.0);
  EXPECT_DOUBLE_EQ(c.training.outlier_fraction, 0.0);
  EXPECT_DOUBLE_EQ(c.training.sample_window_px, 35.0);
}

TEST(Config, FileThenSetOverrides) {
  ExperimentConfig c =
      resolve_config(text("seed = 5\n[scene]\ntrials_per_object = 3\n",
                          {"seed=9", "scene.objects=[\"box\"]", "grasp.fingers=3"}));
  EXPECT_EQ(c.seed, 9);
  EXPECT_EQ(c.scene.trials_per_object, 3);
  EXPECT_EQ(c.scene.objects, std::vector<std::string>{"box"});
  EXPECT_EQ(c.fingers.value, 3);
  // A float key accepts an integer literal.
  EXPECT_DOUBLE_EQ(resolve_config(text("[scene]\npose_jitter_m = 0\n")).scene.pose_jitter_m, 0.0);
}

TEST(Config, UnknownKeysAreNamedWithASuggestion) {
  std::string e = error_of(text("[scene]\nobjcts = [\"box\"]\n"));
  EXPECT_NE(e.find("test.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("'scene.objcts'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'scene.objects'"), std::string::npos) << e;
  e = error_of(text("", {"no.such.key=1"}));
  EXPECT_NE(e.find("no.such.key"), std::string::npos) << e;
  EXPECT_EQ(e.find("did you mean"), std::string::npos) << "nothing close: no suggestion: " << e;
  e = error_of(text("", {"sed=3"}));
  EXPECT_NE(e.find("did you mean 'seed'"), std::string::npos) << e;
  e = error_of(text("[nosection]\nx = 1\n"));
  EXPECT_NE(e.find("unknown key 'nosection'"), std::string::npos) << e;
}

TEST(Config, WrongTypesAreNamed) {
  std::string e = error_of(text("[scene]\ntrials_per_object = \"many\"\n"));
  EXPECT_NE(e.find("'scene.trials_per_object' must be an integer, got a string"), std::string::npos)
      << e;
  e = error_of(text("[scene]\ntrials_per_object = 2.5\n"));
  EXPECT_NE(e.find("must be an integer"), std::string::npos) << e;
  e = error_of(text("seed = true\n"));
  EXPECT_NE(e.find("'seed' must be an integer"), std::string::npos) << e;
  e = error_of(text("[scene]\nobjects = [\"box\", 3]\n"));
  EXPECT_NE(e.find("'scene.objects' must contain only strings"), std::string::npos) << e;
  e = error_of(text("scene = 3\n"));
  EXPECT_NE(e.find("'scene' is a section"), std::string::npos) << e;
  e = error_of(text("[scene]\npose_jitter_m = nan\n"));
  EXPECT_NE(e.find("must be finite"), std::string::npos) << e;
}

TEST(Config, OutOfRangeAndBadChoicesAreNamed) {
  std::string e = error_of(text("", {"scene.trials_per_object=0"}));
  EXPECT_NE(e.find("--set: key 'scene.trials_per_object' = 0 is out of range [1, 100000]"),
            std::string::npos)
      << e;
  e = error_of(text("kind = \"offline\"\n"));
  EXPECT_NE(e.find("'kind' = \"offline\" is not one of: online, crossval, native"),
            std::string::npos)
      << e;
  e = error_of(text("", {"grasp.fingers=4"}));
  EXPECT_NE(e.find("'grasp.fingers' = 4 must be 2, 3 or \"choose\""), std::string::npos) << e;
  e = error_of(text("", {"compare.controllers=[\"native4\"]"}));
  EXPECT_NE(e.find("native4"), std::string::npos) << e;
  e = error_of(text("", {"scene.objects=[]"}));
  EXPECT_NE(e.find("needs at least 1"), std::string::npos) << e;
}

TEST(Config, MalformedTomlNamesFileLineAndColumn) {
  std::string e = error_of(text("seed = 1\n[scene\nx=1\n"));
  EXPECT_EQ(e.rfind("test.toml:2:", 0), 0u) << e;
  EXPECT_NE(e.find("malformed TOML"), std::string::npos) << e;
  e = error_of(text("seed = 1\nseed = 2\n"));
  EXPECT_EQ(e.rfind("test.toml:2:", 0), 0u) << "duplicate key: " << e;
}

TEST(Config, MalformedSetIsNamed) {
  EXPECT_NE(error_of(text("", {"seed"})).find("expected KEY=VALUE"), std::string::npos);
  EXPECT_NE(error_of(text("", {"name=unquoted text"})).find("--set name"), std::string::npos);
  EXPECT_NE(error_of(text("", {"seed="})).find("empty value"), std::string::npos);
}

TEST(Config, PrintedTomlResolvesToTheSameConfiguration) {
  ExperimentConfig a =
      resolve_config(text("", {"seed=42", "scene.pose_jitter_m=0.0123456789", "name=\"q\\\"uote\"",
                               "grasp.fingers=2", "learning.outlier_fraction=0.2"}));
  const std::string printed = config_to_toml(a);
  ExperimentConfig b = resolve_config(text(printed));
  EXPECT_EQ(config_to_toml(b), printed);
  EXPECT_EQ(b.seed, 42);
  EXPECT_EQ(b.name, "q\"uote");
  EXPECT_DOUBLE_EQ(b.scene.pose_jitter_m, 0.0123456789);
  EXPECT_EQ(b.fingers.value, 2);
}

TEST(Config, BuiltInDefaultExperimentResolves) {
  ExperimentConfig c = resolve_config(text(kDefaultExperimentToml));
  EXPECT_EQ(c.kind, ExperimentKind::kCrossval);
  EXPECT_EQ(c.scene.objects.size(), 3u);
}

TEST(Config, CrossFieldRulesAreNamed) {
  struct Case {
    std::vector<std::string> sets;
    std::string error;
  };
  const Case cases[] = {
      {{"grasp.min_step_m=0.02"},
       "test.toml with --set: grasp.min_step_m: 0.02 is above grasp.max_step_m = 0.01"},
      {{"grasp.approach_speed_mps=0.3"},
       "test.toml with --set: grasp.approach_speed_mps: 0.3 is above grasp.close_speed_mps = "
       "0.15"},
      {{"vision.expand_min_radius_px=31"},
       "test.toml with --set: vision.expand_min_radius_px: 31 is above vision.expand_radius_px = "
       "30"},
      {{"vision.sigma_fine_px=4.5"},
       "test.toml with --set: vision.sigma_fine_px: 4.5 is above vision.sigma_coarse_px = 4"},
      {{"learning.kappa_min=501"},
       "test.toml with --set: learning.kappa_min: 501 is above learning.kappa_max = 500"},
      {{"render.width=4096", "render.height=4096", "render.spp=200"},
       "test.toml with --set: render.spp: render.width x render.height x render.spp = "
       "3355443200 is above 2e9 samples (hours of work)"},
      {{"compare.controllers=[\"vision\", \"native2\", \"vision\"]"},
       "test.toml with --set: compare.controllers: \"vision\" is listed twice"},
      {{"kind=\"native\"", "compare.controllers=[\"vision\"]"},
       "test.toml with --set: compare.controllers: kind = \"native\" needs native2 or native3 "
       "in the list"},
  };
  for (const Case& c : cases) EXPECT_EQ(error_of(text("", c.sets)), c.error);
  // The rules apply to the file as well, and a pair that is in order passes.
  EXPECT_EQ(error_of(text("[grasp]\nmin_step_m = 0.02\n")),
            "test.toml: grasp.min_step_m: 0.02 is above grasp.max_step_m = 0.01");
  EXPECT_EQ(error_of(text("", {"grasp.min_step_m=0.02", "grasp.max_step_m=0.02"})), "");
  EXPECT_EQ(error_of(text("", {"kind=\"native\"", "compare.controllers=[\"native3\"]"})), "");
}

TEST(Config, GeneratedRangeCheckNamesTheKey) {
  // The same ranges that the TOML reader enforces, checked on the struct itself (a library caller
  // that never went through TOML).
  struct Case {
    std::function<void(ExperimentConfig&)> edit;
    std::string error;
  };
  const Case cases[] = {
      {[](ExperimentConfig& c) { c.seed = -1; }, "seed: -1 is below 0"},
      {[](ExperimentConfig& c) { c.kind = static_cast<ExperimentKind>(5); },
       "kind: value 5 is not one of: online, crossval, native"},
      {[](ExperimentConfig& c) { c.scene.trials_per_object = 0; },
       "scene.trials_per_object: 0 is below 1"},
      {[](ExperimentConfig& c) { c.scene.pose_jitter_m = 0.1; },
       "scene.pose_jitter_m: 0.1 is above 0.08"},
      {[](ExperimentConfig& c) { c.scene.objects_per_scene = 0; },
       "scene.objects_per_scene: 0 is below 1"},
      {[](ExperimentConfig& c) { c.scene.objects_per_scene = 9; },
       "scene.objects_per_scene: 9 is above 8"},
      {[](ExperimentConfig& c) { c.render.spp = 0; }, "render.spp: 0 is below 1"},
      {[](ExperimentConfig& c) { c.render.noise = 65; }, "render.noise: 65 is above 64"},
      {[](ExperimentConfig& c) { c.fingers.value = 4; },
       "grasp.fingers: 4 must be 2, 3 or \"choose\""},
      {[](ExperimentConfig& c) { c.grasp.max_probes = 1001; },
       "grasp.max_probes: 1001 is above 1000"},
      {[](ExperimentConfig& c) { c.servo.relative = 0; }, "servo.relative: 0 is below 0.01"},
      {[](ExperimentConfig& c) { c.vision.match_radius_px = 5; },
       "vision.match_radius_px: 5 is above 4"},
      {[](ExperimentConfig& c) { c.learning.kmax = 21; }, "learning.kmax: 21 is above 20"},
      {[](ExperimentConfig& c) { c.training.sample_window_px = -1; },
       "learning.sample_window_px: -1 is below 0"},
      {[](ExperimentConfig& c) { c.crossval.folds = 1; }, "crossval.folds: 1 is below 2"},
      {[](ExperimentConfig& c) { c.crossval.train_passes = 0; },
       "crossval.train_passes: 0 is below 1"},
      {[](ExperimentConfig& c) { c.crossval.test_outliers = 1.5; },
       "crossval.test_outliers: 1.5 is above 1"},
      {[](ExperimentConfig& c) {
         c.kind = ExperimentKind::kOnline;
         c.crossval.train_passes = 2;
       },
       "crossval.train_passes: needs kind = \"crossval\""},
      {[](ExperimentConfig& c) {
         c.kind = ExperimentKind::kNative;
         c.crossval.test_outliers = 0.1;
       },
       "crossval.test_outliers: needs kind = \"crossval\""},
      {[](ExperimentConfig& c) {
         c.kind = ExperimentKind::kOnline;
         c.crossval.train_scenes = 5;
       },
       "crossval.train_scenes: needs kind = \"crossval\""},
      {[](ExperimentConfig& c) { c.compare.controllers.clear(); },
       "compare.controllers: needs at least 1 element(s), got 0"},
  };
  std::string error;
  EXPECT_TRUE(ExperimentConfig{}.IsValid(&error)) << error;
  for (const Case& k : cases) {
    ExperimentConfig c;
    k.edit(c);
    error.clear();
    EXPECT_FALSE(c.IsValid(&error)) << k.error;
    EXPECT_EQ(error, k.error);
  }
}

TEST(Config, SampleWindowIsASettableKey) {
  EXPECT_DOUBLE_EQ(
      resolve_config(text("", {"learning.sample_window_px=25"})).training.sample_window_px, 25.0);
  EXPECT_DOUBLE_EQ(
      resolve_config(text("[learning]\nsample_window_px = 0\n")).training.sample_window_px, 0.0);
  EXPECT_EQ(error_of(text("", {"learning.sample_window_px=-3"})),
            "--set: key 'learning.sample_window_px' = -3.0 is out of range [0.0, 1e+04]");
  EXPECT_NE(config_reference_markdown().find("| `learning.sample_window_px` | float | `35.0` | "),
            std::string::npos);
}

TEST(Config, EnumKeysKeepTheirNames) {
  EXPECT_EQ(resolve_config(text("kind = \"online\"\n")).kind, ExperimentKind::kOnline);
  EXPECT_EQ(resolve_config(text("", {"kind=\"native\""})).kind, ExperimentKind::kNative);
  const ExperimentConfig c =
      resolve_config(text("", {"compare.controllers=[\"vision\", \"native3\"]"}));
  EXPECT_EQ(c.compare.controllers,
            (std::vector<Controller>{Controller::kVision, Controller::kNative3}));
  const std::string printed = config_to_toml(c);
  EXPECT_NE(printed.find("\nkind = \"crossval\"\n"), std::string::npos) << printed;
  EXPECT_NE(printed.find("\ncontrollers = [\"vision\", \"native3\"]\n"), std::string::npos)
      << printed;
  // Unknown values name the allowed ones; wrong types are named too.
  EXPECT_EQ(
      error_of(text("", {"compare.controllers=[\"native4\"]"})),
      "--set: key 'compare.controllers' = \"native4\" is not one of: native2, native3, vision");
  EXPECT_EQ(error_of(text("", {"kind=\"batch\""})),
            "--set: key 'kind' = \"batch\" is not one of: online, crossval, native");
  EXPECT_EQ(error_of(text("kind = 3\n")), "test.toml: key 'kind' must be a string, got an integer");
  EXPECT_EQ(error_of(text("", {"compare.controllers=\"vision\""})),
            "--set: key 'compare.controllers' must be an array of strings, got a string");
  EXPECT_EQ(error_of(text("", {"compare.controllers=[]"})),
            "--set: key 'compare.controllers' needs at least 1 element(s)");
}

// `config show` of the built-in default experiment, against an expected text written from the
// branch point's output (before kinds and controllers became enums) plus the keys added since,
// learning.sample_window_px, grasp.open_radius_m, grasp.tip_height_m, crossval.train_scenes,
// crossval.train_passes, crossval.test_outliers, the [dataset] section and
// scene.objects_per_scene, grasp.wrist_moves, grasp.wrist_depth_m, grasp.lift_tests,
// grasp.lift_test_m, grasp.lift_tolerance_m, learning.recommend and
// learning.configuration_combine, learning.configuration_anchor (written by hand with their
// documented defaults). The test data is not
// produced by the code under test.
TEST(Config, ShowOfTheDefaultExperimentIsUnchanged) {
  std::ifstream in(std::string(GRASPCUE_SOURCE_DIR) + "/tests/app/data/default_config_show.toml");
  ASSERT_TRUE(in) << "missing tests/app/data/default_config_show.toml";
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(config_to_toml(resolve_config(text(kDefaultExperimentToml))), ss.str());
}

// Extruded polygons in scene.objects (docs/objects.md, "Extruded polygons from the
// configuration"): inline tables mixed with names, named "polygon<i>" by their place unless they
// carry a name, written back as tables, and every problem one line naming the key.
const char* kPolygonToml =
    "[scene]\n"
    "objects = [\"box\", { polygon = [[0, 0], [0.06, 0], [0, 0.06]], height = 0.03, density = 800 "
    "},\n"
    "           { polygon = [[0, 0], [0.05, 0], [0.05, 0.04], [0, 0.04]], name = \"slab\" }]\n";

TEST(ConfigPolygons, TablesMixWithNamesAndRoundTrip) {
  const ExperimentConfig c = resolve_config(text(kPolygonToml));
  EXPECT_EQ(c.scene.objects, (std::vector<std::string>{"box", "polygon1", "slab"}));
  ASSERT_EQ(c.scene.polygons.size(), 2u);
  EXPECT_EQ(c.scene.polygons[0].name, "polygon1");
  EXPECT_EQ(c.scene.polygons[0].vertices.size(), 3u);
  EXPECT_EQ(c.scene.polygons[0].height_m, 0.03);
  EXPECT_EQ(c.scene.polygons[0].density_kg_m3, 800);
  // Defaults: 4 cm tall, 600 kg/m^3.
  EXPECT_EQ(c.scene.polygons[1].height_m, 0.04);
  EXPECT_EQ(c.scene.polygons[1].density_kg_m3, 600);
  const std::string printed = config_to_toml(c);
  EXPECT_NE(printed.find("objects = [\"box\", { name = \"polygon1\", polygon = [[0.0, 0.0], "
                         "[0.06, 0.0], [0.0, 0.06]], height = 0.03, density = 800.0 }, { name = "
                         "\"slab\""),
            std::string::npos)
      << printed;
  const ExperimentConfig b = resolve_config(text(printed));
  EXPECT_EQ(config_to_toml(b), printed);
  EXPECT_EQ(b.scene.objects, c.scene.objects);
  // A run resolves each by its name: re-centred on its centroid, 600 kg/m^3 of 5 x 4 x 4 cm.
  const ObjectPtr slab = resolve_scene_object(c, "slab");
  EXPECT_EQ(slab->kind, ShapeKind::kPrism);
  EXPECT_EQ(slab->name, "slab");
  EXPECT_NEAR(slab->mass_kg, 600 * 0.05 * 0.04 * 0.04, 1e-12);
  EXPECT_NEAR(slab->footprint[0].x(), -0.025, 1e-15);
  EXPECT_EQ(resolve_scene_object(c, "box")->kind, ShapeKind::kBox);
  // --set takes the same tables.
  const ExperimentConfig d = resolve_config(
      text("", {"scene.objects=[{ polygon = [[0, 0], [0.06, 0], [0, 0.06]] }, \"cube\"]"}));
  EXPECT_EQ(d.scene.objects, (std::vector<std::string>{"polygon0", "cube"}));
}

TEST(ConfigPolygons, EachProblemIsOneLineNamingTheKey) {
  const auto error = [](const std::string& entry) {
    return error_of(text("", {"scene.objects=[\"box\", " + entry + "]"}));
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{ polygon = [[0, 0], [0.05, 0.05], [0.05, 0], [0, 0.05]] }",
       "key 'scene.objects[1].polygon' is not simple"},
      {"{ polygon = [[0, 0], [0, 0.06], [0.06, 0]] }",
       "key 'scene.objects[1].polygon' is clockwise"},
      {"{ polygon = [[0, 0], [0.3, 0], [0.3, 0.05], [0, 0.05]] }",
       "key 'scene.objects[1].polygon' reaches 0.1521 m from its centroid"},
      {"{ polygon = [[0, 0], [0.05, 0]] }",
       "key 'scene.objects[1].polygon' needs at least 3 vertices, got 2"},
      {"{ polygon = [[0, 0], [0.05, 0], [nan, 0.05]] }",
       "key 'scene.objects[1].polygon' has a non-finite vertex 2"},
      {"{ polygon = [[0, 0], [0.05, 0], [inf, 0.05]] }",
       "key 'scene.objects[1].polygon' has a non-finite vertex 2"},
      {"{ polygon = [[0, 0], [0.06, 0], [0, 0.06]], height = 0 }",
       "key 'scene.objects[1].height' = 0 is out of range [0.005, 0.2] (m)"},
      {"{ polygon = [[0, 0], [0.06, 0], [0, 0.06]], density = 1e6 }",
       "key 'scene.objects[1].density' = 1000000 is out of range [10, 25000] (kg/m^3)"},
      {"{ polygon = [[0, 0], [0.06, 0], [0, 0.06]], name = \"cube\" }",
       "key 'scene.objects[1].name' = \"cube\" is a built-in object's name"},
      {"{ polygon = [[0, 0], [0.06, 0], [0, 0.06]], name = \"box\" }",
       "is a built-in object's name"},
      {"{ polygon = [[0, 0], [0.06, 0], [0, 0.06]], name = \"a/b\" }",
       "key 'scene.objects[1].name' = \"a/b\" must be"},
      {"{ polygon = [[0, 0], [0.06, 0], [0, 0.06]], heigth = 0.04 }",
       "unknown key 'scene.objects[1].heigth'"},
      {"{ polygon = [[0, 0], [0.06], [0, 0.06]] }",
       "key 'scene.objects[1].polygon[1]' must be a pair [x, y] of numbers"},
      {"{ polygon = \"square\" }",
       "key 'scene.objects[1].polygon' must be an array of [x, y] pairs"},
      {"{ height = 0.04 }", "key 'scene.objects[1]' is a table without 'polygon'"},
      {"{ polygon = [[0, 0], [0.06, 0], [0, 0.06]], name = \"box2\" }, \"box2\"",
       "names \"box2\" twice"},
  };
  for (const auto& [entry, expected] : cases) {
    const std::string e = error(entry);
    EXPECT_EQ(e.rfind("--set: ", 0) == 0 || e.rfind("--set ", 0) == 0, true) << e;
    EXPECT_NE(e.find(expected), std::string::npos) << entry << "\n" << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

TEST(ConfigPolygons, ProgrammaticConfigurationsAreCheckedToo) {
  ExperimentConfig c;
  PolygonSpec p;
  p.name = "wedge";
  p.vertices = {{0, 0}, {0, 0.06}, {0.06, 0}};  // clockwise
  c.scene.polygons = {p};
  c.scene.objects = {"wedge"};
  std::string why;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("scene.objects: wedge: polygon: is clockwise"), std::string::npos) << why;
  c.scene.polygons[0].vertices = {{0, 0}, {0.06, 0}, {0, 0.06}};
  EXPECT_TRUE(c.IsValid(&why)) << why;
  c.scene.objects = {"box"};
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("the polygon \"wedge\" must be listed exactly once"), std::string::npos)
      << why;
}

TEST(Config, EditDistance) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("same", "same"), 0u);
}

}  // namespace
}  // namespace graspcue::app

namespace graspcue::app {
namespace {
TEST(Config, DocumentationTableIsCurrent) {
  std::ifstream in(std::string(GRASPCUE_SOURCE_DIR) + "/docs/configuration.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const std::string b = "<!-- keys:begin -->\n", e = "<!-- keys:end -->";
  const auto i = text.find(b), j = text.find(e);
  ASSERT_NE(i, std::string::npos);
  ASSERT_NE(j, std::string::npos);
  EXPECT_EQ(text.substr(i + b.size(), j - i - b.size()), config_reference_markdown())
      << "docs/configuration.md is out of date: run scripts/gen-config-doc.sh";
}
}  // namespace
}  // namespace graspcue::app
