// The paper's planner ("llm"): the sparse information graph is described to a language model
// (prompt composer), which names one of the robot node's neighbours in it (LLM gateway); the robot
// then follows the graph path to that node, one graph edge per move as the protocol moves every
// planner, and asks again when it arrives — or earlier, when the node drops out of the sparse
// graph (nothing is left to see there) or the preference changes. The same policy runs in the
// mission service (through ports) and in helm-bench (through the cores).
#ifndef HELM_SERVICES_MISSION_LLM_PLANNER_H_
#define HELM_SERVICES_MISSION_LLM_PLANNER_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/graph/graph_core.h"
#include "services/graph/planner/planner.h"
#include "services/llm_gateway/llm_core.h"
#include "services/preference/preference.h"
#include "services/prompt/prompt_core.h"

namespace helm {

// One move of the policy.
struct LlmStep {
  Point2 next;            // where to move: one graph edge along the path, or the robot's own node
  Point2 target;          // the node the model chose (the path's end)
  bool asked = false;     // this move asked the model (otherwise it continues the last answer)
  std::string reason;     // one line
  ComposedPrompt prompt;  // when asked
  DecideOutput decision;  // when asked
};

class LlmPolicy {
 public:
  using ComposeFn = std::function<absl::StatusOr<ComposedPrompt>(const PromptInput&)>;
  using DecideFn = std::function<absl::StatusOr<DecideOutput>(const DecideInput&)>;

  struct Context {
    const GraphView& sparse;  // ViewOf(graph, /*sparse=*/true), with via_points
    Point2 robot;
    std::string preference;
    std::vector<Point2> path_history;  // poses so far, the start first
    double explored_ratio = 0;
    int step = 0;
    int token_budget = 0;  // 0: the composer's default
    // The map's bounds in world metres (BoundsOf the belief): with them, a preference the rule
    // compiler understands reaches the prompt and the gateway with its regions in metres.
    std::optional<MapBounds> bounds;
  };

  // Errors are the composer's or the gateway's (the gateway itself never fails for the model's
  // sake: it falls back to its local reasoner) and INTERNAL if the model's choice has no edge.
  // The preference goes to both as words and, when the rule compiler understands them and the
  // context has the bounds, as regions in world metres (words it cannot use are no error: a
  // model may still understand them).
  absl::StatusOr<LlmStep> Next(const Context& context, const ComposeFn& compose,
                               const DecideFn& decide);
  // Drops the current target: the next move asks the model again.
  void Forget() {
    path_.clear();
    at_ = 0;
  }

 private:
  // The preference in world metres for `c`, compiled once per text.
  const StructuredPreference* Regions(const Context& c);

  std::vector<Point2> path_;  // robot … target of the last answer
  size_t at_ = 0;             // index in path_ of the node the robot should be on
  std::string compiled_text_;
  std::optional<StructuredPreference> compiled_;  // of compiled_text_, if it names anything
  std::optional<StructuredPreference> world_;     // compiled_ in world metres
  MapBounds world_bounds_;                        // the bounds world_ was resolved for
};

// Figures of the model calls an LlmPlanner made.
struct LlmCallStats {
  int decisions = 0;  // moves
  int llm_calls = 0;  // chat completions (a re-ask counts)
  int retries = 0;
  int fallbacks = 0;
  std::vector<double> prompt_tokens;  // token estimate of each composed prompt
  std::vector<double> llm_ms;         // gateway latency of each decision that asked
};

// The policy as a PlannerInterface over the in-process composer and gateway (helm-bench,
// episodes). The explored ratio in the prompt comes from the context's ground truth if given.
class LlmPlanner final : public PlannerInterface {
 public:
  LlmPlanner(std::shared_ptr<const PromptComposer> composer,
             std::shared_ptr<const LlmGateway> gateway, std::string preference = "",
             int token_budget = 0);
  std::string name() const override { return "llm"; }
  absl::Status Reset(const PlannerContext& context) override;
  absl::StatusOr<Decision> Decide(const PlannerContext& context) override;
  const LlmCallStats& stats() const { return stats_; }

 private:
  std::shared_ptr<const PromptComposer> composer_;
  std::shared_ptr<const LlmGateway> gateway_;
  std::string preference_;
  int token_budget_;
  LlmPolicy policy_;
  std::vector<Point2> history_;
  int free_cells_total_ = 0;
  LlmCallStats stats_;
};

}  // namespace helm

#endif  // HELM_SERVICES_MISSION_LLM_PLANNER_H_
