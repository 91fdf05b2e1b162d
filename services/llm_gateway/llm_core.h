// The LLM gateway's core: decisions among candidate nodes and chat completion, behind backends
// chosen by name. This version has the built-in offline reasoner ("local", the default); the
// OpenAI-compatible HTTP backend arrives with the prompt/LLM work. No gRPC. Thread-safe.
#ifndef HELM_SERVICES_LLM_GATEWAY_LLM_CORE_H_
#define HELM_SERVICES_LLM_GATEWAY_LLM_CORE_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/prompt/prompt_core.h"

namespace helm {

struct DecideInput {
  std::vector<ChatTurn> messages;
  std::vector<PromptCandidate> candidates;
  Point2 robot;
  std::string preference;
};

struct DecideOutput {
  Point2 choice;
  std::string reasoning;
  std::string raw_answer;
  bool fallback = false;
  double latency_ms = 0;
  int prompt_tokens = 0;
  int completion_tokens = 0;
  int retries = 0;
  std::string backend;
};

struct CompleteOutput {
  std::string text;
  std::string reasoning;
  int prompt_tokens = 0;
  int completion_tokens = 0;
  double latency_ms = 0;
  int retries = 0;
  std::string backend;
};

// The deterministic offline reasoner: it weighs each candidate's utility against its distance,
// prefers unvisited nodes, and writes its reasoning in the spirit of the paper's decision example.
DecideOutput LocalDecide(const DecideInput& input);

class LlmGateway {
 public:
  // INVALID_ARGUMENT for an unknown backend name.
  static absl::StatusOr<LlmGateway> Create(const std::string& backend);

  // INVALID_ARGUMENT without candidates.
  absl::StatusOr<DecideOutput> Decide(const DecideInput& input) const;
  // FAILED_PRECONDITION with the local backend, which only decides among candidates.
  absl::StatusOr<CompleteOutput> Complete(const std::vector<ChatTurn>& messages) const;
  const std::string& backend() const { return backend_; }

 private:
  explicit LlmGateway(std::string backend) : backend_(std::move(backend)) {}
  std::string backend_;
};

}  // namespace helm

#endif  // HELM_SERVICES_LLM_GATEWAY_LLM_CORE_H_
