// The LLM gateway's core: decisions among candidate nodes and chat completion, behind backends
// chosen by name: the built-in offline reasoner ("local", the default) and any OpenAI-compatible
// endpoint ("openai"). No gRPC. Thread-safe.
#ifndef HELM_SERVICES_LLM_GATEWAY_LLM_CORE_H_
#define HELM_SERVICES_LLM_GATEWAY_LLM_CORE_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/llm_gateway/breaker.h"
#include "services/llm_gateway/openai_client.h"
#include "services/preference/preference.h"
#include "services/prompt/prompt_core.h"

namespace helm {

struct DecideInput {
  std::vector<ChatTurn> messages;
  std::vector<PromptCandidate> candidates;
  Point2 robot;
  std::string preference;  // the person's words; may be empty
  // The preference as the rule compiler understood it, every region in world metres
  // (InWorldFrame); absent without a preference or when the compiler could not use its words.
  std::optional<StructuredPreference> preference_regions;
  // The sparse graph's nodes the prompt describes (the robot's included): where utility remains.
  std::vector<PromptNode> nodes;
};

struct DecideOutput {
  Point2 choice;
  std::string reasoning;
  // The model's text: both answers when it was re-asked (joined by a "[re-asked]" line), empty
  // when the endpoint gave none; with the local backend, the local reasoner's.
  std::string raw_answer;
  bool fallback = false;        // decided by the local reasoner after the model failed
  std::string fallback_reason;  // why, when fallback
  int llm_calls = 0;            // chat completions made (a re-ask is the second)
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
  std::string finish_reason;  // the endpoint's ("stop"; "length": cut off at max_tokens)
};

// A preference compiled into structure, and by what.
struct PreferenceCompileOutput {
  StructuredPreference structured;  // valid (ValidatePreference); `text` is the words given
  std::string source;               // "llm" (the model's answer) or "rules" (the rule compiler)
  bool fallback = false;            // the rule compiler stood in for an unusable answer
  std::string fallback_reason;      // why, when fallback
  std::string raw_answer;           // the model's text, when it was asked
  int llm_calls = 0;                // chat completions made (0 with the local backend)
  int retries = 0;
  int prompt_tokens = 0;
  int completion_tokens = 0;
  double latency_ms = 0;
  std::string backend;  // "local" or "openai"
};

// The deterministic offline reasoner: it weighs each candidate's utility against its distance,
// prefers unvisited nodes, and writes its reasoning in the spirit of the paper's decision example.
// With preference_regions it follows them (constants and their measurement in llm_core.cc): the
// first stage whose regions still have nodes with utility in or within 16 m of them is served —
// by the candidates in or near them (utility per metre, those outside counting a fifth) or, when
// no candidate is near yet, by the one that heads there; candidates in avoid regions only when no
// other is left; avoid_revisit halves visited ones again. Its reasoning names the stage and the
// region it serves. Without regions (none given, or nothing the compiler could use) its choice
// does not depend on the words.
DecideOutput LocalDecide(const DecideInput& input);

struct LlmGatewayOptions {
  std::string backend = "local";  // "local" or "openai"
  OpenAiOptions openai;           // used by the openai backend
  // What Decide and CompilePreference keep of the caller's deadline for answering without the
  // model (the local reasoner answers in milliseconds; the rest is slack for a busy machine).
  int deadline_reserve_ms = 250;
  // The endpoint's circuit breaker (breaker.h): after this many failed calls in a row it is not
  // asked for breaker_cooldown_ms (the fallback answers at once); 0: never.
  int breaker_failures = 3;
  int breaker_cooldown_ms = 30000;
};

class LlmGateway {
 public:
  // INVALID_ARGUMENT for an unknown backend name, or (openai) a bad option, naming it.
  static absl::StatusOr<LlmGateway> Create(const LlmGatewayOptions& options);
  static absl::StatusOr<LlmGateway> Create(const std::string& backend) {
    return Create(LlmGatewayOptions{.backend = backend});
  }

  // INVALID_ARGUMENT without candidates. With openai: the model's answer must name a candidate
  // (its last coordinate pair, or {"next": [x, y]}, within 0.05 m); otherwise it is asked once
  // more with a correction, and if that fails too — or the endpoint fails — the local reasoner
  // decides and the output says so (fallback, fallback_reason). Never fails for the model's sake.
  // With a `deadline` (the caller's), the model's attempts stop in time for the fallback to
  // answer before it (LlmGatewayOptions::deadline_reserve_ms). Once `cancelled` says the caller
  // gave up, the model's request is abandoned: CANCELLED (nobody waits for a fallback).
  absl::StatusOr<DecideOutput> Decide(const DecideInput& input, Deadline deadline = kNoDeadline,
                                      const Cancelled& cancelled = {}) const;
  // The person's preference as structure. local: the rule compiler. openai: the model is asked
  // for the structured form as JSON (OpenAiOptions::response_format says how), and its answer is
  // read strictly (ReadPreferenceAnswer); an endpoint failure or an unusable answer falls back to
  // the rule compiler (fallback, fallback_reason; logged at warn). INVALID_ARGUMENT with the rule
  // compiler's explanation for empty text, or when the rule compiler rejects the text and the
  // model gave nothing usable either. Never contains the API key. `deadline` and `cancelled` as
  // for Decide.
  absl::StatusOr<PreferenceCompileOutput> CompilePreference(const std::string& text,
                                                            Deadline deadline = kNoDeadline,
                                                            const Cancelled& cancelled = {}) const;
  // FAILED_PRECONDITION with the local backend, which only decides among candidates; the
  // endpoint's error (see OpenAiClient::Chat) with openai, DEADLINE_EXCEEDED when the `deadline`
  // left no time for (another) attempt.
  absl::StatusOr<CompleteOutput> Complete(const std::vector<ChatTurn>& messages,
                                          Deadline deadline = kNoDeadline,
                                          const Cancelled& cancelled = {}) const;
  const std::string& backend() const { return backend_; }

 private:
  explicit LlmGateway(std::string backend) : backend_(std::move(backend)) {}
  std::string backend_;
  int deadline_reserve_ms_ = 250;
  std::optional<OpenAiClient> openai_;
  std::shared_ptr<EndpointBreaker> breaker_;  // with openai; shared by copies
  // The endpoint's fate in one call, for the breaker (UNAVAILABLE: it did not answer).
  void Record(const absl::Status& status) const;
};

}  // namespace helm

#endif  // HELM_SERVICES_LLM_GATEWAY_LLM_CORE_H_
