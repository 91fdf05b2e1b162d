#include "services/llm_gateway/openai_client.h"

#include <curl/curl.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <random>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/cord.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "common/utf8.h"
#include "nlohmann/json.hpp"
#include "services/llm_gateway/answer.h"

namespace helm {
namespace {

using Json = nlohmann::json;

// The least time left before the caller's deadline that an attempt (or a retry after a wait) is
// started with.
constexpr int64_t kMinAttemptMs = 50;

// One HTTP exchange.
struct Exchange {
  CURLcode curl = CURLE_OK;
  long http = 0;
  std::string body;
  std::string curl_error;
  int retry_after_ms = -1;  // from a Retry-After header (seconds or an HTTP date), if any
  std::string location;     // from a Location header (a redirect), if any
  bool too_large = false;
};

struct WriteState {
  std::string* body;
  size_t limit;
  bool* too_large;
};

size_t OnBody(char* data, size_t size, size_t n, void* user) {
  auto* w = static_cast<WriteState*>(user);
  if (w->body->size() + size * n > w->limit) {
    *w->too_large = true;
    return 0;  // aborts the transfer (CURLE_WRITE_ERROR)
  }
  w->body->append(data, size * n);
  return size * n;
}

size_t OnHeader(char* data, size_t size, size_t n, void* user) {
  auto* ex = static_cast<Exchange*>(user);
  const absl::string_view line(data, size * n);
  if (absl::StartsWithIgnoreCase(line, "retry-after:")) {
    const std::string value(absl::StripAsciiWhitespace(line.substr(12)));
    int64_t seconds = -1;
    if (!absl::SimpleAtoi(value, &seconds)) {
      // An HTTP date ("Wed, 21 Oct 2026 07:28:00 GMT"): the wait until then.
      const time_t when = curl_getdate(value.c_str(), nullptr);
      if (when != -1) seconds = std::max<int64_t>(0, when - time(nullptr));
    }
    // A day at most: no int overflow (a wait over max_backoff_ms is not waited for anyway).
    if (seconds >= 0)
      ex->retry_after_ms = static_cast<int>(std::min<int64_t>(seconds, 86400) * 1000);
  } else if (absl::StartsWithIgnoreCase(line, "location:")) {
    ex->location = std::string(absl::StripAsciiWhitespace(line.substr(9)));
  }
  return size * n;
}

void InitCurlOnce() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

// libcurl's progress callback: non-zero aborts the transfer (CURLE_ABORTED_BY_CALLBACK).
int OnProgress(void* cancelled, curl_off_t, curl_off_t, curl_off_t, curl_off_t) {
  const auto* c = static_cast<const Cancelled*>(cancelled);
  return *c && (*c)() ? 1 : 0;
}

Exchange Post(const std::string& url, const std::string& api_key, const std::string& payload,
              const OpenAiOptions& o, const Cancelled& cancelled) {
  InitCurlOnce();
  Exchange ex;
  CURL* curl = curl_easy_init();
  if (curl == nullptr) {
    ex.curl = CURLE_FAILED_INIT;
    ex.curl_error = "curl_easy_init failed";
    return ex;
  }
  char error[CURL_ERROR_SIZE] = {0};
  curl_slist* headers = curl_slist_append(nullptr, "Content-Type: application/json");
  headers = curl_slist_append(headers, "Accept: application/json");
  if (!api_key.empty()) {
    headers = curl_slist_append(headers, ("Authorization: Bearer " + api_key).c_str());
  }
  WriteState w{&ex.body, o.max_response_bytes, &ex.too_large};
  curl_easy_setopt(curl, CURLOPT_URL, url.c_str());
  curl_easy_setopt(curl, CURLOPT_HTTPHEADER, headers);
  curl_easy_setopt(curl, CURLOPT_POSTFIELDS, payload.data());
  curl_easy_setopt(curl, CURLOPT_POSTFIELDSIZE_LARGE, static_cast<curl_off_t>(payload.size()));
  curl_easy_setopt(curl, CURLOPT_TIMEOUT_MS, static_cast<long>(o.timeout_ms));
  curl_easy_setopt(curl, CURLOPT_CONNECTTIMEOUT_MS, static_cast<long>(o.timeout_ms));
  curl_easy_setopt(curl, CURLOPT_NOSIGNAL, 1L);
  curl_easy_setopt(curl, CURLOPT_ERRORBUFFER, error);
  curl_easy_setopt(curl, CURLOPT_WRITEFUNCTION, OnBody);
  curl_easy_setopt(curl, CURLOPT_WRITEDATA, &w);
  if (cancelled) {  // called about once a second, and on every transfer of data
    curl_easy_setopt(curl, CURLOPT_NOPROGRESS, 0L);
    curl_easy_setopt(curl, CURLOPT_XFERINFOFUNCTION, OnProgress);
    curl_easy_setopt(curl, CURLOPT_XFERINFODATA, const_cast<Cancelled*>(&cancelled));
  }
  curl_easy_setopt(curl, CURLOPT_HEADERFUNCTION, OnHeader);
  curl_easy_setopt(curl, CURLOPT_HEADERDATA, &ex);
  curl_easy_setopt(curl, CURLOPT_USERAGENT, "helm-llm-gateway/1");
  ex.curl = curl_easy_perform(curl);
  curl_easy_getinfo(curl, CURLINFO_RESPONSE_CODE, &ex.http);
  ex.curl_error = error[0] ? error : curl_easy_strerror(ex.curl);
  curl_slist_free_all(headers);
  curl_easy_cleanup(curl);
  return ex;
}

// Text from the endpoint, for a message: the key taken out first, then cut short (cut first, a
// key across the cut would survive in part), control characters escaped (a reply's "\n…" must
// not start a log line of its own).
using Redactor = std::function<std::string(std::string)>;
std::string Quote(const Redactor& redact, const std::string& text, size_t max_bytes) {
  return Printable(redact(text), max_bytes);
}

// The endpoint's own error message from an OpenAI-style error body, or the start of the body.
std::string ErrorMessage(const std::string& body, const Redactor& redact) {
  Json j = Json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j.is_object() && j.contains("error")) {
    const Json& e = j["error"];
    if (e.is_object() && e.contains("message") && e["message"].is_string()) {
      return Quote(redact, e["message"].get<std::string>(), 300);
    }
    if (e.is_string()) return Quote(redact, e.get<std::string>(), 300);
  }
  return Quote(redact, body, 200);
}

// A count the endpoint reports: 0 when it is missing or negative, at most INT32_MAX (a reply's
// "2^40 tokens" is not read as 0 by an overflow).
int IntOr(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) return 0;
  const Json& v = j[key];
  if (v.is_number_unsigned()) {
    return static_cast<int>(std::min<uint64_t>(v.get<uint64_t>(), INT32_MAX));
  }
  if (v.is_number_integer()) {
    return static_cast<int>(std::clamp<int64_t>(v.get<int64_t>(), 0, INT32_MAX));
  }
  if (v.is_number_float()) {  // 2^70 is parsed as a double
    const double d = v.get<double>();
    return d >= INT32_MAX ? INT32_MAX : d > 0 ? static_cast<int>(d) : 0;
  }
  return 0;
}

absl::StatusOr<ChatReply> ParseCompletion(const std::string& body, const Redactor& redact) {
  Json j = Json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) {
    return absl::DataLossError(
        absl::StrCat("the endpoint's reply is not JSON: ", Quote(redact, body, 120)));
  }
  if (!j.contains("choices") || !j["choices"].is_array() || j["choices"].empty() ||
      !j["choices"][0].is_object() || !j["choices"][0].contains("message") ||
      !j["choices"][0]["message"].is_object()) {
    return absl::DataLossError("the endpoint's reply has no choices[0].message");
  }
  const Json& message = j["choices"][0]["message"];
  ChatReply r;
  const Json content = message.contains("content") ? message["content"] : Json();
  if (content.is_string()) {
    r.raw = content.get<std::string>();
  } else if (content.is_array()) {
    // Content parts ([{"type": "text", "text": …}, …]): their text, in order.
    for (const Json& part : content) {
      if (part.is_object() && part.contains("text") && part["text"].is_string()) {
        r.raw += part["text"].get<std::string>();
      }
    }
  } else if (message.contains("refusal") && message["refusal"].is_string()) {
    return absl::DataLossError(absl::StrCat(
        "the model refused: ", Quote(redact, message["refusal"].get<std::string>(), 200)));
  } else if (!content.is_null() || !message.contains("reasoning_content")) {
    // null content is a reasoning model that ran out of tokens while thinking (its reasoning is
    // kept below); anything else is not an answer.
    return absl::DataLossError(
        absl::StrCat("the endpoint's reply has no text in "
                     "choices[0].message.content (it is ",
                     content.is_null() ? "missing or null" : content.type_name(), ")"));
  }
  SplitAnswer split = SplitThink(r.raw);
  r.content = std::move(split.answer);
  if (message.contains("reasoning_content") && message["reasoning_content"].is_string()) {
    r.reasoning = message["reasoning_content"].get<std::string>();
  }
  if (!split.reasoning.empty()) {
    r.reasoning = r.reasoning.empty() ? split.reasoning : r.reasoning + "\n\n" + split.reasoning;
  }
  if (j["choices"][0].contains("finish_reason") && j["choices"][0]["finish_reason"].is_string()) {
    r.finish_reason = Printable(j["choices"][0]["finish_reason"].get<std::string>(), 40);
  }
  if (j.contains("usage")) {
    r.prompt_tokens = IntOr(j["usage"], "prompt_tokens");
    r.completion_tokens = IntOr(j["usage"], "completion_tokens");
  }
  return r;
}

// base_url, checked by libcurl's own URL parser: what it would send to, so that a bad URL is an
// error at start rather than on every request. Credentials, a query or a fragment are refused
// (the key goes in api_key, kept out of logs; "/chat/completions" is appended to the path).
absl::Status CheckBaseUrl(const std::string& url) {
  const std::string example = " (for example https://api.deepseek.com or http://127.0.0.1:8080/v1)";
  // Never quote credentials back: the URL as given is named only when it has none.
  const bool has_at = url.find('@') != std::string::npos;
  const std::string named = has_at ? "the URL" : absl::StrCat("'", Utf8Prefix(url, 200), "'");
  if (!absl::StartsWith(url, "http://") && !absl::StartsWith(url, "https://")) {
    return absl::InvalidArgumentError(
        absl::StrCat("base_url: ", named, " is not an http:// or https:// URL", example));
  }
  CURLU* h = curl_url();
  if (h == nullptr) return absl::ResourceExhaustedError("base_url: out of memory");
  struct Free {
    CURLU* h;
    ~Free() { curl_url_cleanup(h); }
  } free_h{h};
  if (CURLUcode rc = curl_url_set(h, CURLUPART_URL, url.c_str(), 0); rc != CURLUE_OK) {
    return absl::InvalidArgumentError(absl::StrCat("base_url: ", named, " is not a valid URL (",
                                                   curl_url_strerror(rc), ")", example));
  }
  auto has = [&](CURLUPart part) {
    char* v = nullptr;
    const bool present = curl_url_get(h, part, &v, 0) == CURLUE_OK && v != nullptr && *v != 0;
    curl_free(v);
    return present;
  };
  if (has(CURLUPART_USER) || has(CURLUPART_PASSWORD)) {
    return absl::InvalidArgumentError(
        "base_url: credentials in the URL (user:password@) are not accepted; give the key as "
        "llm_api_key (HELM_LLM_API_KEY, or llm_api_key_file), which is kept out of logs and "
        "replies");
  }
  if (!has(CURLUPART_HOST)) {
    return absl::InvalidArgumentError(absl::StrCat("base_url: ", named, " names no host", example));
  }
  if (has(CURLUPART_QUERY) || has(CURLUPART_FRAGMENT)) {
    return absl::InvalidArgumentError(
        absl::StrCat("base_url: ", named,
                     " has a query (?…) or a fragment (#…); give the API's base path "
                     "only, \"/chat/completions\" is appended to it",
                     example));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<OpenAiClient> OpenAiClient::Create(OpenAiOptions o) {
  if (absl::Status s = CheckBaseUrl(o.base_url); !s.ok()) return s;
  if (o.model.empty()) return absl::InvalidArgumentError("model: required (e.g. deepseek-chat)");
  if (o.timeout_ms <= 0) return absl::InvalidArgumentError("timeout_ms: must be > 0");
  if (o.retries < 0) return absl::InvalidArgumentError("retries: must be >= 0");
  if (o.backoff_ms < 0 || o.max_backoff_ms < 0) {
    return absl::InvalidArgumentError("backoff_ms, max_backoff_ms: must be >= 0");
  }
  if (!(o.temperature >= 0 && o.temperature <= 2)) {
    return absl::InvalidArgumentError("temperature: must be within 0..2");
  }
  if (o.max_tokens < 1) return absl::InvalidArgumentError("max_tokens: must be >= 1");
  if (o.max_response_bytes < 1024) {
    return absl::InvalidArgumentError("max_response_bytes: must be >= 1024");
  }
  if (o.response_format != "json_schema" && o.response_format != "json_object" &&
      o.response_format != "none") {
    return absl::InvalidArgumentError(
        absl::StrCat("response_format: '", o.response_format,
                     "' is none of json_schema (OpenAI, vLLM, llama.cpp server, recent Ollama), "
                     "json_object (DeepSeek) or none (the schema only in the prompt)"));
  }
  while (absl::EndsWith(o.base_url, "/")) o.base_url.pop_back();
  return OpenAiClient(std::move(o));
}

std::string OpenAiClient::url() const { return options_.base_url + "/chat/completions"; }

std::string OpenAiClient::Redact(std::string text) const {
  if (options_.api_key.empty()) return text;
  return absl::StrReplaceAll(text, {{options_.api_key, "[redacted]"}});
}

absl::StatusOr<ChatReply> OpenAiClient::Chat(const std::vector<ChatTurn>& messages,
                                             int* retries_out, const std::string& response_format,
                                             Deadline deadline, const Cancelled& cancelled) const {
  if (messages.empty()) return absl::InvalidArgumentError("messages: must not be empty");
  Json request = {{"model", options_.model},
                  {"temperature", options_.temperature},
                  {"max_tokens", options_.max_tokens},
                  {"stream", false}};
  if (!response_format.empty()) {
    Json format = Json::parse(response_format, nullptr, /*allow_exceptions=*/false);
    if (!format.is_object()) {
      return absl::InvalidArgumentError("response_format: not a JSON object");
    }
    request["response_format"] = std::move(format);
  }
  Json& msgs = request["messages"] = Json::array();
  for (const ChatTurn& m : messages) msgs.push_back({{"role", m.role}, {"content", m.content}});
  const std::string payload = request.dump(-1, ' ', false, Json::error_handler_t::replace);

  thread_local std::mt19937 rng(std::random_device{}());
  const auto t0 = std::chrono::steady_clock::now();
  int retries = 0;
  std::string last_cause;
  bool endpoint_failed = false;  // an attempt failed on the endpoint's side (not cut short)
  double backoff = options_.backoff_ms;
  // Milliseconds left before the caller's deadline (a day when there is none).
  auto left_ms = [&]() -> int64_t {
    if (deadline == kNoDeadline) return int64_t{86400000};
    return std::chrono::duration_cast<std::chrono::milliseconds>(deadline -
                                                                 std::chrono::steady_clock::now())
        .count();
  };
  auto out_of_time = [&](int attempts) {
    if (retries_out) *retries_out = retries;
    absl::Status s = absl::DeadlineExceededError(absl::StrCat(
        "the caller's deadline leaves no time for another request to ", url(), " (", attempts,
        " attempt(s) made", last_cause.empty() ? "" : "; last: ", last_cause, ")"));
    // An attempt failed on the endpoint's side (a refused connection, a 5xx, no reply within
    // timeout_ms): a sign of its health, which the breaker counts, though the caller's deadline
    // ended the call. An attempt the caller's deadline cut short is none: a slow endpoint and an
    // impatient caller would shut the model off for every other caller.
    if (endpoint_failed) s.SetPayload(kEndpointFailedPayload, absl::Cord("1"));
    return s;
  };
  const Redactor redact = [this](std::string text) { return Redact(std::move(text)); };
  auto gave_up = [&] {
    if (retries_out) *retries_out = retries;
    return absl::CancelledError(
        absl::StrCat("the caller gave up; the request to ", url(), " was abandoned"));
  };
  for (int attempt = 0;; ++attempt) {
    const int64_t left = left_ms();
    if (left < kMinAttemptMs) return out_of_time(attempt);
    OpenAiOptions o = options_;
    const bool cut = left < o.timeout_ms;
    if (cut) o.timeout_ms = static_cast<int>(left);
    if (cancelled && cancelled()) return gave_up();
    const Exchange ex = Post(url(), options_.api_key, payload, o, cancelled);
    if (ex.curl == CURLE_ABORTED_BY_CALLBACK) return gave_up();
    int wait_ms = -1;  // -1: not retryable
    if (ex.too_large) {
      if (retries_out) *retries_out = retries;
      return absl::ResourceExhaustedError(
          absl::StrCat("the endpoint's reply exceeds max_response_bytes (",
                       options_.max_response_bytes, " bytes)"));
    }
    if (ex.curl != CURLE_OK) {
      last_cause = ex.curl != CURLE_OPERATION_TIMEDOUT ? Redact(ex.curl_error)
                   : cut ? absl::StrCat("no reply within the ", o.timeout_ms,
                                        " ms the caller's deadline left")
                         : absl::StrCat("no reply within timeout_ms (", o.timeout_ms, " ms)");
      wait_ms = 0;
      // Cut short by the caller's deadline: that deadline ended it, not the endpoint (so it is
      // DEADLINE_EXCEEDED, and no sign of a dead endpoint for the breaker).
      if (cut && ex.curl == CURLE_OPERATION_TIMEDOUT) return out_of_time(attempt + 1);
      endpoint_failed = true;
    } else if (ex.http == 200) {
      absl::StatusOr<ChatReply> r = ParseCompletion(ex.body, redact);
      if (retries_out) *retries_out = retries;
      if (!r.ok())
        return absl::Status(r.status().code(), Redact(std::string(r.status().message())));
      r->retries = retries;
      r->latency_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      return r;
    } else if (ex.http == 429 || ex.http == 408 || ex.http >= 500) {
      last_cause = absl::StrCat("HTTP ", ex.http, ": ", ErrorMessage(ex.body, redact));
      endpoint_failed = true;
      wait_ms = ex.http == 429 && ex.retry_after_ms >= 0 ? ex.retry_after_ms : 0;
      if (wait_ms > options_.max_backoff_ms) {
        // Waiting less than asked would be refused again; waiting that long holds the caller.
        if (retries_out) *retries_out = retries;
        return absl::UnavailableError(
            absl::StrCat("the endpoint ", url(), " asks to wait ", wait_ms / 1000,
                         " s before the next request (Retry-After), longer than the ",
                         options_.max_backoff_ms / 1000.0, " s the gateway waits at most; ",
                         attempt + 1, " attempt(s) made; last: ", last_cause));
      }
    } else {
      if (retries_out) *retries_out = retries;
      const std::string what = absl::StrCat("the endpoint ", url(), " answered HTTP ", ex.http,
                                            ": ", ErrorMessage(ex.body, redact));
      if (ex.http == 401) {
        return absl::UnauthenticatedError(
            absl::StrCat(what, " (check HELM_LLM_API_KEY or the key file)"));
      }
      if (ex.http == 403) return absl::PermissionDeniedError(what);
      if ((ex.http >= 300 && ex.http < 400) || ex.http == 404 || ex.http == 405) {
        // Not the request's fault: the gateway is pointed at the wrong place (redirects are not
        // followed: the key would go with them).
        return absl::FailedPreconditionError(absl::StrCat(
            what,
            ex.location.empty() ? ""
                                : absl::StrCat(" (it points to ", Quote(redact, ex.location, 200),
                                               "; redirects are not followed)"),
            "; check base_url (llm_base_url in helm-all; requests go to its path + "
            "/chat/completions) and model (",
            Quote(redact, options_.model, 80), ")"));
      }
      return absl::InvalidArgumentError(what);
    }
    if (attempt >= options_.retries) break;
    // Exponential backoff with ±25% jitter; a Retry-After wait replaces it (both capped).
    std::uniform_real_distribution<double> jitter(0.75, 1.25);
    const double ms = wait_ms > 0 ? wait_ms : backoff * jitter(rng);
    const auto sleep_ms = static_cast<int64_t>(std::min<double>(ms, options_.max_backoff_ms));
    if (sleep_ms + kMinAttemptMs > left_ms()) return out_of_time(attempt + 1);
    // The wait, in slices, so that a caller who gives up is not kept waiting.
    for (const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(sleep_ms);
         std::chrono::steady_clock::now() < until;) {
      if (cancelled && cancelled()) return gave_up();
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(
          std::chrono::milliseconds(50), until - std::chrono::steady_clock::now()));
    }
    backoff *= 2;
    ++retries;
  }
  if (retries_out) *retries_out = retries;
  return absl::UnavailableError(absl::StrCat("the endpoint ", url(), " failed ", retries + 1,
                                             " attempt(s); last: ", last_cause));
}

}  // namespace helm
