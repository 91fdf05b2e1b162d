#include "services/llm_gateway/llm_core.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace helm {

DecideOutput LocalDecide(const DecideInput& in) {
  const auto t0 = std::chrono::steady_clock::now();
  DecideOutput out;
  out.backend = "local";
  std::string reasoning = absl::StrFormat("The robot is at (%.1f, %.1f). ", in.robot.x, in.robot.y);
  absl::StrAppend(&reasoning, "Checking the ", in.candidates.size(), " neighbouring nodes: ");
  int best = -1;
  double best_score = -1;
  for (size_t i = 0; i < in.candidates.size(); ++i) {
    const PromptCandidate& c = in.candidates[i];
    // Utility per metre, with a 4 m floor on distance (one lattice step); revisits cost half.
    double score = c.utility / std::max(c.distance_m, 4.0);
    if (c.visited) score *= 0.5;
    absl::StrAppend(&reasoning, absl::StrFormat("(%.1f, %.1f) has utility %d at %.2f m%s; ",
                                                c.position.x, c.position.y, c.utility, c.distance_m,
                                                c.visited ? " (visited)" : ""));
    if (score > best_score) {
      best_score = score;
      best = static_cast<int>(i);
    }
  }
  const PromptCandidate& c = in.candidates[best];
  if (c.utility > 0) {
    absl::StrAppend(&reasoning,
                    absl::StrFormat("(%.1f, %.1f) offers the most unexplored frontier per metre "
                                    "travelled, so the robot should move there.",
                                    c.position.x, c.position.y));
  } else {
    absl::StrAppend(&reasoning,
                    "No neighbour sees unexplored space; the nearest one keeps the "
                    "robot moving towards the rest of the graph.");
  }
  if (!in.preference.empty()) {
    absl::StrAppend(&reasoning, " (The preference \"", in.preference,
                    "\" is recorded; this offline reasoner does not interpret it yet.)");
  }
  out.choice = c.position;
  out.reasoning = reasoning;
  out.raw_answer =
      absl::StrCat(reasoning, absl::StrFormat(" [%.1f, %.1f]", c.position.x, c.position.y));
  for (const ChatTurn& m : in.messages) out.prompt_tokens += EstimateTokens(m.content);
  out.completion_tokens = EstimateTokens(out.raw_answer);
  out.latency_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

absl::StatusOr<LlmGateway> LlmGateway::Create(const std::string& backend) {
  if (backend.empty() || backend == "local") return LlmGateway("local");
  return absl::InvalidArgumentError(
      absl::StrCat("backend: unknown LLM backend '", backend, "'; known: local"));
}

absl::StatusOr<DecideOutput> LlmGateway::Decide(const DecideInput& input) const {
  if (input.candidates.empty()) {
    return absl::InvalidArgumentError("candidates: at least one candidate node is needed");
  }
  return LocalDecide(input);
}

absl::StatusOr<CompleteOutput> LlmGateway::Complete(const std::vector<ChatTurn>& messages) const {
  if (messages.empty()) return absl::InvalidArgumentError("messages: must not be empty");
  return absl::FailedPreconditionError(
      "the local backend only decides among candidates (use Decide); Complete needs an "
      "OpenAI-compatible backend");
}

}  // namespace helm
