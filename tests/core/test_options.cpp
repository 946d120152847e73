// The range check generated from visit() (core/options.h) on a small options struct.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/options.h"

namespace graspcue {
namespace {

enum class Colour { kRed, kGreen };

const EnumNames<Colour>& colour_names() {
  static const EnumNames<Colour> names = {{Colour::kRed, "red"}, {Colour::kGreen, "green"}};
  return names;
}

struct ToyOptions {
  double ratio = 0.5;
  int count = 3;
  int64_t big = 10;
  bool flag = true;
  std::string mode = "a";
  std::vector<std::string> tags = {"x"};
  Colour colour = Colour::kRed;
  std::vector<Colour> palette = {Colour::kGreen};
  template <class V>
  void visit(V& v) {
    v.field("ratio", ratio, "a share", 0.0, 1.0);
    v.field("count", count, "a count", 1, 5);
    v.field("big", big, "a large count", 0, 9007199254740991);
    v.field("flag", flag, "a switch");
    v.field("mode", mode, "a choice", std::vector<std::string>{"a", "b"});
    v.field("tags", tags, "some names", std::vector<std::string>{"x", "y"}, 1);
    v.field("colour", colour, "an enum", colour_names());
    v.field("palette", palette, "enums", colour_names(), 1);
  }
};

std::string error_of(const ToyOptions& o, const std::string& prefix = "toy.") {
  std::string error = "untouched";
  if (check_ranges(o, prefix, &error)) return "";
  return error;
}

TEST(Options, DefaultsPass) { EXPECT_EQ(error_of(ToyOptions{}), ""); }

TEST(Options, NumbersBelowAndAboveTheirRangeAreNamed) {
  ToyOptions o;
  o.count = 0;
  EXPECT_EQ(error_of(o), "toy.count: 0 is below 1");
  o.count = 6;
  EXPECT_EQ(error_of(o), "toy.count: 6 is above 5");
  o = {};
  o.ratio = 1.25;
  EXPECT_EQ(error_of(o), "toy.ratio: 1.25 is above 1");
  o.ratio = -0.001;
  EXPECT_EQ(error_of(o), "toy.ratio: -0.001 is below 0");
  o.ratio = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error_of(o), "toy.ratio: nan is not a finite number");
  o = {};
  o.big = -1;
  EXPECT_EQ(error_of(o), "toy.big: -1 is below 0");
  o.big = 9007199254740992;
  EXPECT_EQ(error_of(o), "toy.big: 9007199254740992 is above 9007199254740991");
  // The bounds themselves are valid (ranges are inclusive).
  o = {};
  o.count = 5;
  o.ratio = 0.0;
  EXPECT_EQ(error_of(o), "");
}

TEST(Options, ChoicesListsAndEnumsAreNamed) {
  ToyOptions o;
  o.mode = "c";
  EXPECT_EQ(error_of(o), "toy.mode: \"c\" is not one of: a, b");
  o = {};
  o.tags = {"x", "z"};
  EXPECT_EQ(error_of(o), "toy.tags: \"z\" is not one of: x, y");
  o.tags = {};
  EXPECT_EQ(error_of(o), "toy.tags: needs at least 1 element(s), got 0");
  o = {};
  o.colour = static_cast<Colour>(7);
  EXPECT_EQ(error_of(o), "toy.colour: value 7 is not one of: red, green");
  o = {};
  o.palette = {};
  EXPECT_EQ(error_of(o), "toy.palette: needs at least 1 element(s), got 0");
}

TEST(Options, FirstViolationWinsAndPrefixIsUsedAsGiven) {
  ToyOptions o;
  o.count = 0;
  o.mode = "c";
  EXPECT_EQ(error_of(o, "--"), "--count: 0 is below 1");
  EXPECT_EQ(error_of(o, ""), "count: 0 is below 1");
}

TEST(Options, CrossFieldOrder) {
  std::string error;
  EXPECT_TRUE(check_not_above("s.", "lo", 1.0, "hi", 1.0, &error));
  EXPECT_FALSE(check_not_above("s.", "lo", 2.5, "hi", 1.0, &error));
  EXPECT_EQ(error, "s.lo: 2.5 is above s.hi = 1");
  // Whole numbers print in full, others as the shortest text that reads back.
  EXPECT_FALSE(check_not_above("s.", "lo", 3.0e9, "hi", 500.0, &error));
  EXPECT_EQ(error, "s.lo: 3000000000 is above s.hi = 500");
  EXPECT_FALSE(check_not_above("s.", "lo", 1e-4, "hi", 1e-5, &error));
  EXPECT_EQ(error, "s.lo: 0.0001 is above s.hi = 1e-05");
  EXPECT_FALSE(check_not_above("s.", "kmin", 4, "kmax", 3, &error));
  EXPECT_EQ(error, "s.kmin: 4 is above s.kmax = 3");
}

TEST(Options, EnumNamesRoundTrip) {
  Colour c = Colour::kRed;
  EXPECT_TRUE(enum_parse(colour_names(), "green", &c));
  EXPECT_EQ(c, Colour::kGreen);
  EXPECT_FALSE(enum_parse(colour_names(), "blue", &c));
  EXPECT_EQ(c, Colour::kGreen);
  EXPECT_STREQ(enum_name(colour_names(), Colour::kRed), "red");
  EXPECT_EQ(enum_name(colour_names(), static_cast<Colour>(9)), nullptr);
  EXPECT_EQ(enum_choices(colour_names()), (std::vector<std::string>{"red", "green"}));
}

}  // namespace
}  // namespace graspcue
