#include "services/preference/preference.h"

#include "gtest/gtest.h"

namespace helm {
namespace {

struct Case {
  const char* text;
  const char* summary;  // StructuredPreference::Summary()
  const char* unused;   // the unused words, joined by ","
};

std::string Unused(const StructuredPreference& p) {
  std::string out;
  for (const std::string& w : p.unused) out += (out.empty() ? "" : ",") + w;
  return out;
}

class CompilerTable : public ::testing::TestWithParam<Case> {};

TEST_P(CompilerTable, Understands) {
  const Case& c = GetParam();
  absl::StatusOr<StructuredPreference> p = CompilePreference(c.text);
  ASSERT_TRUE(p.ok()) << c.text << ": " << p.status();
  EXPECT_EQ(p->Summary(), c.summary) << c.text;
  EXPECT_EQ(Unused(*p), c.unused) << c.text;
  EXPECT_EQ(p->text, c.text);
}

constexpr char kBL[] = "stages: [bottom-left corner]";
constexpr char kBR[] = "stages: [bottom-right corner]";
constexpr char kTL[] = "stages: [top-left corner]";
constexpr char kTR[] = "stages: [top-right corner]";

INSTANTIATE_TEST_SUITE_P(
    Phrasings, CompilerTable,
    ::testing::Values(
        // The paper's two preferences.
        Case{"The robot should focus on exploring the unexplored regions, particularly those in "
             "the bottom-left corner of the map.",
             "stages: [bottom-left corner]; prioritize_unknown", ""},
        Case{"The robot should prioritize investigating the unknown areas, especially those in "
             "the bottom-right corner of the map.",
             "stages: [bottom-right corner]; prioritize_unknown", ""},
        // Corners, in their common variants.
        Case{"explore the bottom-left corner first", kBL, ""}, Case{"bottom left", kBL, ""},
        Case{"lower left", kBL, ""}, Case{"lower-left", kBL, ""}, Case{"south-west", kBL, ""},
        Case{"the southwest corner", kBL, ""}, Case{"left bottom corner", kBL, ""},
        Case{"Bottom-Right", kBR, ""}, Case{"south east corner of the map", kBR, ""},
        Case{"upper left", kTL, ""}, Case{"north-west quadrant", kTL, ""},
        Case{"top right corner", kTR, ""}, Case{"the north east", kTR, ""},
        Case{"the upper-right part first", kTR, ""},
        // Halves and the centre.
        Case{"the left half", "stages: [left half]", ""},
        Case{"explore the west side", "stages: [left half]", ""},
        Case{"eastern wing", "stages: [right half]", ""},
        Case{"the northern part of the map", "stages: [top half]", ""},
        Case{"lower half", "stages: [bottom half]", ""}, Case{"the centre", "stages: [centre]", ""},
        Case{"middle area", "stages: [centre]", ""},
        // Stages.
        Case{"Explore the left half first, then the right half",
             "stages: [left half] then [right half]", ""},
        Case{"the left half before the right half", "stages: [left half] then [right half]", ""},
        Case{"top-left first, after that bottom-right",
             "stages: [top-left corner] then [bottom-right corner]", ""},
        Case{"bottom-left first and top-right next",
             "stages: [bottom-left corner] then [top-right corner]", ""},
        Case{"the south first, followed by the north", "stages: [bottom half] then [top half]", ""},
        Case{"start with the centre, then the left half, finally the right half",
             "stages: [centre] then [left half] then [right half]", ""},
        // Several regions in one stage.
        Case{"upper-left and lower-left regions", "stages: [top-left corner + bottom-left corner]",
             ""},
        Case{"the top-left, the bottom-left and the centre",
             "stages: [top-left corner + bottom-left corner + centre]", ""},
        // Coordinates.
        Case{"within 15 m of (20, -10)", "stages: [within 15 m of (20, -10)]", ""},
        Case{"everything within 7.5 metres of (0, 4) first", "stages: [within 7.5 m of (0, 4)]",
             ""},
        Case{"near (12, 8)", "stages: [within 10 m of (12, 8)]", ""},
        Case{"the box from (0, 0) to (20, 10)", "stages: [box (0, 0)–(20, 10)]", "box"},
        // Avoid.
        Case{"avoid the east side", "avoid: [right half]", ""},
        Case{"stay away from the top-right corner", "avoid: [top-right corner]", ""},
        Case{"do not enter the north", "avoid: [top half]", ""},
        Case{"explore the left half but skip the bottom-left corner",
             "stages: [left half]; avoid: [bottom-left corner]", ""},
        Case{"avoid the east side, explore the west", "stages: [left half]; avoid: [right half]",
             ""},
        // Behaviours.
        Case{"don't revisit", "avoid_revisit", ""}, Case{"don\u2019t revisit", "avoid_revisit", ""},
        Case{"do not revisit corridors", "avoid_revisit", "corridors"},
        Case{"avoid revisiting explored areas", "avoid_revisit", ""},
        Case{"focus on unexplored regions", "prioritize_unknown", ""},
        Case{"explore the bottom-left corner first, don't revisit corridors",
             "stages: [bottom-left corner]; avoid_revisit", "corridors"},
        // Partly understood: the rest is named, never silently dropped.
        Case{"the bottom-left corner near the kitchen", kBL, "near,kitchen"},
        Case{"go to the left half quickly and carefully, by the blue door", "stages: [left half]",
             "blue,door"}));

TEST(CompilerTest, NothingUsableIsInvalidArgumentWithAnExplanation) {
  for (const char* text : {"", "   ", "explore the kitchen first", "hurry up please!!", "42"}) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(text);
    ASSERT_FALSE(p.ok()) << text << " -> " << p->Summary();
    EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(p.status().message().find("e.g."), std::string::npos) << p.status();
  }
  absl::StatusOr<StructuredPreference> p = CompilePreference("explore the kitchen first");
  EXPECT_NE(p.status().message().find("could not use: kitchen"), std::string::npos) << p.status();
}

TEST(CompilerTest, RegionsAreFractionsOfTheExtentWithYUp) {
  absl::StatusOr<StructuredPreference> p = CompilePreference("top-left, then the right half");
  ASSERT_TRUE(p.ok());
  ASSERT_EQ(p->stages.size(), 2u);
  const PreferenceRegion& tl = p->stages[0].regions[0];
  EXPECT_EQ(tl.frame, PreferenceRegion::Frame::kExtent);
  EXPECT_DOUBLE_EQ(tl.x0, 0.0);
  EXPECT_DOUBLE_EQ(tl.x1, 0.5);
  EXPECT_DOUBLE_EQ(tl.y0, 0.5);  // top = larger y
  EXPECT_DOUBLE_EQ(tl.y1, 1.0);
  const PreferenceRegion& right = p->stages[1].regions[0];
  EXPECT_DOUBLE_EQ(right.x0, 0.5);
  EXPECT_DOUBLE_EQ(right.y0, 0.0);
  EXPECT_DOUBLE_EQ(right.y1, 1.0);
  absl::StatusOr<StructuredPreference> d = CompilePreference("within 15 m of (20, -10)");
  ASSERT_TRUE(d.ok());
  const PreferenceRegion& disc = d->stages[0].regions[0];
  EXPECT_EQ(disc.frame, PreferenceRegion::Frame::kWorld);
  EXPECT_EQ(disc.shape, PreferenceRegion::Shape::kDisc);
  EXPECT_DOUBLE_EQ(disc.cx, 20);
  EXPECT_DOUBLE_EQ(disc.cy, -10);
  EXPECT_DOUBLE_EQ(disc.radius, 15);
}

TEST(CompilerTest, TheReplySaysWhatWasUnderstoodAndWhatNot) {
  absl::StatusOr<StructuredPreference> p = CompilePreference(
      "the left half first, then the right half; avoid the centre; don't "
      "revisit the kitchen");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->Understood(),
            "first the left half; then the right half; stay out of the centre; do not revisit "
            "explored places (could not use: kitchen)");
}

}  // namespace
}  // namespace helm
