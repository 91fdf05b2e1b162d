// The simulation service's core: worlds per session, the robot model and the LiDAR. No gRPC.
#ifndef HELM_SERVICES_SIMULATION_SIMULATION_CORE_H_
#define HELM_SERVICES_SIMULATION_SIMULATION_CORE_H_

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/grid.h"
#include "common/scan.h"
#include "common/sequenced.h"
#include "common/session_map.h"
#include "services/simulation/world.h"

namespace helm {

enum class MotionMode {
  kGraphJump,   // the benchmark: jump along one edge, sense on arrival
  kContinuous,  // drive at ≤ max speed with a bounded turn rate, sense every sense period
};

struct RobotModel {
  double max_speed_mps = 2.0;
  double max_turn_rate_radps = 1.5707963267948966;  // 90°/s, turning in place
  double sense_period_s = 0.5;                      // continuous mode
};

// A world comes from a map file or the generator.
struct WorldSpec {
  std::string map_path;  // absolute, or relative to SimulationOptions::maps_dir (see maps_only)
  std::optional<uint64_t> seed;  // set for a generated dungeon
};

struct SimulationOptions {
  std::string maps_dir;  // base for relative map paths; empty = the working directory
  RobotModel robot;
  // Read map files inside maps_dir only (a path that leads out of it, by "..", an absolute path
  // or a symbolic link, is INVALID_ARGUMENT): for a service others can reach. Needs maps_dir.
  bool maps_only = false;
};

struct WorldSummary {
  std::string name;
  int width = 0;
  int height = 0;
  double origin_x = 0;
  double origin_y = 0;
  int free_cells = 0;
  Point2 start;
  MotionMode motion = MotionMode::kGraphJump;
};

struct SenseResult {
  Scan scan;
  Point2 pose;
  int grid_width = 0;  // cells; scans index cells as row * grid_width + col on the wire
};

struct FollowResult {
  int grid_width = 0;
  Point2 pose;
  double travel_distance = 0;  // metres since the start
  double mission_time_s = 0;   // seconds of driving since the start (0 in jump mode)
  std::vector<Scan> scans;
};

struct Coverage {
  int free_cells_seen = 0;
  int free_cells = 0;
  double explored_ratio = 0;
};

// The most waypoints one Follow takes, and (continuous mode) the most scans its driving may take:
// 128 scans, 127 m at the default 2 m/s and a scan every 0.5 s — a mission's move is one hop of
// the graph (at most about 12 m), and 128 scans with rays are about 3 MB, under the 4 MB a gRPC
// client receives by default.
inline constexpr size_t kMaxFollowWaypoints = 4096;
inline constexpr int kMaxFollowScans = 128;

// A map path as a caller gives it: INVALID_ARGUMENT, naming `field`, for one with a NUL byte (the
// file system would read only what comes before it, and the rest would still name the world) or
// longer than 4,096 bytes (PATH_MAX).
absl::Status CheckMapPath(const std::string& path, const char* field = "world.map_path");

class SimulationCore {
 public:
  explicit SimulationCore(SimulationOptions options = {});
  // At most this many worlds, idle ones dropped (SessionMap).
  void SetSessionLimits(const SessionLimits& limits) { sessions_.set_limits(limits); }

  // INVALID_ARGUMENT (bad map: the message names the file and the problem; neither a path nor a
  // seed), NOT_FOUND (no such map file), ALREADY_EXISTS (session has a world).
  absl::StatusOr<WorldSummary> CreateWorld(const std::string& session, const WorldSpec& spec,
                                           MotionMode motion);
  // A scan at the robot's pose.
  absl::StatusOr<SenseResult> Sense(const std::string& session);
  // Moves along `path` (see simulation.proto). INVALID_ARGUMENT naming the waypoint if one is
  // outside the map or not free; nothing moves then. `sequence` (common/sequenced.h): a repeat
  // of the last move applied returns its result again; the robot does not move twice.
  absl::StatusOr<FollowResult> Follow(const std::string& session, const std::vector<Point2>& path,
                                      uint64_t sequence = 0);
  absl::StatusOr<Grid> GroundTruth(const std::string& session);
  absl::StatusOr<Point2> Pose(const std::string& session);
  absl::StatusOr<Coverage> GetCoverage(const std::string& session);
  bool DropWorld(const std::string& session);

 private:
  struct Session {
    World world;
    MotionMode motion = MotionMode::kGraphJump;
    Point2 pose;
    double heading = 0;  // radians, continuous mode
    double travel = 0;
    double time_s = 0;
    std::vector<uint8_t> seen;  // ground-truth cells ever scanned
    int free_seen = 0;
    LastSequenced<FollowResult> last_follow;
  };
  Scan SenseLocked(Session& s, const Point2& at);
  // maps_only: OK if `p` (the path `given`, joined to maps_dir) leads to a file inside maps_dir.
  absl::Status InsideMapsDir(const std::filesystem::path& p, const std::string& given) const;

  SimulationOptions options_;
  SessionMap<Session> sessions_{"world", "SimulationService.CreateWorld"};
};

}  // namespace helm

#endif  // HELM_SERVICES_SIMULATION_SIMULATION_CORE_H_
