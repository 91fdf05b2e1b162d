#include "services/preference/preference.h"

#include <pthread.h>

#include <cmath>
#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace helm {
namespace {

struct Case {
  const char* text;
  const char* summary;  // StructuredPreference::Summary()
  const char* unused;   // the unused words, joined by ","
};

void PrintTo(const Case& c, std::ostream* os) { *os << '"' << c.text << '"'; }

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
  EXPECT_TRUE(ValidatePreference(*p).ok()) << c.text << ": " << ValidatePreference(*p);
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
        // Order words with nothing before them: the rest of the map comes first.
        Case{"explore the left half last", "stages: [right half] then [left half]", ""},
        Case{"the bottom-left corner second",
             "stages: [right half + top-left corner] then [bottom-left corner]", ""},
        Case{"save the top half for later", "stages: [bottom half] then [top half]", ""},
        Case{"leave the left half for last", "stages: [right half] then [left half]", ""},
        // "after" names what comes first.
        Case{"explore the right half after the left half", "stages: [left half] then [right half]",
             ""},
        Case{"after the left half, explore the right half", "stages: [left half] then [right half]",
             ""},
        Case{"the left half first and the right half after",
             "stages: [left half] then [right half]", ""},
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
        Case{"explore near (10, 5) within 8 metres", "stages: [within 8 m of (10, 5)]", ""},
        Case{"within .5 m of (1, 2)", "stages: [within 0.5 m of (1, 2)]", ""},
        Case{"within 2e1 m of (1e1, -5)", "stages: [within 20 m of (10, -5)]", ""},
        Case{"the box from (0, 0) to (20, 10)", "stages: [box (0, 0)–(20, 10)]", ""},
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
             "blue,door"},
        // Order given other ways: "but first", "before …,", ranks out of order, numbered steps.
        Case{"explore the left half last and the right half first",
             "stages: [right half] then [left half]", ""},
        Case{"explore the top half second and the bottom half first",
             "stages: [bottom half] then [top half]", ""},
        // A regression probe of 775 phrasings near those rules (43 read worse than before them).
        Case{"no one should enter the left half", "avoid: [left half]", ""},
        Case{"don't cut corners, explore the left half", "stages: [left half]", ""},
        Case{"the left half is all clear, explore it first", "stages: [left half]", ""},
        Case{"once the left half is cleared, explore the right half",
             "stages: [left half] then [right half]", ""},
        Case{"we can't rule out survivors in the left half", "stages: [left half]", "survivors"},
        Case{"the fire is in the left half, so explore it last",
             "stages: [right half] then [left half]", "fire"},
        Case{"the fire is in the left half, explore the right half",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"last time we explored the left half, now explore the right half",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"in the end it doesn't matter, explore the left half", "stages: [left half]", ""},
        Case{"the bottom-left stairs first", kBL, "stairs"},
        Case{"drive left through the door", "stages: [left half]", "drive,through,door"},
        Case{"explore the left half, the right half is left for later",
             "stages: [left half] then [right half]", ""},
        // A second regression probe (873 phrasings, 52 worse): hazards and done regions give way
        // to the words that send the robot there; a leading "right," before a list is a region.
        Case{"investigate the fire in the east", "stages: [right half]", "fire"},
        Case{"there is a fire in the east, search the east for survivors", "stages: [right half]",
             "survivors"},
        Case{"the left half is all clear, go there", "stages: [left half]", ""},
        Case{"the north was searched yesterday, search it again", "stages: [top half]",
             "was,searched,yesterday,again"},
        Case{"search the north again even though it was searched", "stages: [top half]",
             "again,even,though"},
        Case{"right, then left", "stages: [right half] then [left half]", ""},
        Case{"explore the ground floor left half", "stages: [left half]", "ground floor"},
        // A third regression probe (445 phrasings, 5 worse).
        Case{"search the left side first, don't revisit it later",
             "stages: [left half]; avoid_revisit", ""},
        Case{"go from the top down", "stages: [top half] then [bottom half]", ""},
        Case{"check near the left exit", "stages: [left half]", "near,exit"},
        Case{"the west stairwell is clear, the east stairwell is on fire",
             "stages: [left half]; avoid: [right half]", "stairwell"},
        Case{"explore the left half, but first the right half",
             "stages: [right half] then [left half]", ""},
        Case{"before the left half, explore the right half",
             "stages: [right half] then [left half]", ""},
        Case{"finally the top half, but first the bottom half",
             "stages: [bottom half] then [top half]", ""},
        Case{"secondly the bottom half, firstly the top half",
             "stages: [top half] then [bottom half]", ""},
        Case{"explore the top half; next, the bottom half", "stages: [top half] then [bottom half]",
             ""},
        Case{"explore the top half. Later, the bottom half.",
             "stages: [top half] then [bottom half]", ""},
        Case{"begin in the top-left corner and finish in the bottom-right corner",
             "stages: [top-left corner] then [bottom-right corner]", ""},
        Case{"1. bottom-left corner 2. top-right corner 3. centre",
             "stages: [bottom-left corner] then [top-right corner] then [centre]", ""},
        Case{"Step 1: explore the left half. Step 2: explore the right half.",
             "stages: [left half] then [right half]", ""},
        Case{"the left half only after the right half", "stages: [right half] then [left half]",
             ""},
        // Not yet: the rest first.
        Case{"don't explore the left half first", "stages: [right half] then [left half]", ""},
        Case{"do not start with the left half", "stages: [right half] then [left half]", ""},
        Case{"avoid going to the left half at first", "stages: [right half] then [left half]", ""},
        Case{"first avoid the left half, then explore it", "stages: [right half] then [left half]",
             ""},
        // Negations in their other places; staying inside.
        Case{"don't skip the centre", "stages: [centre]", ""},
        Case{"not only the left half but also the top-right corner",
             "stages: [left half + top-right corner]", ""},
        Case{"explore anywhere but the top half", "avoid: [top half]", ""},
        Case{"explore the left half without entering the top-left corner",
             "stages: [left half]; avoid: [top-left corner]", ""},
        Case{"the left half is off-limits", "avoid: [left half]", ""},
        Case{"the bottom half is not interesting", "avoid: [bottom half]", ""},
        Case{"forget about the top half", "avoid: [top half]", ""},
        Case{"do'nt go to the left half", "avoid: [left half]", ""},
        Case{"the left half, not the right half", "stages: [left half]; avoid: [right half]", ""},
        Case{"don't leave the left half", "stages: [left half]; avoid: [right half]", ""},
        Case{"stay in the left half", "stages: [left half]; avoid: [right half]", ""},
        Case{"explore only the bottom-left corner",
             "stages: [bottom-left corner]; avoid: [right half + top-left corner]", ""},
        Case{"preferably avoid the centre", "avoid: [centre]", ""},
        Case{"avoid the left half unless necessary", "avoid: [left half]", ""},
        // "right", "top", "left", "bottom" that name no place.
        Case{"right now explore the top", "stages: [top half]", ""},
        Case{"the top priority is the bottom half", "stages: [bottom half]", ""},
        Case{"explore the left half, right?", "stages: [left half]", ""},
        Case{"right after the left half, explore the top half",
             "stages: [left half] then [top half]", ""},
        Case{"turn right and explore the top half", "stages: [top half]", "turn right"},
        Case{"the bottom line: explore the top half", "stages: [top half]", ""},
        Case{"I left the door open, explore the top half", "stages: [top half]",
             "i left,door,open"},
        Case{"explore the top-right corner, going from left to right", kTR, "from left to right"},
        // Parts of regions; abbreviations; compounds.
        Case{"centre-left", "stages: [centre-left]", ""},
        Case{"bottom centre", "stages: [bottom centre]", ""},
        Case{"left half of the top half", "stages: [left half of the top half]", ""},
        Case{"middle of the left half", "stages: [centre of the left half]", ""},
        Case{"SW corner", kBL, ""}, Case{"NE quadrant", kTR, ""}, Case{"bottomleft", kBL, ""},
        // Coordinates written other ways, radii around a point, a disc to keep out of.
        Case{"around (20, -10) with radius 5", "stages: [within 5 m of (20, -10)]", ""},
        Case{"a radius of 5 m around (2, 3)", "stages: [within 5 m of (2, 3)]", ""},
        Case{"explore 15 m around (20, -10)", "stages: [within 15 m of (20, -10)]", ""},
        Case{"within 15 m of x=20 y=-10", "stages: [within 15 m of (20, -10)]", ""},
        Case{"within 15 m of [20; - 10]", "stages: [within 15 m of (20, -10)]", ""},
        Case{"stay at least 5 m away from (10, 10)", "avoid: [within 5 m of (10, 10)]", ""},
        Case{"the rectangle (10, 10) to (0, 0)", "stages: [box (0, 0)–(10, 10)]", ""},
        // Behaviours phrased otherwise.
        Case{"prioritise frontiers", "prioritize_unknown", ""},
        Case{"go where you haven't been", "prioritize_unknown", ""},
        Case{"don't retrace your steps", "avoid_revisit", ""},
        Case{"avoid going over the same place twice", "avoid_revisit", ""},
        Case{"never ever revisit", "avoid_revisit", ""},
        // A second probe: hazards and "avoid it", stay-inside and exceptions said other ways,
        // lower priority, "last" at the start, "once it is done", corrections, transit.
        Case{"there is a fire in the left half, don't go there", "avoid: [left half]", "fire"},
        Case{"the left half has a gas leak, stay away from it", "avoid: [left half]", ""},
        Case{"as for the top half, skip it", "avoid: [top half]", ""},
        Case{"the top half is restricted", "avoid: [top half]", ""},
        Case{"watch out for the top-right corner", "avoid: [top-right corner]", ""},
        Case{"keep at least 5 m from (3, 4)", "avoid: [within 5 m of (3, 4)]", ""},
        Case{"make sure not to miss the top half", "stages: [top half]", ""},
        Case{"avoid everything but the left half", "stages: [left half]; avoid: [right half]", ""},
        Case{"explore everything other than the left half", "avoid: [left half]", ""},
        Case{"avoid the left half except for the top-left corner", "avoid: [bottom-left corner]",
             ""},
        Case{"avoid the left half, but not the top-left corner", "avoid: [bottom-left corner]", ""},
        Case{"explore the top half apart from the top-right corner",
             "stages: [top half]; avoid: [top-right corner]", ""},
        Case{"the right half isn't important", "avoid: [right half]", ""},
        Case{"the right half has already been explored", "avoid: [right half]", ""},
        Case{"the left half was already mapped, go elsewhere",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"lastly the top half", "stages: [bottom half] then [top half]", ""},
        Case{"end with the bottom-left corner",
             "stages: [right half + top-left corner] then [bottom-left corner]", ""},
        Case{"the left half, but only at the end", "stages: [right half] then [left half]", ""},
        Case{"explore the rest first, then the left half", "stages: [right half] then [left half]",
             ""},
        Case{"the left half can wait", "stages: [right half] then [left half]", ""},
        Case{"explore the left half, but not before the right half",
             "stages: [right half] then [left half]", ""},
        Case{"explore the left half, and once it is done, the right half",
             "stages: [left half] then [right half]", ""},
        Case{"the right half must wait until the left half is finished",
             "stages: [left half] then [right half]", ""},
        Case{"avoid the left half until the right half is done",
             "stages: [right half] then [left half]", ""},
        Case{"1st left half, 2nd right half", "stages: [left half] then [right half]", ""},
        Case{"1) left half 2) right half", "stages: [left half] then [right half]", ""},
        Case{"explore top left and bottom right, in that order",
             "stages: [top-left corner] then [bottom-right corner]", ""},
        Case{"explore the bottom half, then the top half, in reverse",
             "stages: [top half] then [bottom half]", ""},
        Case{"the left half is more important than the right half",
             "stages: [left half] then [right half]", ""},
        Case{"explore the left half first. actually, the right half instead",
             "stages: [right half]", ""},
        Case{"left half first, I mean right half", "stages: [right half]", ""},
        Case{"start with the left half; now switch to the top half", "stages: [top half]", ""},
        Case{"explore the right half instead of the left half",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"pass through the left half and explore the right half", "stages: [right half]", ""},
        Case{"go to the left half and stay there", "stages: [left half]; avoid: [right half]", ""},
        Case{"the right half first and only the right half",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"explore the left half, but avoid the top part of it",
             "stages: [left half]; avoid: [top half of the left half]", ""},
        Case{"not the left half, the right half", "stages: [right half]; avoid: [left half]", ""},
        Case{"no, explore the right half first", "stages: [right half]", ""},
        Case{"explore the left half, no rush", "stages: [left half]", ""},
        Case{"the left half and nothing else", "stages: [left half]; avoid: [right half]", ""},
        Case{"neither the left half nor the top-right corner",
             "avoid: [left half + top-right corner]", ""},
        Case{"explore the left half step by step", "stages: [left half]", ""},
        Case{"priority 1: left half, priority 2: right half",
             "stages: [left half] then [right half]", ""},
        Case{"explore both left corners", "stages: [left half]", ""},
        Case{"explore the area x from 0 to 20, y from 0 to 10", "stages: [box (0, 0)–(20, 10)]",
             ""},
        Case{"explore NW first", kTL, ""},
        Case{"explore the left half first, not too fast", "stages: [left half]", "fast"},
        Case{"not the left half yet", "stages: [right half] then [left half]", ""},
        Case{"explore the far left first", "stages: [left half]", ""},
        // Everyday phrasing (a third probe): done with a region, revisiting said otherwise, typos
        // of words that change nothing, "X next" said mid-mission, a list covering the map.
        Case{"done with the left half, now do the right half",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"the top half is done, now the bottom half",
             "stages: [bottom half]; avoid: [top half]", ""},
        Case{"that's enough of the top half, go to the bottom half",
             "stages: [bottom half]; avoid: [top half]", ""},
        Case{"finished the left side, move to the right side",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"stop revisiting explored areas", "avoid_revisit", ""},
        Case{"don't go where you've already been", "avoid_revisit", ""},
        Case{"prioritize the areas we haven't seen yet", "prioritize_unknown", ""},
        Case{"explor the top half", "stages: [top half]", "explor"},
        Case{"explore the bottom right cornr", kBR, "cornr"},
        Case{"could we go to the top-right corner next?", kTR, ""},
        Case{"left half, right half", "stages: [left half] then [right half]", ""},
        Case{"explore the box (0,0)-(5,5)", "stages: [box (0, 0)–(5, 5)]", ""},
        Case{"explore eastward", "stages: [right half]", ""},
        Case{"explore the centre, then the rest of the map", "stages: [centre]", ""},
        Case{"hi robot, could you please explore the left half first? thanks",
             "stages: [left half]", ""},
        Case{"don't start the right half before the left half is done",
             "stages: [left half] then [right half]", ""},
        // A fourth probe: keeping clear, hazards with "it" and a following instruction, skipping
        // inside a region, team reports, conditions, "especially", corrections, point forms.
        Case{"keep clear of the centre", "avoid: [centre]", ""},
        Case{"the centre is on fire, stay away from it and search the left half",
             "stages: [left half]; avoid: [centre]", ""},
        Case{"explore the upper half, skipping the upper-right corner",
             "stages: [top half]; avoid: [top-right corner]", ""},
        Case{"explore the top half, the top-left corner excluded",
             "stages: [top half]; avoid: [top-left corner]", ""},
        Case{"Searchers already covered the top-left corner, so skip it and focus on the rest.",
             "stages: [right half + bottom-left corner]; avoid: [top-left corner]", ""},
        Case{"Explore the right half only once the left half is done.",
             "stages: [left half] then [right half]", ""},
        Case{"explore NE, then SW", "stages: [top-right corner] then [bottom-left corner]", ""},
        Case{"Explore the right half but leave the bottom-right corner for last.",
             "stages: [top-right corner] then [bottom-right corner]", ""},
        Case{"explore the right side of the map, especially the top",
             "stages: [top half of the right half] then [right half]", ""},
        Case{"explore the left half. new plan: the right half", "stages: [right half]", ""},
        Case{"explore the left half, then the centre. never mind the centre.",
             "stages: [left half]", ""},
        Case{"avoid the bottom half, but the bottom-left corner is fine",
             "avoid: [bottom-right corner]", ""},
        Case{"The bottom half is more urgent than the top half.",
             "stages: [bottom half] then [top half]", ""},
        Case{"Last, the top half; first, the bottom half.", "stages: [bottom half] then [top half]",
             ""},
        Case{"Don't go to the right half first; start on the left.",
             "stages: [left half] then [right half]", ""},
        Case{"in a 10 m radius around (5, 3)", "stages: [within 10 m of (5, 3)]", ""},
        Case{"within 15 m of (20., -10.)", "stages: [within 15 m of (20, -10)]", ""},
        Case{"Explore: 1) centre 2) left half 3) right half",
             "stages: [centre] then [left half] then [right half]", ""},
        Case{"It would be great if the robot explored the centre first.", "stages: [centre]", ""},
        Case{"avoid: centre", "avoid: [centre]", ""},
        Case{"avoid the left half or the top-right corner", "avoid: [left half + top-right corner]",
             ""},
        Case{"stay out of the left half until later", "stages: [right half] then [left half]", ""},
        // Words beyond ASCII are words (reported whole); Unicode punctuation separates.
        Case{"die linke Hälfte — the left half 🚀", "stages: [left half]", "die,linke,hälfte,🚀"},
        Case{"\u00abthe left half\u00bb first\u2026", "stages: [left half]", ""},
        // Weights among a stage's regions: "mostly" against "a bit of" (0.3), or against the
        // regions said without it; "mostly" leading a clause after a region narrows it.
        Case{"mostly the left half, a bit of the right half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"explore the top half mostly, and a little of the bottom-left corner",
             "stages: [top half + bottom-left corner (weight 0.3)]", ""},
        Case{"spend some time in the bottom-left corner and mostly the top half",
             "stages: [top half + bottom-left corner (weight 0.3)]", "spend"},
        Case{"primarily the north, a bit of the south-east corner; avoid the centre",
             "stages: [top half + bottom-right corner (weight 0.3)]; avoid: [centre]", ""},
        Case{"the left half first, then mostly the top-right corner and some of the bottom-right "
             "corner",
             "stages: [left half] then [top-right corner + bottom-right corner (weight 0.3)]", ""},
        Case{"the left half first, then mainly the right half",
             "stages: [left half] then [right half]", ""},
        Case{"explore the right half, mostly the top",
             "stages: [top half of the right half] then [right half]", ""},
        Case{"a bit of the left half", "stages: [left half]", "a bit of"},
        Case{"mostly avoid the centre", "avoid: [centre]", "mostly"},
        // A probe of 270 weighed phrasings: less of a region is a weight beside the rest of the map
        // (it was kept out of, or put first); "mostly" softens "stay in"; "only a bit of" and
        // trailing "a bit" / "briefly" weigh; "mostly" in an avoid is reported.
        Case{"spend less time in the bottom half", "stages: [top half + bottom half (weight 0.3)]",
             ""},
        Case{"not much time in the left half", "stages: [right half + left half (weight 0.3)]", ""},
        Case{"mostly stay in the left half", "stages: [left half]", ""},
        Case{"mostly the left half, only a bit of the right half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"cover the left half well, the right half only briefly",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"mostly the left half but also the right half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"the right half, and mostly the top",
             "stages: [top half of the right half] then [right half]", ""},
        Case{"a little time in the centre", "stages: [centre]", "a little time in"},
        Case{"avoid mostly the centre", "avoid: [centre]", "mostly"},
        Case{"mostly the left half, a bit of the rest",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{
            "the top-left corner, and a bit of everything else",
            "stages: [top-left corner + right half (weight 0.3) + bottom-left corner (weight 0.3)]",
            ""},
        Case{"explore the left half first and then the remaining area",
             "stages: [left half] then [right half]", ""},
        Case{"explore the upper left-hand corner", kTL, ""},
        Case{"explore the right two corners", "stages: [right half]", ""},
        // "especially" after the lighter region narrows it in place, at its weight (it put the
        // top of the right half first).
        Case{"mostly the left half, a bit of the right half, especially the top",
             "stages: [left half + top half of the right half (weight 0.3)]", ""},
        Case{"go to the left half as much as possible", "stages: [left half]", ""},
        // A probe of 258 weighed and emphasised phrasings: emphasis inside an avoid added a whole
        // region to avoid ("the bottom half" too); "now" after "done with" stayed in the avoid;
        // a bare "mostly," narrowed the next stage's region into this one.
        Case{"avoid the left half, especially the bottom", "avoid: [left half]", ""},
        Case{"avoid within 10 m of (5, 5), especially the north", "avoid: [within 10 m of (5, 5)]",
             ""},
        Case{"explore the left half, and avoid the right half, especially the top",
             "stages: [left half]; avoid: [right half]", ""},
        Case{"avoid the right half, mostly the top", "avoid: [right half]", ""},
        Case{"avoid the left half, mostly the right half",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"done with the left half, now the right half",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"the left half, mostly, then the right half", "stages: [left half] then [right half]",
             "mostly"},
        Case{"a bit of the right half, especially the top, and mostly the left half",
             "stages: [left half + top half of the right half (weight 0.3)]", ""},
        // Weighed two at a time, lower in priority, "not so much" (an order, kept out, or the
        // word unused before): more of one region than another is a weight; lower priority comes
        // after the rest; a lighter part of a region gives that part up.
        Case{"spend more time in the left half than in the right half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"the top half more than the bottom half",
             "stages: [top half + bottom half (weight 0.3)]", ""},
        Case{"less time in the right half than in the left half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"less of the right half and more of the left half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"mostly the left half, only slightly the right half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"the bottom half is low priority", "stages: [top half] then [bottom half]", ""},
        Case{"the right half is less important", "stages: [left half] then [right half]", ""},
        Case{"the right half is less important than the left half",
             "stages: [left half] then [right half]", ""},
        Case{"not so much the left half", "stages: [right half + left half (weight 0.3)]", ""},
        Case{"explore the left half, not so much the right half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"the right half only briefly", "stages: [left half + right half (weight 0.3)]", ""},
        Case{"briefly check the top half, then explore the bottom half",
             "stages: [top half] then [bottom half]", "briefly"},
        Case{"the left half, less time in the bottom-left corner",
             "stages: [top-left corner + bottom-left corner (weight 0.3)]", ""},
        Case{"the left half, a bit of the top",
             "stages: [bottom-left corner + top half of the left half (weight 0.3)]", ""},
        Case{"the left half, a bit of the top half", "stages: [left half + top half (weight 0.3)]",
             ""},
        Case{"the left half last, especially the bottom",
             "stages: [right half] then [bottom half of the left half] then [left half]", ""},
        Case{"explore the lefthalf first", "stages: [left half]", ""},
        Case{"the bottomleftcorner", kBL, ""},
        // Refused before: a region narrowed by itself, "not very important", a bit of a region
        // early and all of it later.
        Case{"the left half, especially the left",
             "stages: [left half of the left half] then [left half]", ""},
        Case{"the right half is not very important", "stages: [left half] then [right half]", ""},
        Case{"the right half isn't a high priority", "stages: [left half] then [right half]", ""},
        Case{"mostly the bottom half, a bit of the top half, then the top-left corner, and finally "
             "the top-right corner",
             "stages: [bottom half + top-left corner (weight 0.3)] then [top-left corner] then "
             "[top-right corner]",
             ""},
        // A probe of 385 phrasings of the forms above: an avoid reached into the next clause's
        // "X last" (kept out of X); trailing "only slightly" confined; emphasis after "more of X
        // than Y" narrowed Y; "mostly X" after "Y last" narrowed Y.
        Case{"avoid the top-left corner, the left half last",
             "stages: [right half] then [left half]; avoid: [top-left corner]", ""},
        Case{"stay out of the centre, the top half can wait",
             "stages: [bottom half] then [top half]; avoid: [centre]", ""},
        Case{"avoid the top-left corner and the left half last",
             "avoid: [top-left corner + left half]", "last"},
        Case{"the right half only slightly", "stages: [left half + right half (weight 0.3)]", ""},
        Case{"the left half, only briefly", "stages: [right half + left half (weight 0.3)]", ""},
        Case{"the left half only briefly, then the right half",
             "stages: [left half] then [right half]", "briefly"},
        Case{"the left half is not as important as the right half",
             "stages: [right half] then [left half]", ""},
        Case{"the left half is secondary to the right half",
             "stages: [right half] then [left half]", ""},
        Case{"the left half has low priority", "stages: [right half] then [left half]", ""},
        Case{"the left half matters less", "stages: [right half] then [left half]", ""},
        Case{"not a lot of the left half", "stages: [right half + left half (weight 0.3)]", ""},
        Case{"the left half, much more than the right half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"more of the left half than the right half, especially the bottom-left corner",
             "stages: [bottom-left corner] then [left half + right half (weight 0.3)]", ""},
        Case{"the top half last, mostly the left half, a bit of the right half",
             "stages: [left half + right half (weight 0.3)] then [top half]", ""},
        Case{"the left half is low priority, then the top half",
             "stages: [top half] then [left half]", ""},
        Case{"the left half, a bit of the left", "stages: [left half]", "a bit of"},
        Case{"please, if you could, spend more time in the left half than in the right half",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"don't go into the left half until the end", "stages: [right half] then [left half]",
             ""},
        Case{"low priority: the left half", "stages: [right half] then [left half]", ""},
        Case{"more of the left half than anywhere else",
             "stages: [left half + right half (weight 0.3)]", ""},
        Case{"mostly the left half, a bit of the rest, especially the top",
             "stages: [top half of the left half] then [left half + right half (weight 0.3)]", ""},
        // A probe of 467 operators' phrasings: "right away" and "X away from the fire" kept the
        // robot out of X, "last seen" and "that's right" reversed the order, "X, do it last" put X
        // first; "or rather" was a choice, and radii in words, "the origin", "the point (…)" and
        // possessives were refused or misread.
        Case{"do the left half right away", "stages: [left half]", ""},
        Case{"explore the left half away from the fire", "stages: [left half]", "away,from,fire"},
        Case{"survivors were last seen in the bottom-left corner, go there first", kBL,
             "survivors,were,seen"},
        Case{"that's right, the left half", "stages: [left half]", ""},
        Case{"explore the left half, or rather the right half", "stages: [right half]", ""},
        Case{"don't go into the right half until the left half is done",
             "stages: [left half] then [right half]", ""},
        Case{"within fifteen metres of (20, -10)", "stages: [within 15 m of (20, -10)]", ""},
        Case{"within 15 m of the origin", "stages: [within 15 m of (0, 0)]", ""},
        Case{"near the point (10, -2)", "stages: [within 10 m of (10, -2)]", ""},
        Case{"the right half's top half", "stages: [top half of the right half]", ""},
        Case{"the left half, do it last", "stages: [right half] then [left half]", ""},
        Case{"avoid the top right corner, but explore it last",
             "stages: [left half + bottom-right corner] then [top-right corner]", ""},
        Case{"(1) top half (2) bottom half", "stages: [top half] then [bottom half]", ""},
        Case{"stay far away from the centre", "avoid: [centre]", ""},
        Case{"keep the robot away from the top half", "avoid: [top half]", ""},
        Case{"right, now the left half", "stages: [left half]", ""},
        Case{"do it right: the left half first", "stages: [left half]", ""},
        // A probe of 384 phrasings with such words in idioms and statements: 37 sent the robot
        // the other way or kept it out of where it was sent.
        Case{"the fire crew left the right half, explore it first", "stages: [right half]",
             "fire,crew,departed"},
        Case{"start right at the left half", "stages: [left half]", ""},
        Case{"skip ahead to the right half", "stages: [right half]", ""},
        Case{"the left half last of all", "stages: [right half] then [left half]", ""},
        Case{"in the end, the right half", "stages: [left half] then [right half]", ""},
        Case{"the right half would be the last place to look",
             "stages: [left half] then [right half]", ""},
        Case{"the top half can wait until later", "stages: [bottom half] then [top half]", ""},
        Case{"no rush on the left half", "stages: [right half] then [left half]", ""},
        Case{"not the left half first", "stages: [right half] then [left half]", ""},
        Case{"not yet the left half, start with the right half",
             "stages: [right half] then [left half]", ""},
        Case{"the left half is all clear, now search the right half",
             "stages: [right half]; avoid: [left half]", ""},
        Case{"you don't need to search the left half", "avoid: [left half]", ""},
        Case{"rule out the top half", "avoid: [top half]", ""},
        Case{"search far away from the left half", "avoid: [left half]", ""},
        Case{"enter from the east gate and search the left half first", "stages: [left half]",
             "east gate"},
        Case{"at the end of the day, search the left half first", "stages: [left half]", ""},
        Case{"the left half, no, the right half first", "stages: [right half]", ""},
        Case{"avoid the right half and search the left half first",
             "stages: [left half]; avoid: [right half]", ""},
        Case{"the fire is in the left half", "avoid: [left half]", ""},
        Case{"the fire is on the east side so avoid it and explore the west side first",
             "stages: [left half]; avoid: [right half]", "fire"},
        Case{"explore the top half second and the bottom half first",
             "stages: [bottom half] then [top half]", ""}));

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

// Words the compiler cannot place that would change the meaning — a negation, a number, an
// order, a misspelt region word — are refused with what to say instead, never acted on.
TEST(CompilerTest, WordsThatWouldTurnTheMeaningAroundAreRefusedNotIgnored) {
  const std::pair<const char*, const char*> kCases[] = {
      {"don't avoid the left half", "a negated avoid"},
      {"no need to avoid the centre", "a negated avoid"},
      {"don't prioritize unknown space", "comes with a negation"},
      {"ignore unexplored regions", "comes with a negation"},
      {"left half? no", "\"no\" may turn a part of it around"},
      {"the left half is not", "\"not\" comes after the region"},
      {"top 30% of the map", "a percentage (\"30%\") is neither a region"},
      {"80% left, 20% right", "weigh regions in words: \"mostly the left half, a bit of"},
      {"don't spend too long in the centre", "less of the centre needs what to explore more"},
      {"the centre first, then the corners", "\"corners\" does not say which"},
      {"explore the left half, then the other half", "\"half\" does not say which"},
      {"mostly the centre, a bit of the rest",
       "\"a bit of the rest\": the rest of the map beside the centre"},
      {"leftmost quarter", "\"quarter\" is a number or measure"},
      {"east of x=5", "bounds one coordinate only"},
      {"go to (20, -10)", "(20, -10) is a point, not a region"},
      {"botom left corner", "did you mean \"bottom\"?"},
      {"top-rigth corner", "did you mean \"right\"?"},
      {"Step 1: the left half. Step 3: the right half.", "step 3 comes after step 1"},
      {"explore the top half first, then the top half", "in stage 1 and in stage 2"},
      {"avoid the left half and the right half", "cover the whole map"},
      {"stay in the centre", "to stay in the centre"},
      {"save the centre for the end", "rest of the map"},
      {"explore the top-left corner, then the corner to its right", "a place named from \"it\""},
      {"explore far from the centre", "\"far\" places a region beside another"},
      {"explore the left or the right half first", "offers a choice"},
      {"avoud the centre", "did you mean \"avoid\"?"},
      {"do not stay away from the centre", "a negated avoid"},
      {"if you find a survivor, go to the top-right corner", "\"if\" makes it depend"},
      {"explore the top-bottom corner", "names opposite sides at once"},
      {"stay in the bottom-left corner and explore the top-right corner first", "both to explore"},
      {"avoid the cetner", "did you mean \"center\"?"},
      {"avoid revisiting the left half", "is about every explored place"},
      {"avoud the left half", "did you mean \"avoid\"?"},
      {"explore the left half first thne the right half", "did you mean \"then\"?"},
      {"don't revist", "did you mean \"revisit\"?"},
      {"stop avoiding the left half", "a negated avoid"},
      {"explore the bottom-left corner then avoid it", "which is also to be explored"},
      {"no preference", "asks for no preference"},
      {"explore within 10 ft of (5, 5)", "distances are in metres, not \"ft\""},
      {"within 10 m of (nan, 5)", "a coordinate is not a number"},
      {"don't go further than 15 m from (0, 0)", "to stay in the area within 15 m of (0, 0)"},
      {"spend less time in the left half, especially the top", "less of that part or more of it?"},
      {"twice as much time in the left half as in the right half", "a ratio (\"twice as much\")"},
      {"half as much time in the centre", "weigh regions in words"},
      {"the left half, especialy the top", "did you mean \"especially\"?"},
      {"spend les time in the right half", "did you mean \"less\"?"},
      {"the centre can wait", "the centre said to come last or later"},
      {"the top floor", "is a storey of the building"},
      {"between x=0 and x=10", "\"x=0\" bounds one coordinate only"},
      {"the box from (0, 0) to (10, 0)", "has no area"},
      {"within 0 m of (3, 4)", "a radius of 0 m holds nothing"},
      {"2. the right half 1. the left half", "the first step is numbered 2"},
      {"the entire building", "asks for no preference"},
      {"the right half, mosty the bottom", "did you mean \"mostly\"?"},
      {"three times more of the bottom half than of the top half",
       "a ratio (\"three times more\")"},
      {"instead of the left half, mostly the right half with a bit of the top-left corner",
       "the top-left corner is both to explore"},
  };
  for (const auto& [text, why] : kCases) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(text);
    ASSERT_FALSE(p.ok()) << text << " -> " << p->Summary();
    EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << text;
    EXPECT_NE(p.status().message().find(why), std::string::npos) << text << ": " << p.status();
    EXPECT_NE(p.status().message().find("preference"), std::string::npos) << p.status();
  }
}

// std::regex recurses once per repetition: long runs of digits, words or one clause must not
// exhaust a thread's stack (the compiler runs on service threads). 256 KB here; 8 MB is usual.
TEST(CompilerTest, LongRunsCompileOnASmallStack) {
  static std::vector<std::string> texts;
  texts = {"don't explore " + std::string(3900, 't') + " left half first",
           "first avoid the " + std::string(3900, 'x') + " left half, then explore it",
           "(" + std::string(3900, '1') + ", 2)",
           "within 5 m of (" + std::string(1900, '1') + ", " + std::string(1900, '2') + ")",
           "x=" + std::string(3900, '1') + " y=2",
           "revisit" + std::string(3900, 't'),
           "do not start with " + std::string(3900, 'q'),
           std::string(3990, ' ') + "left half",
           "the left" + std::string(3900, ' ') + "more than the right half",
           "more of the left" + std::string(3900, '-') + "half than the right half",
           "not so much" + std::string(3900, ' ') + "the left half",
           "the left half" + std::string(3900, ' ') + "less than the right half",
           "the left half, a bit of the" + std::string(3900, ' ') + "top",
           "the left" + std::string(3900, '-') + "half first"};
  static int compiled = 0;
  compiled = 0;
  auto run = [](void*) -> void* {
    for (const std::string& t : texts) {
      absl::StatusOr<StructuredPreference> p = CompilePreference(t);
      compiled += p.ok() || p.status().code() == absl::StatusCode::kInvalidArgument;
    }
    return nullptr;
  };
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  pthread_attr_setstacksize(&attr, 256 * 1024);
  pthread_t thread;
  ASSERT_EQ(pthread_create(&thread, &attr, run, nullptr), 0);
  pthread_join(thread, nullptr);
  pthread_attr_destroy(&attr);
  EXPECT_EQ(compiled, static_cast<int>(texts.size()));
}

TEST(CompilerTest, TextThatCannotBeAPreferenceIsRefusedAndQuotedShort) {
  const std::string tooLong = "explore the left half " + std::string(5000, 'x');
  absl::StatusOr<StructuredPreference> p = CompilePreference(tooLong);
  ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.status().message().find("at most 4000"), std::string::npos) << p.status();
  EXPECT_LT(p.status().message().size(), 200u) << "the text is quoted short, not whole";
  EXPECT_TRUE(CompilePreference(std::string(3990, ' ') + "left half").ok());
  p = CompilePreference("left half \xff first");
  ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.status().message().find("not valid UTF-8 (byte 10"), std::string::npos) << p.status();
  // A long text nothing of which is usable: the explanation quotes its start only.
  p = CompilePreference(std::string(3000, 'q'));
  ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_LT(p.status().message().size(), 3000u);
  EXPECT_EQ(QuotedPreference("left half"), "\"left half\"");
  EXPECT_EQ(QuotedPreference(std::string(59, 'a') + "ää"), "\"" + std::string(59, 'a') + "ä…\"");
  EXPECT_TRUE(CheckPreferenceText("").ok()) << "empty is no preference where a caller allows it";
  EXPECT_FALSE(CheckPreferenceText(" \t ").ok());
}

TEST(CompilerTest, ContradictionsAreInvalidArgument) {
  for (const char* text :
       {"avoid the left half, explore the left half first",
        "explore the bottom-left corner, "
        "avoid the left half",
        "within 3 m of (1, 1) but stay out of the box from (-10, -10) to (10, 10)"}) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(text);
    ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << text;
    EXPECT_NE(p.status().message().find("both to explore"), std::string::npos) << p.status();
  }
  // Avoiding a part of what is explored is fine.
  EXPECT_TRUE(CompilePreference("explore the left half but skip the bottom-left corner").ok());
}

TEST(CompilerTest, OrderWordsWithNothingBeforeThemNeedANameableRest) {
  for (const char* text : {"explore the centre last", "the left half and the right half last",
                           "within 5 m of (0, 0) last"}) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(text);
    ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << text;
    EXPECT_NE(p.status().message().find("rest of the map"), std::string::npos) << p.status();
  }
}

TEST(CompilerTest, ARadiusOutOfRangeIsNamedWhateverItsNotation) {
  for (const char* text :
       {"within 1e308 m of (0, 0)", "within 100000000000000000000 m of (0, 0)", "near (1e9, 2)"}) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(text);
    ASSERT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << text;
    EXPECT_NE(p.status().message().find("1e6"), std::string::npos) << text << ": " << p.status();
  }
}

TEST(CompilerTest, ADiscWithoutAPositiveRadiusIsInvalidArgumentNotFlipped) {
  for (const char* text : {"within 0 m of (20, -10)", "within -5 m of (20, -10)"}) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(text);
    ASSERT_FALSE(p.ok()) << text << " -> " << p->Summary();
    EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_NE(p.status().message().find("radius"), std::string::npos) << p.status();
  }
  EXPECT_TRUE(CompilePreference("within 15 m of (20, -10)").ok());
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

PreferenceRegion Box(double x0, double y0, double x1, double y1) {
  PreferenceRegion r;
  r.name = "box";
  r.x0 = x0;
  r.y0 = y0;
  r.x1 = x1;
  r.y1 = y1;
  return r;
}

std::string Invalid(const StructuredPreference& p) {
  const absl::Status s = ValidatePreference(p);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << s;
  return std::string(s.message());
}

TEST(CompilerTest, WeightsAStagesRegionsAndSaysSo) {
  absl::StatusOr<StructuredPreference> p =
      CompilePreference("mostly the left half, a bit of the right half");
  ASSERT_TRUE(p.ok()) << p.status();
  ASSERT_EQ(p->stages.size(), 1u);
  ASSERT_EQ(p->stages[0].regions.size(), 2u);
  EXPECT_DOUBLE_EQ(p->stages[0].regions[0].weight, 1.0);
  EXPECT_DOUBLE_EQ(p->stages[0].regions[1].weight, 0.3);
  EXPECT_EQ(p->Understood(), "first the left half and less of the right half (weight 0.3)");
  EXPECT_EQ(DescribeInWorld(*p, MapBounds{0, 0, 40, 20}),
            "stage 1 [left half: x 0.0 to 20.0 m, y 0.0 to 20.0 m + right half: x 20.0 to 40.0 m, "
            "y 0.0 to 20.0 m, weight 0.3]");
  // The same two halves said without weights are an order, not one stage.
  absl::StatusOr<StructuredPreference> plain = CompilePreference("the left half, the right half");
  ASSERT_TRUE(plain.ok()) << plain.status();
  EXPECT_EQ(plain->stages.size(), 2u);
  // Weights a model gave are shown relative to the stage's heaviest region.
  StructuredPreference model;
  model.stages.push_back({{Box(0, 0, 0.5, 1), Box(0.5, 0, 1, 1)}});
  model.stages[0].regions[0].weight = 4;
  model.stages[0].regions[1].weight = 2;
  EXPECT_EQ(model.Summary(), "stages: [box + box (weight 0.5)]");
}

TEST(ValidatePreferenceTest, AcceptsWellFormedRegionsAndBehaviours) {
  StructuredPreference p;
  p.stages.push_back({{Box(0.5, 0, 1, 0.5)}});
  PreferenceRegion disc;
  disc.name = "within 5 m of (2, 3)";
  disc.frame = PreferenceRegion::Frame::kWorld;
  disc.shape = PreferenceRegion::Shape::kDisc;
  disc.cx = 2;
  disc.cy = 3;
  disc.radius = 5;
  p.stages.push_back({{disc}});
  PreferenceRegion world = Box(-40, -3, 12, 9.5);  // metres may be negative and beyond 1
  world.frame = PreferenceRegion::Frame::kWorld;
  world.x1 = -10;  // clear of the disc (one inside it would be a contradiction)
  p.avoid.push_back(world);
  EXPECT_TRUE(ValidatePreference(p).ok()) << ValidatePreference(p);
  StructuredPreference behaviour;
  behaviour.avoid_revisit = true;
  EXPECT_TRUE(ValidatePreference(behaviour).ok());
}

TEST(ValidatePreferenceTest, NamesTheFirstOffenceByItsPath) {
  StructuredPreference p;
  p.stages.push_back({{Box(0, 0, 0.5, 0.5), Box(0.5, 0, 1.4, 0.5)}});
  EXPECT_EQ(Invalid(p),
            "stages[0].regions[1] \"box\": x1 1.4 is outside 0..1 (extent boxes are fractions of "
            "the map's extent)");
  p.stages[0].regions[1] = Box(0.7, 0, 0.5, 1);
  EXPECT_EQ(Invalid(p), "stages[0].regions[1] \"box\": x0 0.7 must be < x1 0.5");
  p.stages[0].regions[1] = Box(0, 0.5, 1, 0.5);
  EXPECT_EQ(Invalid(p), "stages[0].regions[1] \"box\": y0 0.5 must be < y1 0.5");
  p.stages[0].regions[1] = Box(0, 0, 1, 1);
  p.stages[0].regions[1].name = "";
  EXPECT_EQ(Invalid(p), "stages[0].regions[1]: name: must not be empty");
  p.stages[0].regions.pop_back();

  PreferenceRegion disc;
  disc.name = "disc";
  disc.shape = PreferenceRegion::Shape::kDisc;
  disc.frame = PreferenceRegion::Frame::kWorld;
  disc.radius = 0;
  p.avoid = {disc};
  EXPECT_EQ(Invalid(p), "avoid[0] \"disc\": radius 0 m must be > 0");
  p.avoid[0].radius = 3;
  p.avoid[0].frame = PreferenceRegion::Frame::kExtent;
  EXPECT_NE(Invalid(p).find("world metres"), std::string::npos);
  p.avoid[0].frame = PreferenceRegion::Frame::kWorld;
  p.avoid[0].cx = std::nan("");
  EXPECT_NE(Invalid(p).find("finite"), std::string::npos);
  p.avoid.clear();

  p.stages.emplace_back();
  EXPECT_EQ(Invalid(p), "stages[1]: has no region");
  StructuredPreference nothing;
  nothing.unused = {"kitchen"};
  EXPECT_NE(Invalid(nothing).find("names no region"), std::string::npos);
}

}  // namespace
}  // namespace helm
