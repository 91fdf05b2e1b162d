#include "services/llm_gateway/llm_service.h"

#include <chrono>
#include <fstream>
#include <sstream>
#include <tuple>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "common/rpc/convert.h"
#include "common/rpc/unary.h"
#include "services/preference/preference_proto.h"
#include "services/prompt/prompt_proto.h"

namespace helm {
namespace {

// The call's deadline on the steady clock (kNoDeadline when the caller set none).
Deadline CallerDeadline(const grpc::CallbackServerContext& ctx) {
  const std::chrono::system_clock::duration left =
      ctx.deadline() - std::chrono::system_clock::now();
  if (left > std::chrono::hours(24 * 365)) return kNoDeadline;
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(left);
}

std::vector<ChatTurn> Messages(const google::protobuf::RepeatedPtrField<v1::ChatMessage>& ms) {
  std::vector<ChatTurn> out;
  for (const v1::ChatMessage& m : ms) out.push_back(FromProto(m));
  return out;
}

}  // namespace

LlmMetrics::LlmMetrics(prometheus::Registry& r)
    : calls_(prometheus::BuildCounter()
                 .Name("helm_llm_calls_total")
                 .Help("Chat completions made (a re-ask counts; the local reasoner counts one)")
                 .Register(r)),
      retries_(prometheus::BuildCounter()
                   .Name("helm_llm_retries_total")
                   .Help("Retried requests (timeouts, connection errors, 429, 5xx)")
                   .Register(r)),
      fallbacks_(prometheus::BuildCounter()
                     .Name("helm_llm_fallbacks_total")
                     .Help("Decisions the local reasoner took, or preferences the rule compiler "
                           "compiled, after an unusable answer or a failed endpoint")
                     .Register(r)),
      tokens_(prometheus::BuildCounter()
                  .Name("helm_llm_tokens_total")
                  .Help("Tokens as the endpoint counted them, by kind (prompt, completion)")
                  .Register(r)),
      latency_(prometheus::BuildHistogram()
                   .Name("helm_llm_latency_seconds")
                   .Help("Latency of a Decide, Complete or CompilePreference, all attempts "
                         "together")
                   .Register(r)) {}

void LlmMetrics::Record(const char* rpc, const std::string& backend, int calls, int retries,
                        bool fallback, int prompt_tokens, int completion_tokens,
                        double latency_ms) {
  const prometheus::Labels l{{"rpc", rpc}, {"backend", backend}};
  calls_.Add(l).Increment(calls);
  retries_.Add(l).Increment(retries);
  if (fallback) fallbacks_.Add(l).Increment();
  tokens_.Add({{"rpc", rpc}, {"backend", backend}, {"kind", "prompt"}}).Increment(prompt_tokens);
  tokens_.Add({{"rpc", rpc}, {"backend", backend}, {"kind", "completion"}})
      .Increment(completion_tokens);
  static const prometheus::Histogram::BucketBoundaries kBuckets = {0.001, 0.01, 0.1, 0.5, 1,
                                                                   2,     5,    10,  30,  60};
  latency_.Add(l, kBuckets).Observe(latency_ms / 1000.0);
}

std::map<std::string, std::string> GatewayConfigDefaults(const std::string& prefix) {
  const OpenAiOptions o;
  return {{prefix + "backend", "local"},
          {prefix + "base_url", ""},
          {prefix + "model", ""},
          {prefix + "temperature", absl::StrCat(o.temperature)},
          {prefix + "max_tokens", absl::StrCat(o.max_tokens)},
          {prefix + "timeout_ms", absl::StrCat(o.timeout_ms)},
          {prefix + "retries", absl::StrCat(o.retries)},
          {prefix + "backoff_ms", absl::StrCat(o.backoff_ms)},
          {prefix + "response_format", o.response_format},
          {prefix + "breaker_failures", absl::StrCat(LlmGatewayOptions{}.breaker_failures)},
          {prefix + "breaker_cooldown_ms", absl::StrCat(LlmGatewayOptions{}.breaker_cooldown_ms)},
          {"llm_api_key", ""},
          {"llm_api_key_file", ""}};
}

absl::StatusOr<LlmGatewayOptions> GatewayOptionsFromConfig(const Config& config,
                                                           const std::string& prefix) {
  LlmGatewayOptions g;
  g.backend = config.Get(prefix + "backend");
  if (g.backend != "openai") return g;
  OpenAiOptions& o = g.openai;
  o.base_url = config.Get(prefix + "base_url");
  o.model = config.Get(prefix + "model");
  absl::StatusOr<double> t = config.GetDouble(prefix + "temperature");
  if (!t.ok()) return t.status();
  o.temperature = *t;
  for (auto [key, field, lo, hi] : {std::tuple{"max_tokens", &o.max_tokens, 1, 1000000},
                                    std::tuple{"timeout_ms", &o.timeout_ms, 1, 3600000},
                                    std::tuple{"retries", &o.retries, 0, 100},
                                    std::tuple{"backoff_ms", &o.backoff_ms, 0, 600000}}) {
    absl::StatusOr<int> v = config.GetInt(prefix + key, lo, hi);
    if (!v.ok()) return v.status();
    *field = *v;
  }
  o.response_format = config.Get(prefix + "response_format");
  for (auto [key, field, hi] :
       {std::tuple{"breaker_failures", &g.breaker_failures, 1000},
        std::tuple{"breaker_cooldown_ms", &g.breaker_cooldown_ms, 86400000}}) {
    absl::StatusOr<int> v = config.GetInt(prefix + key, 0, hi);
    if (!v.ok()) return v.status();
    *field = *v;
  }
  o.api_key = config.Get("llm_api_key");
  const std::string& file = config.Get("llm_api_key_file");
  if (o.api_key.empty() && !file.empty()) {
    std::ifstream in(file);
    std::stringstream text;
    if (!in || !(text << in.rdbuf())) {
      return absl::InvalidArgumentError(absl::StrCat("llm_api_key_file: cannot read '", file, "'"));
    }
    o.api_key = std::string(absl::StripAsciiWhitespace(text.str()));
  }
  return g;
}

void ToProto(const DecideInput& in, v1::DecideRequest* out) {
  for (const ChatTurn& m : in.messages) ToProto(m, out->add_messages());
  for (const PromptCandidate& c : in.candidates) ToProto(c, out->add_candidates());
  *out->mutable_robot() = rpc::ToProto(in.robot);
  out->set_preference(in.preference);
  if (in.preference_regions) ToProto(*in.preference_regions, out->mutable_preference_regions());
  for (const PromptNode& n : in.nodes) ToProto(n, out->add_nodes());
}

absl::StatusOr<DecideInput> FromProto(const v1::DecideRequest& req) {
  DecideInput in;
  in.messages = Messages(req.messages());
  for (const v1::Candidate& c : req.candidates()) in.candidates.push_back(FromProto(c));
  in.preference = req.preference();
  if (absl::Status s = ReadPreferenceRegions(req.has_preference_regions(), req.preference_regions(),
                                             in.preference, &in.preference_regions);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = ReadRobotAndNodes(req.robot(), req.nodes(), &in.robot, &in.nodes); !s.ok()) {
    return s;
  }
  if (absl::Status s = rpc::CheckPoints(
          in.candidates, [](const PromptCandidate& c) { return c.position; }, "candidates");
      !s.ok()) {
    return s;
  }
  return in;
}

void ToProto(const DecideOutput& d, v1::DecideReply* out) {
  *out->mutable_choice() = rpc::ToProto(d.choice);
  out->set_reasoning(d.reasoning);
  out->set_raw_answer(d.raw_answer);
  out->set_fallback(d.fallback);
  out->set_fallback_reason(d.fallback_reason);
  out->set_llm_calls(d.llm_calls);
  out->set_latency_ms(d.latency_ms);
  out->set_prompt_tokens(d.prompt_tokens);
  out->set_completion_tokens(d.completion_tokens);
  out->set_retries(d.retries);
  out->set_backend(d.backend);
}

DecideOutput FromProto(const v1::DecideReply& r) {
  DecideOutput d;
  d.choice = rpc::FromProto(r.choice());
  d.reasoning = r.reasoning();
  d.raw_answer = r.raw_answer();
  d.fallback = r.fallback();
  d.fallback_reason = r.fallback_reason();
  d.llm_calls = r.llm_calls();
  d.latency_ms = r.latency_ms();
  d.prompt_tokens = r.prompt_tokens();
  d.completion_tokens = r.completion_tokens();
  d.retries = r.retries();
  d.backend = r.backend();
  return d;
}

void ToProto(const PreferenceCompileOutput& c, v1::CompilePreferenceReply* out) {
  ToProto(c.structured, out->mutable_structured());
  out->set_understood(c.structured.Understood());
  for (const std::string& w : c.structured.unused) out->add_unused(w);
  out->set_source(c.source);
  out->set_fallback(c.fallback);
  out->set_fallback_reason(c.fallback_reason);
  out->set_raw_answer(c.raw_answer);
  out->set_latency_ms(c.latency_ms);
  out->set_prompt_tokens(c.prompt_tokens);
  out->set_completion_tokens(c.completion_tokens);
  out->set_llm_calls(c.llm_calls);
  out->set_retries(c.retries);
  out->set_backend(c.backend);
}

absl::StatusOr<PreferenceCompileOutput> FromProto(const v1::CompilePreferenceReply& r) {
  absl::StatusOr<StructuredPreference> p = FromProto(r.structured(), "structured");
  if (!p.ok()) return p.status();
  PreferenceCompileOutput c;
  c.structured = std::move(*p);
  c.source = r.source();
  c.fallback = r.fallback();
  c.fallback_reason = r.fallback_reason();
  c.raw_answer = r.raw_answer();
  c.latency_ms = r.latency_ms();
  c.prompt_tokens = r.prompt_tokens();
  c.completion_tokens = r.completion_tokens();
  c.llm_calls = r.llm_calls();
  c.retries = r.retries();
  c.backend = r.backend();
  return c;
}

grpc::ServerUnaryReactor* LlmGatewayService::Complete(grpc::CallbackServerContext* ctx,
                                                      const v1::CompleteRequest* req,
                                                      v1::CompleteReply* resp) {
  return rpc::BlockingUnary(ctx, "Complete", &blocking_, [this, ctx, req, resp]() -> absl::Status {
    absl::StatusOr<CompleteOutput> out = gateway_->Complete(
        Messages(req->messages()), CallerDeadline(*ctx), [ctx] { return ctx->IsCancelled(); });
    if (!out.ok()) return out.status();
    if (metrics_) {
      metrics_->Record("Complete", out->backend, 1, out->retries, false, out->prompt_tokens,
                       out->completion_tokens, out->latency_ms);
    }
    resp->set_text(out->text);
    resp->set_reasoning(out->reasoning);
    resp->set_prompt_tokens(out->prompt_tokens);
    resp->set_completion_tokens(out->completion_tokens);
    resp->set_latency_ms(out->latency_ms);
    resp->set_retries(out->retries);
    resp->set_backend(out->backend);
    resp->set_finish_reason(out->finish_reason);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* LlmGatewayService::Decide(grpc::CallbackServerContext* ctx,
                                                    const v1::DecideRequest* req,
                                                    v1::DecideReply* resp) {
  return rpc::BlockingUnary(ctx, "Decide", &blocking_, [this, ctx, req, resp]() -> absl::Status {
    absl::StatusOr<DecideInput> in = FromProto(*req);
    if (!in.ok()) return in.status();
    absl::StatusOr<DecideOutput> out =
        gateway_->Decide(*in, CallerDeadline(*ctx), [ctx] { return ctx->IsCancelled(); });
    if (!out.ok()) return out.status();
    if (metrics_) {
      metrics_->Record("Decide", out->backend, out->llm_calls, out->retries, out->fallback,
                       out->prompt_tokens, out->completion_tokens, out->latency_ms);
    }
    ToProto(*out, resp);
    return absl::OkStatus();
  });
}

grpc::ServerUnaryReactor* LlmGatewayService::CompilePreference(
    grpc::CallbackServerContext* ctx, const v1::CompilePreferenceRequest* req,
    v1::CompilePreferenceReply* resp) {
  return rpc::BlockingUnary(
      ctx, "CompilePreference", &blocking_, [this, ctx, req, resp]() -> absl::Status {
        absl::StatusOr<PreferenceCompileOutput> out = gateway_->CompilePreference(
            req->text(), CallerDeadline(*ctx), [ctx] { return ctx->IsCancelled(); });
        if (!out.ok()) return out.status();
        if (metrics_) {
          metrics_->Record("CompilePreference", out->backend, out->llm_calls, out->retries,
                           out->fallback, out->prompt_tokens, out->completion_tokens,
                           out->latency_ms);
        }
        ToProto(*out, resp);
        return absl::OkStatus();
      });
}

}  // namespace helm
