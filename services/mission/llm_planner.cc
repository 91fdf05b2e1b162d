#include "services/mission/llm_planner.h"

#include <algorithm>
#include <chrono>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace helm {
namespace {

const NodeView* NodeAt(const GraphView& g, const Point2& p) {
  for (const NodeView& n : g.nodes) {
    if (n.position == p) return &n;
  }
  return nullptr;
}

}  // namespace

const StructuredPreference* LlmPolicy::Regions(const Context& c) {
  if (c.preference != compiled_text_) {
    compiled_text_ = c.preference;
    compiled_.reset();
    world_.reset();
    if (!c.preference.empty()) {
      absl::StatusOr<StructuredPreference> p = CompilePreference(c.preference);
      if (p.ok()) compiled_ = std::move(*p);
    }
  }
  if (!compiled_ || !c.bounds) return nullptr;
  const MapBounds& b = *c.bounds;
  if (!world_ || world_bounds_.x0 != b.x0 || world_bounds_.y0 != b.y0 || world_bounds_.x1 != b.x1 ||
      world_bounds_.y1 != b.y1) {
    world_ = InWorldFrame(*compiled_, b);
    world_bounds_ = b;
  }
  return &*world_;
}

absl::StatusOr<LlmStep> LlmPolicy::Next(const Context& c, const ComposeFn& compose,
                                        const DecideFn& decide) {
  LlmStep out;
  // Continue towards the last answer while it is still worth it.
  if (!path_.empty()) {
    const bool on_path = at_ + 1 < path_.size() && path_[at_] == c.robot;
    const bool target_kept = NodeAt(c.sparse, path_.back()) != nullptr;
    if (on_path && target_kept) {
      out.next = path_[++at_];
      out.target = path_.back();
      out.reason = absl::StrFormat("continuing to (%.1f, %.1f), chosen %d move(s) ago",
                                   out.target.x, out.target.y, at_ - 1);
      return out;
    }
    Forget();
  }

  const NodeView* robot = NodeAt(c.sparse, c.robot);
  if (robot == nullptr) {
    return absl::InternalError(absl::StrFormat(
        "the robot at (%.1f, %.1f) is not a node of the sparse graph", c.robot.x, c.robot.y));
  }
  PromptInput in;
  in.robot = c.robot;
  for (const NodeView& n : c.sparse.nodes)
    in.nodes.push_back({n.id, n.position, n.utility, n.visited});
  for (const EdgeView& e : c.sparse.edges) in.edges.push_back({e.a, e.b, e.length_m});
  in.preference = c.preference;
  const StructuredPreference* regions = Regions(c);
  if (regions) in.preference_regions = *regions;
  in.path_history = c.path_history;
  in.explored_ratio = c.explored_ratio;
  in.step = c.step;
  in.token_budget = c.token_budget;
  absl::StatusOr<ComposedPrompt> prompt = compose(in);
  if (!prompt.ok()) return prompt.status();
  out.asked = true;
  out.prompt = std::move(*prompt);
  if (out.prompt.candidates.empty()) {
    out.next = out.target = c.robot;
    out.reason = "no neighbour in the sparse graph: nothing left to explore from here";
    return out;
  }
  DecideInput ask{out.prompt.messages, out.prompt.candidates, c.robot, c.preference};
  ask.preference_regions = in.preference_regions;
  ask.nodes = std::move(in.nodes);
  absl::StatusOr<DecideOutput> d = decide(ask);
  if (!d.ok()) return d.status();
  out.decision = std::move(*d);
  const NodeView* target = NodeAt(c.sparse, out.decision.choice);
  const EdgeView* edge = nullptr;
  if (target != nullptr) {
    for (const EdgeView& e : c.sparse.edges) {
      if (((e.a == robot->id && e.b == target->id) || (e.b == robot->id && e.a == target->id)) &&
          (edge == nullptr || e.length_m < edge->length_m)) {
        edge = &e;
      }
    }
  }
  if (edge == nullptr) {
    return absl::InternalError(
        absl::StrFormat("the chosen node (%.1f, %.1f) is not a neighbour of the robot's node",
                        out.decision.choice.x, out.decision.choice.y));
  }
  path_ = {c.robot};
  if (edge->a == robot->id) {
    path_.insert(path_.end(), edge->via_points.begin(), edge->via_points.end());
  } else {
    path_.insert(path_.end(), edge->via_points.rbegin(), edge->via_points.rend());
  }
  path_.push_back(target->position);
  at_ = 1;
  out.next = path_[1];
  out.target = target->position;
  out.reason = absl::StrFormat("%s chose (%.1f, %.1f), %.2f m along the graph%s",
                               out.decision.backend, out.target.x, out.target.y, edge->length_m,
                               out.decision.fallback ? " (fallback to the local reasoner)" : "");
  return out;
}

LlmPlanner::LlmPlanner(std::shared_ptr<const PromptComposer> composer,
                       std::shared_ptr<const LlmGateway> gateway, std::string preference,
                       int token_budget)
    : composer_(std::move(composer)),
      gateway_(std::move(gateway)),
      preference_(std::move(preference)),
      token_budget_(token_budget) {}

absl::Status LlmPlanner::Reset(const PlannerContext& context) {
  policy_.Forget();
  history_ = {context.robot};
  stats_ = {};
  free_cells_total_ = context.ground_truth ? context.ground_truth->Count(kFree) : 0;
  return absl::OkStatus();
}

absl::StatusOr<Decision> LlmPlanner::Decide(const PlannerContext& context) {
  if (history_.empty() || !(history_.back() == context.robot)) history_.push_back(context.robot);
  const GraphView view = ViewOf(context.graph, /*sparse=*/true);
  LlmPolicy::Context c{view, context.robot, preference_,  history_,
                       0.0,  context.step,  token_budget_};
  c.bounds = BoundsOf(context.belief);
  if (free_cells_total_ > 0) {
    c.explored_ratio = static_cast<double>(context.belief.Count(kFree)) / free_cells_total_;
  }
  absl::StatusOr<LlmStep> step = policy_.Next(
      c, [&](const PromptInput& in) { return composer_->Compose(in); },
      [&](const DecideInput& in) { return gateway_->Decide(in); });
  if (!step.ok()) return step.status();
  ++stats_.decisions;
  if (step->asked) {
    stats_.prompt_tokens.push_back(step->prompt.token_estimate);
    if (!step->prompt.candidates.empty()) {
      stats_.llm_calls += step->decision.llm_calls;
      stats_.retries += step->decision.retries;
      stats_.fallbacks += step->decision.fallback ? 1 : 0;
      stats_.llm_ms.push_back(step->decision.latency_ms);
    }
  }
  return Decision{step->next, step->reason};
}

}  // namespace helm
