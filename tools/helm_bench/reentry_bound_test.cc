// ReentryLowerBound: the fewest re-entries into stage 1 any planner could make, on small maps built
// for it, and on real maps never more than the compiled planner made.
#include "tools/helm_bench/reentry_bound.h"

#include <string>

#include "common/testing/shared_data.h"
#include "gtest/gtest.h"
#include "services/graph/planner/planner.h"
#include "services/mission/episode.h"
#include "services/simulation/world.h"
#include "tools/helm_bench/preference_meter.h"

namespace helm {
namespace {

// A 96 m x 40 m map, world x from -8 to 88 and y from -20 to 20 (the start, (0, 0), is a lattice
// node; the halves meet at x = 40), all walls except the rectangles freed with Free().
class Map {
 public:
  Map() : gt_(241, 101, kOccupied, -8.0, -20.0) {}
  // Frees the cells whose centres lie in [x0, x1) x [y0, y1) (world metres).
  Map& Free(double x0, double x1, double y0, double y1) {
    for (int r = 0; r < gt_.height(); ++r) {
      for (int c = 0; c < gt_.width(); ++c) {
        const Point2 p = gt_.WorldOf(c, r);
        if (p.x >= x0 && p.x < x1 && p.y >= y0 && p.y < y1) gt_.set(c, r, kFree);
      }
    }
    return *this;
  }
  const Grid& grid() const { return gt_; }

 private:
  Grid gt_;
};

StructuredPreference Compile(const std::string& text) {
  absl::StatusOr<StructuredPreference> p = CompilePreference(text);
  EXPECT_TRUE(p.ok()) << p.status();
  return p.ok() ? *p : StructuredPreference{};
}

const char kLeftThenRight[] = "the left half first, then the right half";

TEST(ReentryBoundTest, NoneAreForcedWhereEachHalfIsOnePart) {
  Map m;
  m.Free(-8, 88, -20, 20);
  const std::optional<bench::ReentryBound> b =
      bench::ReentryLowerBound(Compile(kLeftThenRight), m.grid(), {0, 0});
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->bound, 0);
  EXPECT_EQ(b->stage1_parts, 1);
  EXPECT_EQ(b->stage2_parts, 1);
}

TEST(ReentryBoundTest, TwoLargeRoomsOfTheRightHalfJoinedOnlyThroughTheLeftForceOne) {
  // The left half open; the right half two 48 m x 19.6 m rooms, one above y = 0 and one below,
  // with a wall between them. Most of each room is out of the LiDAR's 20 m from any other part.
  Map m;
  m.Free(-8, 40, -20, 20).Free(40, 88, -20, -0.2).Free(40, 88, 0.2, 20);
  const std::optional<bench::ReentryBound> b =
      bench::ReentryLowerBound(Compile(kLeftThenRight), m.grid(), {0, 0});
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->stage1_parts, 1);
  EXPECT_EQ(b->stage2_parts, 2);
  EXPECT_EQ(b->bound, 1);

  // The other way round the start (in the left half, now stage 2) is in the one part of stage 2,
  // and stage 1's two rooms each need a visit: the second one is a re-entry.
  const std::optional<bench::ReentryBound> swapped = bench::ReentryLowerBound(
      Compile("the right half first, then the left half"), m.grid(), {0, 0});
  ASSERT_TRUE(swapped.has_value());
  EXPECT_EQ(swapped->stage1_parts, 2);
  EXPECT_EQ(swapped->stage2_parts, 1);
  EXPECT_EQ(swapped->bound, 1);
}

TEST(ReentryBoundTest, APartSmallEnoughToLeaveUnseenNeedNotBeVisited) {
  // As above, but the upper room is a 4 m x 4 m cubby (about 100 free cells, under the 250 the
  // coverage test leaves unknown): the robot may finish without entering it.
  Map m;
  m.Free(-8, 40, -20, 20).Free(40, 88, -20, -0.2).Free(40, 44.2, 0.2, 4.2);
  const std::optional<bench::ReentryBound> b =
      bench::ReentryLowerBound(Compile(kLeftThenRight), m.grid(), {0, 0});
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->stage2_parts, 2);
  EXPECT_EQ(b->bound, 0);
}

TEST(ReentryBoundTest, AppliesOnlyWhereTheFirstTwoStagesHoldEveryNode) {
  Map m;
  m.Free(-8, 88, -20, 20);
  EXPECT_FALSE(bench::ReentryLowerBound(Compile("the bottom-left corner first"), m.grid(), {0, 0}))
      << "one stage: no re-entries to bound";
  EXPECT_FALSE(bench::ReentryLowerBound(
      Compile("the bottom-left corner first, then the top-right corner"), m.grid(), {0, 0}))
      << "nodes outside both stages: a move between parts may go round them";
  EXPECT_FALSE(bench::ReentryLowerBound(Compile(kLeftThenRight), m.grid(), {1.0, 1.0}))
      << "the start is not a lattice node";
}

// A weighted stage is measured by its heaviest regions: "mostly the left half, a bit of the right
// half" covers the left half as "the left half" does, step for step.
TEST(PreferenceMeterTest, MeasuresAWeightedStageByItsHeaviestRegions) {
  Map m;
  m.Free(-6, 86, -4, 4);  // one corridor across both halves
  bench::PreferenceMeter weighted(Compile("mostly the left half, a bit of the right half"),
                                  m.grid());
  bench::PreferenceMeter left(Compile("the left half"), m.grid());
  Grid belief(m.grid().width(), m.grid().height(), kUnknown, -8.0, -20.0);
  for (int step = 0; step < 4; ++step) {
    // Reveal the corridor from the left, 20 m at a time.
    for (int r = 0; r < belief.height(); ++r) {
      for (int c = 0; c < belief.width(); ++c) {
        if (belief.WorldOf(c, r).x < -6 + 20 * (step + 1)) belief.set(c, r, m.grid().at(c, r));
      }
    }
    const Point2 robot{-4.0 + 20 * step, 0};
    weighted.OnStep(belief, robot, 20.0 * step);
    left.OnStep(belief, robot, 20.0 * step);
  }
  EXPECT_EQ(weighted.figures().curve, left.figures().curve);
  ASSERT_TRUE(weighted.figures().d95.has_value());
  EXPECT_EQ(weighted.figures().d95, left.figures().d95);
}

// The bound is a bound: on real maps the compiled planner never makes fewer re-entries.
TEST(ReentryBoundTest, NeverAboveWhatThePlannerMakesOnRealMaps) {
  HELM_REQUIRE_SHARED(shared);
  const StructuredPreference pref = Compile(kLeftThenRight);
  int forced = 0;
  for (const char* name : {"1.png", "14.png", "106.png", "11.png", "21.png", "3.png"}) {
    absl::StatusOr<World> world = LoadDareMap((*shared / "maps" / "dare_train" / name).string());
    ASSERT_TRUE(world.ok()) << world.status();
    const std::optional<bench::ReentryBound> b =
        bench::ReentryLowerBound(pref, world->ground_truth, world->start());
    ASSERT_TRUE(b.has_value()) << name;
    auto planner = CreatePlanner(
        "compiled", {.seed = 1, .preference = std::make_shared<const StructuredPreference>(pref)});
    ASSERT_TRUE(planner.ok());
    bench::PreferenceMeter meter(pref, world->ground_truth);
    EpisodeOptions o;
    o.on_step = [&](const Grid& g, const Point2& p, double d) { meter.OnStep(g, p, d); };
    absl::StatusOr<EpisodeResult> r = RunEpisode(*world, **planner, o);
    ASSERT_TRUE(r.ok()) << r.status();
    ASSERT_TRUE(r->coverage_done.has_value()) << name;
    EXPECT_LE(b->bound, meter.figures().reentries) << name;
    forced += b->bound > 0;
  }
  EXPECT_GT(forced, 0) << "some of these maps force a re-entry";
}

}  // namespace
}  // namespace helm
