#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "app/default_experiment.h"
#include "app/lib/config.h"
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
  EXPECT_EQ(c.kind, "crossval");
  EXPECT_EQ(c.scene.objects, (std::vector<std::string>{"box", "triangle", "cylinder"}));
  EXPECT_EQ(c.scene.trials_per_object, 40);
  EXPECT_DOUBLE_EQ(c.scene.pose_jitter_m, 0.02);
  EXPECT_TRUE(c.fingers.choose());
  EXPECT_EQ(c.crossval.folds, 2);
  EXPECT_EQ(c.compare.controllers, (std::vector<std::string>{"native2", "native3", "vision"}));
  EXPECT_DOUBLE_EQ(c.training.training_signal_noise_deg, 0.0);
  EXPECT_DOUBLE_EQ(c.training.outlier_fraction, 0.0);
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
  EXPECT_EQ(c.kind, "crossval");
  EXPECT_EQ(c.scene.objects.size(), 3u);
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
