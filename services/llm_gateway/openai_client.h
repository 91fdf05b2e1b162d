// A chat-completions client for any OpenAI-compatible endpoint (DeepSeek, OpenAI, vLLM, llama.cpp
// server, Ollama's /v1) over libcurl: POST {base_url}/chat/completions, retries with exponential
// backoff and jitter on timeouts, connection errors, 408, 429 (honouring Retry-After, in seconds
// or as a date) and 5xx, no retry on other 4xx. Understands DeepSeek's `reasoning_content`,
// <think> blocks, `usage` and `finish_reason`. The API key is sent as a bearer token and never
// appears in a status message. Thread-safe (one curl handle per request).
#ifndef HELM_SERVICES_LLM_GATEWAY_OPENAI_CLIENT_H_
#define HELM_SERVICES_LLM_GATEWAY_OPENAI_CLIENT_H_

#include <chrono>
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/prompt/prompt_core.h"

namespace helm {

// When the caller stops waiting for an answer (a gRPC call's deadline); kNoDeadline: never.
using Deadline = std::chrono::steady_clock::time_point;
inline constexpr Deadline kNoDeadline = Deadline::max();
// Whether the caller gave up (its call was cancelled, the server is shutting down), asked while
// a request is in flight; empty: never.
using Cancelled = std::function<bool()>;

struct OpenAiOptions {
  std::string base_url;  // e.g. "https://api.deepseek.com" or "http://127.0.0.1:8080/v1"
  std::string model;     // e.g. "deepseek-chat"
  std::string api_key;   // may be empty (local servers); never logged
  double temperature = 0.2;
  int max_tokens = 1024;
  int timeout_ms = 60000;               // per attempt, connection included
  int retries = 3;                      // attempts after the first
  int backoff_ms = 500;                 // before the first retry; doubles each time, ±25% jitter
  int max_backoff_ms = 20000;           // cap on a backoff; a longer Retry-After fails the call
  size_t max_response_bytes = 4 << 20;  // a longer reply is an error (not retried)
  // How a request for structured output (LlmGateway::CompilePreference) asks for JSON:
  // "json_schema" (response_format with the JSON Schema, strict; OpenAI, vLLM, llama.cpp server,
  // recent Ollama), "json_object" (response_format {"type": "json_object"}, the schema described in
  // the prompt; DeepSeek) or "none" (no response_format; the schema only in the prompt).
  std::string response_format = "json_schema";
};

struct ChatReply {
  std::string content;    // the answer, <think> blocks removed
  std::string reasoning;  // reasoning_content and the <think> text, if any
  std::string raw;        // the message content as the model sent it
  int prompt_tokens = 0;  // from `usage` (0 if the endpoint sent none)
  int completion_tokens = 0;
  int retries = 0;
  double latency_ms = 0;      // all attempts and waits together
  std::string finish_reason;  // choices[0].finish_reason ("stop", "length", …); empty if none
};

// The payload (absl::Status::GetPayload) on a DEADLINE_EXCEEDED from OpenAiClient::Chat after an
// attempt failed or got no reply in the time the caller's deadline left: the endpoint's failure
// as much as the deadline's (the breaker counts it).
inline constexpr char kEndpointFailedPayload[] = "type.helm/llm_endpoint_failed";

class OpenAiClient {
 public:
  // INVALID_ARGUMENT naming the option: base_url not http(s)://…, empty model, non-positive
  // timeout, negative retries or backoff, temperature outside 0..2, max_tokens < 1, an unknown
  // response_format.
  static absl::StatusOr<OpenAiClient> Create(OpenAiOptions options);

  // UNAVAILABLE (with the last cause) when every attempt failed for a retryable reason (a
  // timeout, a connection error, 408, 429, 5xx) or a 429's Retry-After asks for a wait over
  // max_backoff_ms; UNAUTHENTICATED / PERMISSION_DENIED for 401 / 403; FAILED_PRECONDITION for a
  // redirect, 404 or 405 (base_url or model is wrong; redirects are not followed);
  // INVALID_ARGUMENT for another 4xx, with the endpoint's error message; RESOURCE_EXHAUSTED for a
  // reply over max_response_bytes; DATA_LOSS for a 200 reply that is not a chat completion.
  // `retries` (if given) receives the number of retries made, also on failure. `response_format`
  // (if not empty) is a JSON object sent as the request's response_format; INVALID_ARGUMENT if it
  // is not one. Attempts and waits end by `deadline`: an attempt's timeout is cut to the time left,
  // no retry starts that could not get an answer before it, and DEADLINE_EXCEEDED (with the last
  // failure) says so. Once `cancelled` says so, the request in flight is aborted and CANCELLED
  // returned, no retry.
  absl::StatusOr<ChatReply> Chat(const std::vector<ChatTurn>& messages, int* retries = nullptr,
                                 const std::string& response_format = "",
                                 Deadline deadline = kNoDeadline,
                                 const Cancelled& cancelled = {}) const;

  const OpenAiOptions& options() const { return options_; }
  // The endpoint URL requests go to.
  std::string url() const;
  // `text` with every occurrence of the API key replaced by "[redacted]".
  std::string Redact(std::string text) const;

 private:
  explicit OpenAiClient(OpenAiOptions options) : options_(std::move(options)) {}
  OpenAiOptions options_;
};

}  // namespace helm

#endif  // HELM_SERVICES_LLM_GATEWAY_OPENAI_CLIENT_H_
