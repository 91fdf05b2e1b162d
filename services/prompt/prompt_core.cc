#include "services/prompt/prompt_core.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <queue>
#include <sstream>
#include <tuple>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace helm {
namespace {

std::string Coord(const Point2& p) { return absl::StrFormat("(%.1f, %.1f)", p.x, p.y); }

}  // namespace

int EstimateTokens(const std::string& text) { return static_cast<int>((text.size() + 3) / 4); }

absl::StatusOr<PromptTemplate> PromptTemplate::Parse(const std::string& text,
                                                     const std::string& source,
                                                     const std::set<std::string>& allowed) {
  PromptTemplate t;
  std::string literal;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '{' && i + 1 < text.size() && text[i + 1] == '{') {
      literal += '{';
      ++i;
    } else if (c == '}' && i + 1 < text.size() && text[i + 1] == '}') {
      literal += '}';
      ++i;
    } else if (c == '{') {
      const size_t end = text.find('}', i);
      if (end == std::string::npos) {
        return absl::InvalidArgumentError(
            absl::StrCat("template '", source, "': unclosed '{' at offset ", i));
      }
      const std::string name = text.substr(i + 1, end - i - 1);
      if (!allowed.count(name)) {
        return absl::InvalidArgumentError(
            absl::StrCat("template '", source, "': unknown placeholder {", name, "}; known: {",
                         absl::StrJoin(allowed, "}, {"), "}"));
      }
      if (!literal.empty()) t.parts_.push_back({false, std::move(literal)});
      literal.clear();
      t.parts_.push_back({true, name});
      t.used_.insert(name);
      i = end;
    } else if (c == '}') {
      return absl::InvalidArgumentError(
          absl::StrCat("template '", source, "': stray '}' at offset ", i, " (write }} for one)"));
    } else {
      literal += c;
    }
  }
  if (!literal.empty()) t.parts_.push_back({false, std::move(literal)});
  return t;
}

absl::StatusOr<PromptTemplate> PromptTemplate::Load(const std::string& path,
                                                    const std::set<std::string>& allowed) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot read template '", path, "'"));
  std::stringstream ss;
  ss << in.rdbuf();
  return Parse(ss.str(), path, allowed);
}

std::string PromptTemplate::Render(const std::map<std::string, std::string>& values) const {
  std::string out;
  for (const auto& [is_name, text] : parts_) {
    if (!is_name) {
      out += text;
      continue;
    }
    auto it = values.find(text);
    if (it != values.end()) out += it->second;
  }
  return out;
}

const std::set<std::string>& PromptComposer::DescriberPlaceholders() {
  static const std::set<std::string> k = {"robot_x", "robot_y", "nodes", "edges"};
  return k;
}

const std::set<std::string>& PromptComposer::QuestionerPlaceholders() {
  static const std::set<std::string> k = {
      "graph_description", "preference",   "preference_understood", "step",
      "explored_percent",  "path_history", "visited_nodes",         "candidates"};
  return k;
}

absl::StatusOr<PromptComposer> PromptComposer::FromDirectory(const std::string& dir,
                                                             int default_budget) {
  const std::filesystem::path d(dir);
  absl::StatusOr<PromptTemplate> describer =
      PromptTemplate::Load((d / "graph_describer.txt").string(), DescriberPlaceholders());
  if (!describer.ok()) return describer.status();
  absl::StatusOr<PromptTemplate> questioner =
      PromptTemplate::Load((d / "task_questioner.txt").string(), QuestionerPlaceholders());
  if (!questioner.ok()) return questioner.status();
  // What a model cannot do without: the graph, the choices, the person's words (an empty or
  // foreign template would load, and every decision would be a guess).
  for (const auto& [t, file, needed] :
       {std::tuple{&*describer, "graph_describer.txt", std::vector<std::string>{"nodes", "edges"}},
        std::tuple{&*questioner, "task_questioner.txt",
                   std::vector<std::string>{"graph_description", "candidates", "preference"}}}) {
    for (const std::string& name : needed) {
      if (!t->placeholders().count(name)) {
        return absl::InvalidArgumentError(
            absl::StrCat("template '", (d / file).string(), "' has no {", name,
                         "}; the prompt needs it (see services/prompt/templates/)"));
      }
    }
  }
  if (default_budget <= 0) return absl::InvalidArgumentError("token budget must be positive");
  return PromptComposer(std::move(*describer), std::move(*questioner), default_budget);
}

absl::StatusOr<ComposedPrompt> PromptComposer::Compose(const PromptInput& in) const {
  if (in.token_budget < 0) return absl::InvalidArgumentError("token_budget: must not be negative");
  std::map<int, int> index;  // node id → position in in.nodes
  int robot = -1;
  for (size_t i = 0; i < in.nodes.size(); ++i) {
    if (!index.emplace(in.nodes[i].id, static_cast<int>(i)).second) {
      return absl::InvalidArgumentError(absl::StrCat("nodes: id ", in.nodes[i].id, " twice"));
    }
    if (in.nodes[i].position == in.robot) robot = static_cast<int>(i);
  }
  if (robot < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("robot: ", Coord(in.robot), " is not one of the nodes"));
  }
  const int n = static_cast<int>(in.nodes.size());
  std::vector<std::vector<std::pair<int, double>>> adj(n);
  for (size_t k = 0; k < in.edges.size(); ++k) {
    const PromptEdge& e = in.edges[k];
    auto a = index.find(e.a);
    auto b = index.find(e.b);
    if (a == index.end() || b == index.end()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "edges[", k, "]: node ", a == index.end() ? e.a : e.b, " is not one of the nodes"));
    }
    if (!std::isfinite(e.length_m) || e.length_m < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("edges[", k, "].length_m: ", e.length_m, " is not a finite length >= 0"));
    }
    if (e.a == e.b) {
      return absl::InvalidArgumentError(
          absl::StrCat("edges[", k, "]: joins node ", e.a, " to itself"));
    }
    adj[a->second].push_back({b->second, e.length_m});
    adj[b->second].push_back({a->second, e.length_m});
  }
  // Graph distances from the robot over the sparse graph.
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  dist[robot] = 0;
  q.push({0, robot});
  while (!q.empty()) {
    auto [d, u] = q.top();
    q.pop();
    if (d > dist[u]) continue;
    for (auto [v, w] : adj[u]) {
      if (d + w < dist[v]) {
        dist[v] = d + w;
        q.push({dist[v], v});
      }
    }
  }

  ComposedPrompt out;
  std::vector<uint8_t> keep(n, 1);
  std::vector<uint8_t> essential(n, 0);
  essential[robot] = 1;
  std::vector<int> candidate_nodes;  // node index of each candidate
  for (auto [v, w] : adj[robot]) {
    if (v == robot) continue;
    essential[v] = 1;
    const PromptNode& p = in.nodes[v];
    if (std::none_of(out.candidates.begin(), out.candidates.end(),
                     [&](const PromptCandidate& c) { return c.position == p.position; })) {
      out.candidates.push_back({p.position, p.utility, dist[v], p.visited});
      candidate_nodes.push_back(v);
    }
  }
  // Trimming state (see the budget loop below).
  std::vector<uint8_t> keep_edge(in.edges.size(), 1);
  size_t history_from = 0;  // path history entries before this are left out

  std::string visited;
  for (const PromptNode& p : in.nodes) {
    if (p.visited) absl::StrAppend(&visited, visited.empty() ? "" : ", ", Coord(p.position));
  }
  // What the rule compiler understood, on a line of its own after the words; nothing without it.
  std::string understood;
  if (in.preference_regions) {
    const std::string regions = DescribeInWorld(*in.preference_regions, {});
    if (!regions.empty()) {
      understood = absl::StrCat("\nUnderstood as (x to the right, y up, metres): ", regions);
    }
  }
  auto render = [&]() {
    std::string history;
    if (history_from > 0) absl::StrAppend(&history, "(", history_from, " earlier poses) -> ");
    for (size_t i = history_from; i < in.path_history.size(); ++i) {
      absl::StrAppend(&history, i > history_from ? " -> " : "", Coord(in.path_history[i]));
    }
    std::string candidates;
    for (const PromptCandidate& c : out.candidates) {
      absl::StrAppend(&candidates,
                      absl::StrFormat("- %s: utility %d, %.2f m away%s\n", Coord(c.position),
                                      c.utility, c.distance_m, c.visited ? ", visited" : ""));
    }
    std::vector<int> id_of(n, -1);
    std::string nodes;
    int shown = 0;
    for (int i = 0; i < n; ++i) {
      if (!keep[i]) continue;
      id_of[i] = shown;
      const PromptNode& p = in.nodes[i];
      absl::StrAppend(
          &nodes, absl::StrFormat("node %d: Coordinates: %s, utility: %d, visited: %s, "
                                  "distance: %s,\n",
                                  shown++, Coord(p.position), p.utility, p.visited ? "yes" : "no",
                                  std::isfinite(dist[i]) ? absl::StrFormat("%.2f m", dist[i])
                                                         : std::string("unreachable")));
    }
    std::string edges;
    for (size_t k = 0; k < in.edges.size(); ++k) {
      const PromptEdge& e = in.edges[k];
      const int a = index.at(e.a);
      const int b = index.at(e.b);
      if (!keep[a] || !keep[b] || !keep_edge[k]) continue;
      absl::StrAppend(&edges, absl::StrFormat("(node %d, node %d), length: %.2f m,\n", id_of[a],
                                              id_of[b], e.length_m));
    }
    const std::string description =
        describer_.Render({{"robot_x", absl::StrFormat("%.1f", in.robot.x)},
                           {"robot_y", absl::StrFormat("%.1f", in.robot.y)},
                           {"nodes", nodes},
                           {"edges", edges}});
    return questioner_.Render(
        {{"graph_description", description},
         {"preference", in.preference.empty() ? "None: explore efficiently." : in.preference},
         {"preference_understood", understood},
         {"step", std::to_string(in.step)},
         {"explored_percent", absl::StrFormat("%.1f", 100 * in.explored_ratio)},
         {"path_history", history.empty() ? "none yet" : history},
         {"visited_nodes", visited.empty() ? "none" : visited},
         {"candidates", candidates.empty() ? "- none: stay where you are\n" : candidates}});
  };

  static const char kSystem[] =
      "You are the planner of an autonomous exploration robot. Answer with one of the listed "
      "candidate nodes.";
  const int budget = in.token_budget > 0 ? in.token_budget : default_budget_;
  std::string user = render();
  // Over budget: leave out the farthest, least informative non-essential nodes first.
  std::vector<int> order;
  for (int i = 0; i < n; ++i) {
    if (!essential[i]) order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (dist[a] != dist[b]) return dist[a] > dist[b];
    return in.nodes[a].utility < in.nodes[b].utility;
  });
  auto over = [&] { return EstimateTokens(kSystem) + EstimateTokens(user) > budget; };
  std::vector<std::string> notes;
  // 1. Nodes that are neither the robot's nor a candidate, in chunks so long graphs trim quickly.
  int dropped = 0;
  for (size_t next = 0; over() && next < order.size();) {
    const size_t chunk = std::max<size_t>(1, (order.size() - next) / 8);
    for (size_t k = 0; k < chunk && next < order.size(); ++k, ++next) {
      keep[order[next]] = 0;
      ++dropped;
    }
    user = render();
  }
  if (dropped > 0) {
    notes.push_back(
        absl::StrFormat("%d of %d nodes (the farthest and least informative first)", dropped, n));
  }
  // 2. Edges that do not touch the robot's node, longest first.
  if (over()) {
    std::vector<size_t> edges;
    for (size_t k = 0; k < in.edges.size(); ++k) {
      if (index.at(in.edges[k].a) != robot && index.at(in.edges[k].b) != robot) edges.push_back(k);
    }
    std::sort(edges.begin(), edges.end(),
              [&](size_t x, size_t y) { return in.edges[x].length_m > in.edges[y].length_m; });
    int cut = 0;
    for (size_t next = 0; over() && next < edges.size();) {
      const size_t chunk = std::max<size_t>(1, (edges.size() - next) / 8);
      for (size_t k = 0; k < chunk && next < edges.size(); ++k, ++next, ++cut) {
        keep_edge[edges[next]] = 0;
      }
      user = render();
    }
    if (cut > 0) notes.push_back(absl::StrFormat("%d edges away from the robot", cut));
  }
  // 3. The oldest poses of the path history (the last 10 always stay).
  if (over() && in.path_history.size() > 10) {
    while (over() && history_from + 10 < in.path_history.size()) {
      history_from = std::min(in.path_history.size() - 10,
                              history_from + std::max<size_t>(1, in.path_history.size() / 8));
      user = render();
    }
    notes.push_back(absl::StrFormat("%d oldest poses of the path history", history_from));
  }
  // 4. Candidates, the least utility per metre first (the best one always stays).
  if (over() && out.candidates.size() > 1) {
    const std::vector<PromptCandidate> all = out.candidates;
    const std::vector<int> all_nodes = candidate_nodes;
    std::vector<size_t> rank(all.size());
    for (size_t k = 0; k < rank.size(); ++k) rank[k] = k;
    auto value = [&](size_t k) { return all[k].utility / std::max(all[k].distance_m, 4.0); };
    std::stable_sort(rank.begin(), rank.end(),
                     [&](size_t x, size_t y) { return value(x) > value(y); });
    size_t kept = all.size();
    while (over() && kept > 1) {
      kept -= std::max<size_t>(1, kept / 8);
      std::vector<uint8_t> stay(all.size(), 0);
      for (size_t k = 0; k < kept; ++k) stay[rank[k]] = 1;
      out.candidates.clear();
      candidate_nodes.clear();
      for (size_t k = 0; k < all.size(); ++k) {  // the kept ones in their original order
        if (stay[k]) {
          out.candidates.push_back(all[k]);
          candidate_nodes.push_back(all_nodes[k]);
        } else {
          keep[all_nodes[k]] = 0;
        }
      }
      user = render();
    }
    notes.push_back(absl::StrFormat("%d of %d candidates (the least utility per metre first)",
                                    all.size() - kept, all.size()));
  }
  if (!notes.empty()) {
    out.trimmed =
        absl::StrCat("left out ", absl::StrJoin(notes, "; "), " to fit ", budget, " tokens",
                     over() ? " (still over: the essentials alone exceed it)" : "");
  }
  out.messages = {{"system", kSystem}, {"user", user}};
  out.token_estimate = EstimateTokens(kSystem) + EstimateTokens(user);
  return out;
}

}  // namespace helm
