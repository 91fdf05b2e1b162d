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
  // A 21 x 11 all-free map, x from 0 to 8 m: the left half is x <= 4 m.
  Grid gt(21, 11, kFree);
  absl::StatusOr<StructuredPreference> p = CompilePreference("the left half, then the right half");
  ASSERT_TRUE(p.ok());
  bench::PreferenceMeter meter(*p, gt);
  Grid belief(21, 11, kUnknown);
  auto see_left = [&](int upto_col) {
    for (int r = 0; r < 11; ++r) {
      for (int c = 0; c <= upto_col; ++c) belief.set(c, r, kFree);
    }
  };
  meter.OnStep(belief, {6, 2}, 0);  // starts in the right half: not an entry
  see_left(5);
  meter.OnStep(belief, {2, 2}, 5);  // into the left half, half of it seen
  see_left(10);
  meter.OnStep(belief, {1, 2}, 7);   // all of it seen
  meter.OnStep(belief, {6, 2}, 12);  // first entry into the right half
  meter.OnStep(belief, {2, 2}, 17);  // back into the left half: a re-entry
  meter.OnStep(belief, {7, 2}, 22);
  const bench::PreferenceFigures& f = meter.figures();
  EXPECT_DOUBLE_EQ(f.initial_coverage, 0.0);
  ASSERT_TRUE(f.d95.has_value());
  EXPECT_DOUBLE_EQ(*f.d95, 7);
  ASSERT_TRUE(f.stage1_at_entry.has_value());
  EXPECT_DOUBLE_EQ(*f.stage1_at_entry, 1.0);
  EXPECT_EQ(f.reentries, 1);
  EXPECT_EQ(f.curve.size(), 6u);
}

}  // namespace
}  // namespace helm
