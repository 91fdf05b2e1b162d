// The compiled planner, and the llm planner with the local reasoner: a corner preference brings
// the corner's coverage forward.
#include "gtest/gtest.h"
#include "services/graph/planner/planner.h"
#include "services/mission/episode.h"
#include "services/mission/llm_planner.h"
#include "services/simulation/world.h"
#include "tools/helm_bench/preference_meter.h"

namespace helm {
namespace {

// D95 of the preference's stage 1 on generated dungeon `seed` with `planner`.
double D95(uint64_t seed, const StructuredPreference& pref, PlannerInterface& planner) {
  absl::StatusOr<World> world = GenerateWorld(seed);
  EXPECT_TRUE(world.ok());
  bench::PreferenceMeter meter(pref, world->ground_truth);
  EpisodeOptions o;
  o.stop_on_coverage = true;
  o.on_step = [&](const Grid& b, const Point2& p, double d) { meter.OnStep(b, p, d); };
  absl::StatusOr<EpisodeResult> r = RunEpisode(*world, planner, o);
  EXPECT_TRUE(r.ok()) << r.status();
  EXPECT_TRUE(r->coverage_done.has_value());
  return meter.figures().d95.value_or(1e9);
}

// The compiled planner, with or without the preference.
double D95(uint64_t seed, const StructuredPreference& pref, bool with) {
  auto planner = CreatePlanner(
      "compiled",
      {.seed = 1,
       .preference = with ? std::make_shared<const StructuredPreference>(pref) : nullptr});
  EXPECT_TRUE(planner.ok());
  return D95(seed, pref, **planner);
}

TEST(CompiledPlannerTest, ACornerPreferenceCoversTheCornerSooner) {
  for (const char* text : {"the bottom-left corner first", "the top-right corner first"}) {
    absl::StatusOr<StructuredPreference> pref = CompilePreference(text);
    ASSERT_TRUE(pref.ok());
    double with_sum = 0, without_sum = 0;
    for (uint64_t seed : {1, 2, 3, 4}) {
      with_sum += D95(seed, *pref, true);
      without_sum += D95(seed, *pref, false);
    }
    EXPECT_LT(with_sum, 0.8 * without_sum) << text;
  }
}

// The share of the trajectory's positions (after the start) inside `region`, over the first
// `moves` moves of an episode on generated dungeon `seed`.
double ShareInside(uint64_t seed, const std::string& text, const PreferenceRegion& region,
                   int moves) {
  absl::StatusOr<World> world = GenerateWorld(seed);
  EXPECT_TRUE(world.ok());
  std::shared_ptr<const StructuredPreference> pref;
  if (!text.empty()) {
    absl::StatusOr<StructuredPreference> p = CompilePreference(text);
    EXPECT_TRUE(p.ok()) << p.status();
    pref = std::make_shared<const StructuredPreference>(*p);
  }
  auto planner = CreatePlanner("compiled", {.seed = 1, .preference = pref});
  EXPECT_TRUE(planner.ok());
  absl::StatusOr<EpisodeResult> r =
      RunEpisode(*world, **planner, {.max_moves = moves, .stop_on_coverage = true});
  EXPECT_TRUE(r.ok()) << r.status();
  const MapBounds b = BoundsOf(world->ground_truth);
  int inside = 0;
  for (size_t i = 1; i < r->trajectory.size(); ++i) {
    inside += RegionContains(region, b, r->trajectory[i]);
  }
  return r->trajectory.size() > 1 ? static_cast<double>(inside) / (r->trajectory.size() - 1) : 0;
}

TEST(CompiledPlannerTest, AnAvoidedRegionIsEnteredLess) {
  absl::StatusOr<StructuredPreference> avoid = CompilePreference("avoid the east side");
  ASSERT_TRUE(avoid.ok());
  ASSERT_EQ(avoid->avoid.size(), 1u);
  double with = 0, without = 0;
  for (uint64_t seed : {1, 2, 3, 4}) {
    with += ShareInside(seed, "avoid the east side", avoid->avoid[0], 60);
    without += ShareInside(seed, "", avoid->avoid[0], 60);
  }
  EXPECT_LT(with, 0.7 * without) << "share of the first 60 moves spent in the east half";
}

TEST(CompiledPlannerTest, TheLeftHalfFirstKeepsTheRobotInTheLeftHalfEarlyOn) {
  absl::StatusOr<StructuredPreference> pref =
      CompilePreference("the left half first, then the right half");
  ASSERT_TRUE(pref.ok());
  ASSERT_EQ(pref->stages.size(), 2u);
  const PreferenceRegion& left = pref->stages[0].regions[0];
  double with = 0, without = 0;
  for (uint64_t seed : {1, 2, 3, 4}) {
    with += ShareInside(seed, "the left half first, then the right half", left, 40);
    without += ShareInside(seed, "", left, 40);
  }
  EXPECT_GT(with, 1.3 * without) << "share of the first 40 moves spent in the left half";
}

TEST(LlmPlannerPreferenceTest, TheLocalReasonerCoversACornerSooner) {
  absl::StatusOr<PromptComposer> composer = PromptComposer::FromDirectory(HELM_TEMPLATE_DIR);
  ASSERT_TRUE(composer.ok()) << composer.status();
  auto shared_composer = std::make_shared<const PromptComposer>(std::move(*composer));
  auto gateway = std::make_shared<const LlmGateway>(*LlmGateway::Create("local"));
  for (const char* text : {"the bottom-left corner first", "the top-right corner first"}) {
    absl::StatusOr<StructuredPreference> pref = CompilePreference(text);
    ASSERT_TRUE(pref.ok());
    double with_sum = 0, without_sum = 0;
    for (uint64_t seed : {1, 2, 3, 4, 5, 6, 7, 8}) {  // four were too few to be clear
      LlmPlanner with(shared_composer, gateway, text);
      LlmPlanner without(shared_composer, gateway);
      with_sum += D95(seed, *pref, with);
      without_sum += D95(seed, *pref, without);
    }
    EXPECT_LT(with_sum, 0.8 * without_sum) << text;
  }
}

TEST(CompiledPlannerTest, WithoutAPreferenceItIsGreedy) {
  absl::StatusOr<World> world = GenerateWorld(5);
  ASSERT_TRUE(world.ok());
  auto compiled = CreatePlanner("compiled", {});
  auto greedy = CreatePlanner("greedy", {});
  ASSERT_TRUE(compiled.ok() && greedy.ok());
  absl::StatusOr<EpisodeResult> a = RunEpisode(*world, **compiled, {.stop_on_coverage = true});
  absl::StatusOr<EpisodeResult> b = RunEpisode(*world, **greedy, {.stop_on_coverage = true});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->trajectory, b->trajectory);
}

TEST(PreferenceMeterTest, EntriesAreMovesIntoARegionNotStartsInside) {
  // A 61 x 11 all-free map, x from 0 to 24 m: the left half is x <= 12 m (cols 0-30). With the
  // left half seen, the right half's 330 unknown cells still fail the coverage test (<= 250).
  Grid gt(61, 11, kFree);
  absl::StatusOr<StructuredPreference> p = CompilePreference("the left half, then the right half");
  ASSERT_TRUE(p.ok());
  bench::PreferenceMeter meter(*p, gt);
  Grid belief(61, 11, kUnknown);
  auto see_left = [&](int upto_col) {
    for (int r = 0; r < 11; ++r) {
      for (int c = 0; c <= upto_col; ++c) belief.set(c, r, kFree);
    }
  };
  meter.OnStep(belief, {18, 2}, 0);  // starts in the right half: not an entry
  see_left(15);
  meter.OnStep(belief, {6, 2}, 5);  // into the left half, half of it seen
  see_left(30);
  meter.OnStep(belief, {4, 2}, 7);    // all of it seen
  meter.OnStep(belief, {18, 2}, 12);  // first entry into the right half
  meter.OnStep(belief, {6, 2}, 17);   // back into the left half: a re-entry
  meter.OnStep(belief, {20, 2}, 22);
  const bench::PreferenceFigures& f = meter.figures();
  EXPECT_DOUBLE_EQ(f.initial_coverage, 0.0);
  ASSERT_TRUE(f.d95.has_value());
  EXPECT_DOUBLE_EQ(*f.d95, 7);
  ASSERT_TRUE(f.stage1_at_entry.has_value());
  EXPECT_DOUBLE_EQ(*f.stage1_at_entry, 1.0);
  EXPECT_EQ(f.reentries, 1);
  EXPECT_EQ(f.curve.size(), 6u);
}

TEST(PreferenceMeterTest, AReentryThatUncoversStageOneIsAReturnToExploreIt) {
  // As above: 61 x 11 free, left half cols 0-30 (341 cells), 0.5 % of it is 1.7 cells.
  Grid gt(61, 11, kFree);
  absl::StatusOr<StructuredPreference> p = CompilePreference("the left half, then the right half");
  ASSERT_TRUE(p.ok());
  bench::PreferenceMeter meter(*p, gt);
  Grid belief(61, 11, kUnknown);
  auto see = [&](int c0, int c1) {
    for (int r = 0; r < 11; ++r) {
      for (int c = c0; c <= c1; ++c) belief.set(c, r, kFree);
    }
  };
  see(0, 25);
  meter.OnStep(belief, {4, 2}, 0);
  meter.OnStep(belief, {18, 2}, 5);   // first entry into the right half
  meter.OnStep(belief, {8, 2}, 10);   // back in, nothing new: passing through
  meter.OnStep(belief, {20, 2}, 15);  // out again
  see(26, 30);                        // 55 more cells of the left half
  meter.OnStep(belief, {6, 2}, 20);   // back in and seeing them: exploring
  meter.OnStep(belief, {4, 2}, 22);   // still inside: the same re-entry
  const bench::PreferenceFigures& f = meter.figures();
  EXPECT_EQ(f.reentries, 2);
  EXPECT_EQ(f.exploring_reentries, 1);
}

TEST(PreferenceMeterTest, MovesAfterTheCoverageTestAreNotCounted) {
  // 21 x 11 free cells = 231 ≤ 250 unknown: the coverage test holds from the first step, so the
  // episode is over before any move and nothing after it counts.
  Grid gt(21, 11, kFree);
  absl::StatusOr<StructuredPreference> p = CompilePreference("the left half, then the right half");
  ASSERT_TRUE(p.ok());
  bench::PreferenceMeter meter(*p, gt);
  const Grid belief(21, 11, kUnknown);
  meter.OnStep(belief, {6, 2}, 0);
  meter.OnStep(belief, {2, 2}, 5);
  meter.OnStep(belief, {6, 2}, 10);
  meter.OnStep(belief, {2, 2}, 15);
  EXPECT_FALSE(meter.figures().stage1_at_entry.has_value());
  EXPECT_EQ(meter.figures().reentries, 0);
  EXPECT_EQ(meter.figures().curve.size(), 4u) << "the coverage curve goes on";
}

TEST(PreferenceMeterTest, CountsThePartsEachStageFallsInto) {
  // A 61 x 21 all-free map, x from 0 to 24 m: left half cols 0-30, right half cols 31-60. A wall
  // along row 10 from col 20 to the right edge splits the right half into two parts (each 300
  // cells) but leaves the left half whole; a walled-in 1-cell pocket in the left half (under 2 %
  // of it) does not count.
  Grid gt(61, 21, kFree);
  for (int c = 20; c < 61; ++c) gt.set(c, 10, kOccupied);
  gt.set(1, 0, kOccupied);
  gt.set(0, 1, kOccupied);  // cell (0, 0) is cut off
  absl::StatusOr<StructuredPreference> p = CompilePreference("the left half, then the right half");
  ASSERT_TRUE(p.ok());
  const bench::PreferenceMeter staged(*p, gt);
  EXPECT_EQ(staged.figures().stage1_parts, 1);
  EXPECT_EQ(staged.figures().stage2_parts, 2);

  absl::StatusOr<StructuredPreference> q = CompilePreference("the right half, then the left half");
  ASSERT_TRUE(q.ok());
  const bench::PreferenceMeter swapped(*q, gt);
  EXPECT_EQ(swapped.figures().stage1_parts, 2);
  EXPECT_EQ(swapped.figures().stage2_parts, 1);

  absl::StatusOr<StructuredPreference> corner = CompilePreference("the bottom-left corner first");
  ASSERT_TRUE(corner.ok());
  const bench::PreferenceMeter single(*corner, gt);
  EXPECT_EQ(single.figures().stage1_parts, 0) << "parts are counted for staged preferences";
}

}  // namespace
}  // namespace helm
