#include "services/graph/graph_core.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "services/graph/shortest_path.h"

namespace helm {

namespace {

// `structured` if given and valid, else the text compiled; none for empty text.
absl::StatusOr<std::shared_ptr<const StructuredPreference>> Compiled(
    const std::string& text, const StructuredPreference* structured) {
  if (structured != nullptr) {
    if (absl::Status s = ValidatePreference(*structured); !s.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("structured: ", s.message()));
    }
    auto p = std::make_shared<StructuredPreference>(*structured);
    if (!text.empty()) p->text = text;
    return std::shared_ptr<const StructuredPreference>(std::move(p));
  }
  if (text.empty()) return std::shared_ptr<const StructuredPreference>();
  absl::StatusOr<StructuredPreference> p = CompilePreference(text);
  if (!p.ok()) return p.status();
  return std::make_shared<const StructuredPreference>(std::move(*p));
}

absl::Status NoPlanner() {
  return absl::FailedPreconditionError(
      "this session has no planner (created with planner \"none\": its client decides)");
}

}  // namespace

absl::Status GraphCore::CreateGraph(const std::string& session, const std::string& planner,
                                    uint64_t seed, std::optional<Grid> ground_truth,
                                    const std::string& preference,
                                    const StructuredPreference* structured) {
  if (planner == kNoPlanner) {  // the mission decides (llm planner): the graph only keeps up
    Session s;
    s.ground_truth = std::move(ground_truth);
    return sessions_.Insert(session, std::move(s));
  }
  absl::StatusOr<std::shared_ptr<const StructuredPreference>> pref =
      planner == "compiled" ? Compiled(preference, structured)
                            : absl::StatusOr<std::shared_ptr<const StructuredPreference>>(nullptr);
  if (!pref.ok()) return pref.status();
  absl::StatusOr<std::unique_ptr<PlannerInterface>> p =
      CreatePlanner(planner.empty() ? "tare_local" : planner,
                    {.seed = seed == 0 ? 1 : seed, .preference = *pref});
  if (!p.ok()) return absl::InvalidArgumentError(absl::StrCat("planner: ", p.status().message()));
  if ((*p)->name() == "optimal" && !ground_truth) {
    return absl::InvalidArgumentError(
        "ground_truth: the optimal planner needs the ground truth grid");
  }
  Session s;
  s.planner = std::move(*p);
  s.ground_truth = std::move(ground_truth);
  return sessions_.Insert(session, std::move(s));
}

absl::StatusOr<StructuredPreference> GraphCore::SetPreference(
    const std::string& session, const std::string& text, const StructuredPreference* structured) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  Session& s = (*entry)->value;
  if (!s.planner || s.planner->name() != "compiled") {
    return absl::FailedPreconditionError(absl::StrCat(
        "preference: this session's planner is ", s.planner ? s.planner->name() : "none",
        "; only the compiled planner takes a structured preference"));
  }
  absl::StatusOr<std::shared_ptr<const StructuredPreference>> pref = Compiled(text, structured);
  if (!pref.ok()) return pref.status();
  absl::StatusOr<std::unique_ptr<PlannerInterface>> p =
      CreatePlanner("compiled", {.preference = *pref});
  if (!p.ok()) return p.status();
  if (s.updates > 0) {
    const PlannerContext ctx{s.ground_truth ? &*s.ground_truth : nullptr, s.belief, s.graph,
                             s.robot, s.step};
    if (absl::Status st = (*p)->Reset(ctx); !st.ok()) return st;
  }
  s.planner = std::move(*p);
  if (!*pref) {
    StructuredPreference none;
    return none;
  }
  return **pref;
}

absl::StatusOr<GraphUpdate> GraphCore::Update(const std::string& session, Grid belief,
                                              const Point2& robot, bool plan,
                                              bool count_global_frontiers, uint64_t sequence) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  Session& s = (*entry)->value;
  if (auto repeat = s.last_update.Repeat(sequence, "update")) return *repeat;
  if (s.updates > 0 &&
      (belief.width() != s.belief.width() || belief.height() != s.belief.height() ||
       belief.origin_x() != s.belief.origin_x() || belief.origin_y() != s.belief.origin_y())) {
    return absl::InvalidArgumentError("belief: its size or origin changed since the last update");
  }
  if (s.ground_truth &&
      (s.ground_truth->width() != belief.width() || s.ground_truth->height() != belief.height())) {
    return absl::InvalidArgumentError("belief: does not match the ground truth's size");
  }
  const Cell cell = belief.CellOf(robot);
  if (!std::isfinite(robot.x) || !std::isfinite(robot.y) || !belief.Contains(cell.c, cell.r)) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot: (", robot.x, ", ", robot.y, ") is outside the belief"));
  }
  s.belief = std::move(belief);
  absl::StatusOr<GraphUpdate> out = UpdateLocked(s, robot, plan, count_global_frontiers);
  if (out.ok()) s.last_update.Record(sequence, *out);
  return out;
}

absl::StatusOr<GraphUpdate> GraphCore::UpdateDelta(const std::string& session,
                                                   const BeliefDelta& delta, const Point2& robot,
                                                   bool plan, bool count_global_frontiers,
                                                   uint64_t sequence) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  Session& s = (*entry)->value;
  if (auto repeat = s.last_update.Repeat(sequence, "update")) return *repeat;
  if (s.updates == 0) {
    return absl::FailedPreconditionError(
        "delta: the first update of a session must carry the whole belief");
  }
  if (delta.index.size() != delta.value.size()) {
    return absl::InvalidArgumentError("delta: as many values as cell indices are needed");
  }
  const size_t n = s.belief.cells().size();
  for (uint32_t i : delta.index) {
    if (i >= n) {
      return absl::InvalidArgumentError(absl::StrCat("delta.cell_index: ", i, " is outside the ",
                                                     s.belief.width(), "x", s.belief.height(),
                                                     " belief"));
    }
  }
  const Cell cell = s.belief.CellOf(robot);
  if (!std::isfinite(robot.x) || !std::isfinite(robot.y) || !s.belief.Contains(cell.c, cell.r)) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot: (", robot.x, ", ", robot.y, ") is outside the belief"));
  }
  auto& cells = s.belief.mutable_cells();
  for (size_t k = 0; k < delta.index.size(); ++k) cells[delta.index[k]] = delta.value[k];
  absl::StatusOr<GraphUpdate> out = UpdateLocked(s, robot, plan, count_global_frontiers);
  if (out.ok()) s.last_update.Record(sequence, *out);
  return out;
}

absl::StatusOr<GraphUpdate> GraphCore::UpdateLocked(Session& s, const Point2& robot, bool plan,
                                                    bool count_global_frontiers) {
  // Refused before anything changes: a retry of the same numbered update must find the graph as
  // the first try left it.
  if (plan && !s.planner) return NoPlanner();
  if (s.updates > 0) ++s.step;
  s.robot = robot;
  s.graph.Update(s.belief, robot);
  if (s.updates++ == 0) {
    const PlannerContext ctx{s.ground_truth ? &*s.ground_truth : nullptr, s.belief, s.graph, robot,
                             s.step};
    if (s.planner) {
      if (absl::Status st = s.planner->Reset(ctx); !st.ok()) return st;
    }
  }
  GraphUpdate out;
  out.totals = s.graph.Totals();
  out.robot_node = s.graph.robot_node();
  const Window& w = s.graph.window();
  out.window_x0 = w.grid.origin_x();
  out.window_y0 = w.grid.origin_y();
  out.window_width = w.grid.width();
  out.window_height = w.grid.height();
  out.window_frontiers = static_cast<int>(s.graph.window_frontiers().size());
  if (count_global_frontiers) out.global_frontiers = static_cast<int>(Frontiers(s.belief).size());
  out.utility_done = out.totals.utility_sum == 0;
  if (plan) {
    absl::StatusOr<PlanResult> p = PlanLocked(s);
    if (!p.ok()) return p.status();
    out.plan = std::move(*p);
  }
  return out;
}

absl::StatusOr<PlanResult> GraphCore::Plan(const std::string& session) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  Session& s = (*entry)->value;
  if (s.updates == 0) {
    return absl::FailedPreconditionError("no graph yet: call GraphService.Update first");
  }
  return PlanLocked(s);
}

absl::StatusOr<PlanResult> GraphCore::PlanLocked(Session& s) {
  if (!s.planner) return NoPlanner();
  const PlannerContext ctx{s.ground_truth ? &*s.ground_truth : nullptr, s.belief, s.graph, s.robot,
                           s.step};
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<Decision> d = s.planner->Decide(ctx);
  if (!d.ok()) return d.status();
  PlanResult out;
  out.decision_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  out.target = d->target;
  out.reason = d->reason;
  out.path = {s.robot};
  if (!(d->target == s.robot)) out.path.push_back(d->target);
  return out;
}

GraphView ViewOf(const ExplorationGraph& graph, bool sparse) {
  const NodeStore& store = graph.store();
  GraphView v;
  v.robot_node = graph.robot_node();
  auto node = [&](int i) {
    const GraphNode& n = store.node(i);
    return NodeView{i, n.position, n.utility, n.visited};
  };
  if (!sparse) {
    for (int i = 0; i < store.size(); ++i) v.nodes.push_back(node(i));
    for (int a = 0; a < store.size(); ++a) {
      for (const Edge& e : store.adjacency()[a]) {
        if (a < e.to) v.edges.push_back({a, e.to, e.cost_cm / 100.0, {}, {}});
      }
    }
    return v;
  }
  const SparseGraph g = BuildSparseGraph(store, graph.robot_node());
  for (int i : g.nodes) v.nodes.push_back(node(i));
  for (const SparseEdge& e : g.edges) {
    EdgeView ev{g.nodes[e.a], g.nodes[e.b], e.cost_cm / 100.0, {}, {}};
    for (size_t k = 1; k + 1 < e.path.size(); ++k) {
      ev.via.push_back(e.path[k]);
      ev.via_points.push_back(store.node(e.path[k]).position);
    }
    v.edges.push_back(std::move(ev));
  }
  return v;
}

absl::StatusOr<GraphView> GraphCore::Graph(const std::string& session, bool sparse) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  const Session& s = (*entry)->value;
  return ViewOf(s.graph, sparse);
}

absl::StatusOr<std::pair<std::vector<Point2>, double>> GraphCore::ShortestPath(
    const std::string& session, const Point2& from, const Point2& to) {
  auto entry = sessions_.Find(session);
  if (!entry.ok()) return entry.status();
  std::lock_guard<std::mutex> lock((*entry)->mu);
  const NodeStore& store = (*entry)->value.graph.store();
  const int a = store.Find(from);
  const int b = store.Find(to);
  if (a < 0 || b < 0) {
    const Point2& p = a < 0 ? from : to;
    return absl::NotFoundError(
        absl::StrCat(a < 0 ? "from" : "to", ": (", p.x, ", ", p.y, ") is not a graph node"));
  }
  const std::optional<Path> path = AStar(store.adjacency(), Positions(store), a, b);
  if (!path) return absl::FailedPreconditionError("from, to: no path joins them in the graph");
  std::vector<Point2> out;
  for (int i : path->nodes) out.push_back(store.node(i).position);
  return std::make_pair(std::move(out), path->cost_cm / 100.0);
}

bool GraphCore::DropGraph(const std::string& session) { return sessions_.Erase(session); }

}  // namespace helm
