#include "services/simulation/simulation_core.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/image.h"
#include "gtest/gtest.h"

namespace helm {
namespace {

WorldSpec Dungeon(uint64_t seed) {
  WorldSpec w;
  w.seed = seed;
  return w;
}

// A free straight line of `n` lattice nodes from the start along +x or +y, whichever is longer.
std::vector<Point2> StraightPath(const Grid& gt, double step) {
  std::vector<Point2> best;
  for (int axis = 0; axis < 2; ++axis) {
    for (int sign : {-1, 1}) {
      std::vector<Point2> path;
      for (int k = 1; k <= 4; ++k) {
        const Point2 p = axis == 0 ? Point2{sign * k * step, 0} : Point2{0, sign * k * step};
        const Cell c = gt.CellOf(p);
        bool clear = gt.Contains(c.c, c.r);
        // every cell on the straight segment must be free
        for (double t = 0; clear && t <= 1.0; t += 0.05) {
          const Point2 q =
              axis == 0 ? Point2{sign * k * step * t, 0} : Point2{0, sign * k * step * t};
          const Cell cq = gt.CellOf(q);
          clear = gt.Contains(cq.c, cq.r) && gt.at(cq.c, cq.r) == kFree;
        }
        if (!clear) break;
        path.push_back(p);
      }
      if (path.size() > best.size()) best = path;
    }
  }
  return best;
}

TEST(SimulationCoreTest, GraphJumpSensesOnceOnArrival) {
  SimulationCore core;
  ASSERT_TRUE(core.CreateWorld("s", Dungeon(3), MotionMode::kGraphJump).ok());
  const std::vector<Point2> line = StraightPath(*core.GroundTruth("s"), 4.0);
  ASSERT_GE(line.size(), 2u);
  absl::StatusOr<FollowResult> r = core.Follow("s", {line[0], line[1]});
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(r->scans.size(), 1u);
  EXPECT_EQ(r->pose, line[1]);
  EXPECT_DOUBLE_EQ(r->travel_distance, Distance({0, 0}, line[1]));  // a straight jump
  EXPECT_EQ(r->mission_time_s, 0.0);
}

TEST(SimulationCoreTest, ContinuousMotionDrivesAtTopSpeedAndSensesEveryHalfSecond) {
  SimulationCore core;
  ASSERT_TRUE(core.CreateWorld("c", Dungeon(3), MotionMode::kContinuous).ok());
  const std::vector<Point2> line = StraightPath(*core.GroundTruth("c"), 4.0);
  ASSERT_GE(line.size(), 2u);
  const Point2 goal = line[1];  // 8 m straight: 4 s at 2 m/s
  const double heading = std::atan2(goal.y, goal.x);
  absl::StatusOr<FollowResult> r = core.Follow("c", {goal});
  ASSERT_TRUE(r.ok()) << r.status();
  const double turn_s = std::fabs(heading) / (M_PI / 2);  // from heading 0 at 90°/s
  EXPECT_NEAR(r->mission_time_s, turn_s + 8.0 / 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(r->travel_distance, 8.0);
  // Scans at 0.5, 1.0, …, 3.5 s of driving plus one on arrival.
  EXPECT_EQ(r->scans.size(), 8u);
  EXPECT_EQ(r->pose, goal);
  absl::StatusOr<Coverage> cov = core.GetCoverage("c");
  ASSERT_TRUE(cov.ok());
  EXPECT_GT(cov->free_cells_seen, 0);
  EXPECT_LE(cov->explored_ratio, 1.0);
}

TEST(SimulationCoreTest, ANumberedMoveSentTwiceMovesOnce) {
  // Continuous motion drives from wherever the robot is: a move applied twice would drive back to
  // the path's first point and out again. Sent again with its number, the move is answered from
  // the first try.
  SimulationCore core;
  ASSERT_TRUE(core.CreateWorld("c", Dungeon(3), MotionMode::kContinuous).ok());
  const std::vector<Point2> line = StraightPath(*core.GroundTruth("c"), 4.0);
  ASSERT_GE(line.size(), 2u);
  const std::vector<Point2> path = {{0, 0}, line[1]};
  absl::StatusOr<FollowResult> first = core.Follow("c", path, 1);
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<FollowResult> again = core.Follow("c", path, 1);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->travel_distance, first->travel_distance);
  EXPECT_EQ(again->mission_time_s, first->mission_time_s);
  EXPECT_EQ(again->scans.size(), first->scans.size());
  EXPECT_EQ(again->pose, line[1]);
  // The number decides: 1 again is the repeat of move 1, whatever its path.
  absl::StatusOr<FollowResult> repeat = core.Follow("c", {line[1], {0, 0}}, 1);
  ASSERT_TRUE(repeat.ok()) << repeat.status();
  EXPECT_EQ(repeat->pose, line[1]);
  // The next number moves; an older one is a stale retry.
  absl::StatusOr<FollowResult> back = core.Follow("c", {line[1], {0, 0}}, 2);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->pose, (Point2{0, 0}));
  EXPECT_DOUBLE_EQ(back->travel_distance, 2 * first->travel_distance);
  EXPECT_EQ(core.Follow("c", path, 1).status().code(), absl::StatusCode::kFailedPrecondition);
  // Unnumbered moves (0) are applied every time: there the robot does drive back and out.
  absl::StatusOr<FollowResult> u1 = core.Follow("c", path, 0);
  absl::StatusOr<FollowResult> u2 = core.Follow("c", path, 0);
  ASSERT_TRUE(u1.ok() && u2.ok());
  EXPECT_GT(u2->travel_distance, u1->travel_distance);
}

TEST(SimulationCoreTest, RejectsBadInput) {
  SimulationCore core;
  EXPECT_EQ(core.CreateWorld("x", {}, MotionMode::kGraphJump).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(core.Sense("x").status().code(), absl::StatusCode::kNotFound);
  ASSERT_TRUE(core.CreateWorld("x", Dungeon(1), MotionMode::kGraphJump).ok());
  EXPECT_EQ(core.CreateWorld("x", Dungeon(1), MotionMode::kGraphJump).status().code(),
            absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(core.Follow("x", {}).status().code(), absl::StatusCode::kInvalidArgument);
  absl::StatusOr<FollowResult> into_wall = core.Follow("x", {{NAN, 0}});
  EXPECT_EQ(into_wall.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(*core.Pose("x"), (Point2{0, 0}));  // nothing moved
  EXPECT_TRUE(core.DropWorld("x"));
  EXPECT_FALSE(core.DropWorld("x"));
}

// A 60 × 60 px DARE map: one free room with the start marker.
void WriteRoomMap(const std::filesystem::path& path) {
  GrayImage image{60, 60, std::vector<uint8_t>(60 * 60, kDareWall)};
  for (int y = 10; y < 50; ++y) {
    for (int x = 10; x < 50; ++x)
      image.pixels[y * 60 + x] =
          y >= 14 && y < 39 && x >= 14 && x < 39 ? kDareStartMarker : kDareFree;
  }
  ASSERT_TRUE(WriteGrayPng(path.string(), image).ok());
}

TEST(SimulationCoreTest, MapsOnlyReadsMapsInsideTheMapsFolderOnly) {
  namespace fs = std::filesystem;
  const fs::path root = fs::path(::testing::TempDir()) / "simulation_core_maps_only";
  fs::remove_all(root);
  fs::create_directories(root / "maps" / "dare_train");
  WriteRoomMap(root / "maps" / "1.png");
  WriteRoomMap(root / "maps" / "dare_train" / "2.png");
  WriteRoomMap(root / "outside.png");
  fs::create_symlink(root / "outside.png", root / "maps" / "link.png");
  auto load = [](SimulationCore& core, const std::string& path) {
    WorldSpec w;
    w.map_path = path;
    absl::StatusOr<WorldSummary> s = core.CreateWorld(path, w, MotionMode::kGraphJump);
    return s.status();
  };
  SimulationCore open({.maps_dir = (root / "maps").string(), .robot = {}});
  EXPECT_TRUE(load(open, "../outside.png").ok()) << "without maps_only any path is read";
  EXPECT_TRUE(load(open, (root / "outside.png").string()).ok());

  SimulationCore only({.maps_dir = (root / "maps").string(), .robot = {}, .maps_only = true});
  for (const std::string& inside :
       std::vector<std::string>{"1.png", "dare_train/2.png", "./dare_train/../1.png",
                                (root / "maps" / "1.png").string()}) {
    EXPECT_TRUE(load(only, inside).ok()) << inside << ": " << load(only, inside);
  }
  for (const std::string& outside :
       std::vector<std::string>{"../outside.png", (root / "outside.png").string(), "link.png",
                                "dare_train/../../outside.png", "/etc/hostname", ".", ""}) {
    const absl::Status s = load(only, outside);
    if (outside.empty()) {  // no map at all: the usual error
      EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
      continue;
    }
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument) << outside << ": " << s;
    EXPECT_NE(s.message().find("outside the simulation's maps folder (maps_only)"),
              std::string::npos)
        << s;
    EXPECT_EQ(s.message().find(root.string() + "/maps'"), std::string::npos)
        << "the folder's own place is not told: " << s;
  }
  // A missing file inside is the usual NOT_FOUND; one that would be outside is refused first.
  EXPECT_EQ(load(only, "nope.png").code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(load(only, "../nope.png").code(), absl::StatusCode::kInvalidArgument);
  fs::remove_all(root);
}

}  // namespace
}  // namespace helm
