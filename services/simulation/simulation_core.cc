#include "services/simulation/simulation_core.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/utf8.h"
#include "services/simulation/lidar.h"

namespace helm {
namespace {

double WrapAngle(double a) {
  while (a > M_PI) a -= 2 * M_PI;
  while (a < -M_PI) a += 2 * M_PI;
  return a;
}

}  // namespace

SimulationCore::SimulationCore(SimulationOptions options) : options_(std::move(options)) {}

absl::Status SimulationCore::InsideMapsDir(const std::filesystem::path& p,
                                           const std::string& given) const {
  // Where the path really leads (links and ".." resolved; a missing file is resolved as far as it
  // exists), against the folder's real place.
  std::error_code ec;
  const std::filesystem::path dir = std::filesystem::canonical(options_.maps_dir, ec);
  if (ec) {
    return absl::FailedPreconditionError(
        "the simulation's maps folder (maps_dir) cannot be read; no map can be loaded");
  }
  const std::filesystem::path real = std::filesystem::weakly_canonical(p, ec);
  const auto [end, _] = std::mismatch(dir.begin(), dir.end(), real.begin(), real.end());
  if (ec || end != dir.end() || real == dir) {
    return absl::InvalidArgumentError(
        absl::StrCat("'", Utf8Prefix(given, 200),
                     "' is outside the simulation's maps folder (maps_only): give a map "
                     "file's path inside it, such as '1.png' or 'dare_train/1.png'"));
  }
  return absl::OkStatus();
}

absl::Status CheckMapPath(const std::string& path, const char* field) {
  constexpr size_t kMaxPathBytes = 4096;
  if (path.size() > kMaxPathBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": ", path.size(), " bytes; at most ", kMaxPathBytes));
  }
  if (const size_t nul = path.find('\0'); nul != std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": a NUL byte at byte ", nul, " (after '",
                                                   Utf8Abbrev(path.substr(0, nul)), "')"));
  }
  return absl::OkStatus();
}

absl::StatusOr<WorldSummary> SimulationCore::CreateWorld(const std::string& session,
                                                         const WorldSpec& spec, MotionMode motion) {
  absl::StatusOr<World> world;
  if (spec.seed.has_value()) {
    world = GenerateWorld(*spec.seed);
  } else if (!spec.map_path.empty()) {
    if (absl::Status s = CheckMapPath(spec.map_path); !s.ok()) return s;
    std::filesystem::path p(spec.map_path);
    if (p.is_relative() && !options_.maps_dir.empty())
      p = std::filesystem::path(options_.maps_dir) / p;
    if (options_.maps_only) {
      if (absl::Status inside = InsideMapsDir(p, spec.map_path); !inside.ok()) return inside;
    }
    world = LoadDareMap(p.string());
  } else {
    return absl::InvalidArgumentError("world: give a map_path or a generator_seed");
  }
  if (!world.ok()) return world.status();
  Session s;
  s.world = std::move(*world);
  s.motion = motion;
  s.pose = s.world.start();
  s.seen.assign(s.world.ground_truth.cells().size(), 0);
  WorldSummary out;
  out.name = s.world.name;
  out.width = s.world.ground_truth.width();
  out.height = s.world.ground_truth.height();
  out.origin_x = s.world.ground_truth.origin_x();
  out.origin_y = s.world.ground_truth.origin_y();
  out.free_cells = s.world.free_cells;
  out.start = s.pose;
  out.motion = motion;
  if (absl::Status st = sessions_.Insert(session, std::move(s)); !st.ok()) return st;
  return out;
}

Scan SimulationCore::SenseLocked(Session& s, const Point2& at) {
  Scan scan = CastScan(s.world.ground_truth, s.world.ground_truth.CellOf(at));
  const int w = s.world.ground_truth.width();
  for (size_t i = 0; i < scan.cells.size(); ++i) {
    const size_t idx = static_cast<size_t>(scan.cells[i].r) * w + scan.cells[i].c;
    if (!s.seen[idx]) {
      s.seen[idx] = 1;
      if (scan.values[i] == kFree) ++s.free_seen;
    }
  }
  return scan;
}

absl::StatusOr<SenseResult> SimulationCore::Sense(const std::string& session) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  Session& s = (*entry)->value;
  return SenseResult{SenseLocked(s, s.pose), s.pose, s.world.ground_truth.width()};
}

absl::StatusOr<FollowResult> SimulationCore::Follow(const std::string& session,
                                                    const std::vector<Point2>& path,
                                                    uint64_t sequence) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  Session& s = (*entry)->value;
  if (auto repeat = s.last_follow.Repeat(sequence, "follow")) return *repeat;
  if (path.empty()) return absl::InvalidArgumentError("path: must hold at least one waypoint");
  if (path.size() > kMaxFollowWaypoints) {
    return absl::InvalidArgumentError(absl::StrCat("path: ", path.size(), " waypoints; at most ",
                                                   kMaxFollowWaypoints,
                                                   " a call (send a longer path in parts)"));
  }
  const Grid& gt = s.world.ground_truth;
  for (size_t i = 0; i < path.size(); ++i) {
    const Cell c = gt.CellOf(path[i]);
    if (!std::isfinite(path[i].x) || !std::isfinite(path[i].y) || !gt.Contains(c.c, c.r) ||
        gt.at(c.c, c.r) != kFree) {
      return absl::InvalidArgumentError(absl::StrCat("path[", i, "] (", path[i].x, ", ", path[i].y,
                                                     ") is not a free cell of '", s.world.name,
                                                     "'"));
    }
  }
  if (s.motion == MotionMode::kContinuous) {
    // A scan every sense period of driving: bounded, so that a short request cannot ask for a
    // reply of hundreds of megabytes (a 4 MB request holds 600,000 waypoints).
    const RobotModel& m = options_.robot;
    double length = 0;
    Point2 at = s.pose;
    for (const Point2& wp : path) {
      length += Distance(at, wp);
      at = wp;
    }
    const double scans = std::floor(length / m.max_speed_mps / m.sense_period_s) + 1;
    if (scans > kMaxFollowScans) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "path: %.1f m of driving takes %.0f scans (one every %.1f m); at most %d a call (send a "
          "longer path in parts)",
          length, scans, m.max_speed_mps * m.sense_period_s, kMaxFollowScans));
    }
  }
  FollowResult out;
  out.grid_width = gt.width();
  if (s.motion == MotionMode::kGraphJump) {
    // The protocol: a straight jump to the last waypoint, one scan on arrival.
    s.travel += Distance(s.pose, path.back());
    s.pose = path.back();
    out.scans.push_back(SenseLocked(s, s.pose));
  } else {
    const RobotModel& m = options_.robot;
    double until_scan = m.sense_period_s;  // driving time left until the next scan
    for (const Point2& wp : path) {
      const double len = Distance(s.pose, wp);
      if (len <= 1e-9) continue;
      // Turn in place at the bounded rate, then drive straight at the top speed.
      const double heading = std::atan2(wp.y - s.pose.y, wp.x - s.pose.x);
      s.time_s += std::fabs(WrapAngle(heading - s.heading)) / m.max_turn_rate_radps;
      s.heading = heading;
      const double drive_s = len / m.max_speed_mps;
      double t = 0;
      while (t + until_scan < drive_s) {
        t += until_scan;
        until_scan = m.sense_period_s;
        const double f = t / drive_s;
        out.scans.push_back(
            SenseLocked(s, {s.pose.x + f * (wp.x - s.pose.x), s.pose.y + f * (wp.y - s.pose.y)}));
      }
      until_scan -= drive_s - t;
      s.time_s += drive_s;
      s.travel += len;
      s.pose = wp;
    }
    out.scans.push_back(SenseLocked(s, s.pose));  // always on arrival
  }
  out.pose = s.pose;
  out.travel_distance = s.travel;
  out.mission_time_s = s.time_s;
  s.last_follow.Record(sequence, out);
  return out;
}

absl::StatusOr<Grid> SimulationCore::GroundTruth(const std::string& session) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  return (*entry)->value.world.ground_truth;
}

absl::StatusOr<Point2> SimulationCore::Pose(const std::string& session) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  return (*entry)->value.pose;
}

absl::StatusOr<Coverage> SimulationCore::GetCoverage(const std::string& session) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  const Session& s = (*entry)->value;
  Coverage c;
  c.free_cells_seen = s.free_seen;
  c.free_cells = s.world.free_cells;
  c.explored_ratio = c.free_cells > 0 ? static_cast<double>(c.free_cells_seen) / c.free_cells : 0;
  return c;
}

bool SimulationCore::DropWorld(const std::string& session) { return sessions_.Erase(session); }

}  // namespace helm
