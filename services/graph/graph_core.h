// The graph service's core: per session, the exploration graph (protocol §7–8), the session's
// planner over it, shortest paths and the sparse information graph. No gRPC. Thread-safe.
#ifndef HELM_SERVICES_GRAPH_GRAPH_CORE_H_
#define HELM_SERVICES_GRAPH_GRAPH_CORE_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/scan.h"
#include "common/sequenced.h"
#include "common/session_map.h"
#include "services/graph/exploration_graph.h"
#include "services/graph/planner/planner.h"
#include "services/graph/sparse_graph.h"

namespace helm {

struct PlanResult {
  Point2 target;
  std::vector<Point2> path;  // robot … target
  std::string reason;
  double decision_ms = 0;
};

struct GraphUpdate {
  GraphTotals totals;
  int robot_node = -1;
  double window_x0 = 0;
  double window_y0 = 0;
  int window_width = 0;
  int window_height = 0;
  int window_frontiers = 0;
  int global_frontiers = -1;  // -1 unless asked for (a whole-belief pass per step)
  bool utility_done = false;
  std::optional<PlanResult> plan;  // when the update was asked to plan
};

struct NodeView {
  int id = 0;
  Point2 position;
  int utility = 0;
  bool visited = false;
};

struct EdgeView {
  int a = 0;
  int b = 0;
  double length_m = 0;
  std::vector<int> via;            // sparse graph: pruned nodes between a and b, from a to b
  std::vector<Point2> via_points;  // their positions, metres
};

struct GraphView {
  std::vector<NodeView> nodes;
  std::vector<EdgeView> edges;
  int robot_node = -1;
};

// The whole graph, or the sparse information graph with the robot's node (ids: store indices).
GraphView ViewOf(const ExplorationGraph& graph, bool sparse);

// The planner name of a session whose client decides itself (the mission's llm planner): the
// graph keeps up with the belief and answers queries; Plan is FAILED_PRECONDITION.
inline constexpr char kNoPlanner[] = "none";

class GraphCore {
 public:
  // At most this many graphs, idle ones dropped (SessionMap).
  void SetSessionLimits(const SessionLimits& limits) { sessions_.set_limits(limits); }
  // INVALID_ARGUMENT for an unknown planner (or kNoPlanner); ALREADY_EXISTS if the session has a
  // graph. The compiled planner follows `structured` when given (INVALID_ARGUMENT "structured: …"
  // if ValidatePreference refuses it), else `preference` compiled by the rule-based compiler.
  absl::Status CreateGraph(const std::string& session, const std::string& planner, uint64_t seed,
                           std::optional<Grid> ground_truth, const std::string& preference = "",
                           const StructuredPreference* structured = nullptr);
  // The compiled planner's new preference (its stages start over): `structured` when given, else
  // `text` compiled. INVALID_ARGUMENT for words that name nothing usable or an invalid
  // `structured`; FAILED_PRECONDITION for a session with another planner.
  absl::StatusOr<StructuredPreference> SetPreference(
      const std::string& session, const std::string& text,
      const StructuredPreference* structured = nullptr);
  // One update after the robot arrived at `robot`, optionally followed by the planner's next
  // move. INVALID_ARGUMENT if the robot is outside the belief or the belief's size changed.
  // `sequence` (common/sequenced.h; Update and UpdateDelta number their calls together): a
  // repeat of the last update applied returns its result again, without a second update.
  absl::StatusOr<GraphUpdate> Update(const std::string& session, Grid belief, const Point2& robot,
                                     bool plan = false, bool count_global_frontiers = false,
                                     uint64_t sequence = 0);
  // The same with only the cells that changed since the previous update. FAILED_PRECONDITION
  // before a full update; INVALID_ARGUMENT for an index outside the belief or mismatched values.
  absl::StatusOr<GraphUpdate> UpdateDelta(const std::string& session, const BeliefDelta& delta,
                                          const Point2& robot, bool plan = false,
                                          bool count_global_frontiers = false,
                                          uint64_t sequence = 0);
  // FAILED_PRECONDITION before the first Update.
  absl::StatusOr<PlanResult> Plan(const std::string& session);
  absl::StatusOr<GraphView> Graph(const std::string& session, bool sparse);
  // NOT_FOUND if `from` or `to` is not a node; FAILED_PRECONDITION if they are not connected.
  absl::StatusOr<std::pair<std::vector<Point2>, double>> ShortestPath(const std::string& session,
                                                                      const Point2& from,
                                                                      const Point2& to);
  bool DropGraph(const std::string& session);

 private:
  struct Session {
    ExplorationGraph graph;
    std::unique_ptr<PlannerInterface> planner;  // null: the client decides ("none")
    std::optional<Grid> ground_truth;
    Grid belief;
    Point2 robot;
    int updates = 0;
    int step = 0;
    LastSequenced<GraphUpdate> last_update;
  };
  absl::StatusOr<GraphUpdate> UpdateLocked(Session& s, const Point2& robot, bool plan,
                                           bool count_global_frontiers);
  absl::StatusOr<PlanResult> PlanLocked(Session& s);
  SessionMap<Session> sessions_{"graph", "GraphService.CreateGraph"};
};

}  // namespace helm

#endif  // HELM_SERVICES_GRAPH_GRAPH_CORE_H_
