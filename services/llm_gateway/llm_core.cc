#include "services/llm_gateway/llm_core.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/utf8.h"
#include "services/llm_gateway/answer.h"
#include "services/llm_gateway/preference_answer.h"
#include "spdlog/spdlog.h"

namespace helm {

namespace {

// Compass direction of `to` seen from `from`, +y being north (the project's frame).
std::string Direction(const Point2& from, const Point2& to) {
  const double dx = to.x - from.x, dy = to.y - from.y;
  if (std::hypot(dx, dy) < 1e-9) return "here";
  static const char* kNames[] = {"east", "north-east", "north", "north-west",
                                 "west", "south-west", "south", "south-east"};
  const double a = std::atan2(dy, dx);  // -pi..pi
  const int k = static_cast<int>(std::lround(a / (M_PI / 4))) & 7;
  return kNames[k];
}

// Utility per metre, with a 4 m floor on distance (one lattice step); revisits cost half.
double UtilityPerMetre(const PromptCandidate& c) {
  double score = c.utility / std::max(c.distance_m, 4.0);
  if (c.visited) score *= 0.5;
  return score;
}

// The name of the first region of `regions` that holds p, or nullptr.
const PreferenceRegion* RegionAt(const std::vector<PreferenceRegion>& regions, const Point2& p) {
  for (const PreferenceRegion& r : regions) {
    if (RegionContains(r, {}, p)) return &r;
  }
  return nullptr;
}

std::string Names(const std::vector<PreferenceRegion>& regions) {
  std::string out;
  for (const PreferenceRegion& r : regions)
    absl::StrAppend(&out, out.empty() ? "" : " and ", r.name);
  return out;
}

// The choice of the reasoner without a preference it can act on: utility per metre.
int PlainChoice(const DecideInput& in) {
  int best = -1;
  double best_score = 0;
  for (size_t i = 0; i < in.candidates.size(); ++i) {
    const double score = UtilityPerMetre(in.candidates[i]);
    if (best < 0 || score > best_score) {
      best_score = score;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// How the local reasoner follows a preference (tuned on the 200 DARE maps with the bottom-left and
// top-right corners; docs/BENCHMARKS.md has all four). A node with utility within kNearM of a
// stage's regions may see frontier inside them (the utility range is 16 m): the stage lasts while
// the graph has one. Median D95 ratios (bottom-left, top-right) with kNearFactor 0.5: 16 m 0.73,
// 0.73; 8 m 0.77, 0.76 (4–9 points less distance overhead); inside only 0.87, 0.91 — the last
// stubs, seen from outside, were left for later. Candidates near the regions but outside count
// kNearFactor of their utility per metre: 0.2 gives 0.72, 0.70 at the same overhead; 0.05 gives
// 0.71, 0.67 for 2–4 points more. Heading for a stage no candidate is near yet: graph distance
// plus kHead times the candidate's remaining straight-line distance to its regions, the compiled
// planner's rule (towards the nearest node with utility there instead: the same within 0.01).
constexpr double kNearM = 16.0;
constexpr double kNearFactor = 0.2;
constexpr double kHead = 3.0;

// The choice with a preference in world metres, and the conclusion of the reasoning.
int PreferredChoice(const DecideInput& in, const StructuredPreference& p, std::string* why) {
  const MapBounds world{};  // every region is in metres already
  auto avoided = [&](const Point2& q) { return AnyRegionContains(p.avoid, world, q); };
  // Where utility is left: the graph's nodes, or the candidates when the request has no graph.
  std::vector<Point2> work;
  for (const PromptNode& n : in.nodes) {
    if (n.utility > 0 && !avoided(n.position)) work.push_back(n.position);
  }
  if (in.nodes.empty()) {
    for (const PromptCandidate& c : in.candidates) {
      if (c.utility > 0 && !avoided(c.position)) work.push_back(c.position);
    }
  }
  // The stage in force: the first whose regions still have utility in or near them.
  int stage = -1;
  for (size_t s = 0; s < p.stages.size() && stage < 0; ++s) {
    for (const Point2& q : work) {
      if (DistanceToRegions(p.stages[s].regions, world, q) <= kNearM) {
        stage = static_cast<int>(s);
        break;
      }
    }
  }
  const std::vector<PreferenceRegion>* regions = stage >= 0 ? &p.stages[stage].regions : nullptr;
  // Whether a candidate serves the stage: it has utility, in or near its regions.
  bool serving = false;
  if (regions) {
    for (const PromptCandidate& c : in.candidates) {
      serving |= c.utility > 0 && !avoided(c.position) &&
                 DistanceToRegions(*regions, world, c.position) <= kNearM;
    }
  }
  // A serving candidate counts its region's weight against the stage's heaviest ("mostly the left
  // half, a bit of the right half": one in the right half 0.3 of its utility per metre); near the
  // regions but outside, the nearest one's.
  double heaviest = 0;
  if (regions) {
    for (const PreferenceRegion& r : *regions) heaviest = std::max(heaviest, r.weight);
  }
  auto weight_at = [&](const Point2& q) {
    double w = 0, nearest = std::numeric_limits<double>::infinity();
    for (const PreferenceRegion& r : *regions) {
      const double d = DistanceToRegion(r, world, q);
      if (d < nearest - 1e-9) {
        nearest = d;
        w = r.weight;
      } else if (d <= nearest + 1e-9) {
        w = std::max(w, r.weight);
      }
    }
    return heaviest > 0 ? w / heaviest : 1.0;
  };
  int best = -1;
  double best_score = 0;
  bool best_avoided = true;
  for (size_t i = 0; i < in.candidates.size(); ++i) {
    const PromptCandidate& c = in.candidates[i];
    const bool avoid = avoided(c.position);
    double score = UtilityPerMetre(c);
    if (p.avoid_revisit && c.visited) score *= 0.5;
    if (regions) {
      const double r = DistanceToRegions(*regions, world, c.position);
      if (serving) {
        if (c.utility <= 0 || r > kNearM) continue;  // only the candidates that serve it
        if (r > 0) score *= kNearFactor;
        score *= weight_at(c.position);
      } else {
        score = -(c.distance_m + kHead * r) + 1e-3 * c.utility;
      }
    }
    // An avoided candidate only when nothing else is left.
    if (best < 0 || (best_avoided && !avoid) || (avoid == best_avoided && score > best_score)) {
      best = static_cast<int>(i);
      best_score = score;
      best_avoided = avoid;
    }
  }
  const PromptCandidate& c = in.candidates[best];
  if (regions) {
    const std::string stage_name =
        absl::StrFormat("stage %d of %d (%s)", stage + 1, p.stages.size(), Names(*regions));
    *why = serving ? absl::StrFormat(
                         "Serving %s: (%.1f, %.1f) offers the most unexplored frontier per metre "
                         "in or near it, so the robot should move there.",
                         stage_name, c.position.x, c.position.y)
                   : absl::StrFormat(
                         "Serving %s: no neighbour is near it yet, and (%.1f, %.1f) brings the "
                         "robot closest to it for the distance travelled, so the robot should "
                         "move there.",
                         stage_name, c.position.x, c.position.y);
  } else if (c.utility > 0) {
    *why = absl::StrFormat(
        "%s(%.1f, %.1f) offers the most unexplored frontier per metre travelled, so the robot "
        "should move there.",
        p.stages.empty() ? "" : "No unexplored space is left in or near the preferred regions; ",
        c.position.x, c.position.y);
  } else {
    *why =
        "No neighbour sees unexplored space; the nearest one keeps the robot moving towards the "
        "rest of the graph.";
  }
  if (best_avoided && !p.avoid.empty()) {
    absl::StrAppend(why, " It lies in the avoided ", Names(p.avoid),
                    ", taken only because no other neighbour is left.");
  } else if (!p.avoid.empty()) {
    absl::StrAppend(why, " The ", Names(p.avoid), " stays avoided.");
  }
  return best;
}

}  // namespace

DecideOutput LocalDecide(const DecideInput& in) {
  const auto t0 = std::chrono::steady_clock::now();
  DecideOutput out;
  out.backend = "local";
  const StructuredPreference* p =
      in.preference_regions &&
              (!in.preference_regions->stages.empty() || !in.preference_regions->avoid.empty() ||
               in.preference_regions->avoid_revisit)
          ? &*in.preference_regions
          : nullptr;
  std::string reasoning = absl::StrFormat("The robot is at (%.1f, %.1f). ", in.robot.x, in.robot.y);
  absl::StrAppend(&reasoning, "Checking the ", in.candidates.size(), " neighbouring nodes: ");
  for (const PromptCandidate& c : in.candidates) {
    std::string where;
    if (p) {
      const PreferenceRegion* r = nullptr;
      for (const PreferenceStage& s : p->stages) {
        if (!r) r = RegionAt(s.regions, c.position);
      }
      if (!r) r = RegionAt(p->avoid, c.position);
      if (r) where = absl::StrCat(", in the ", r->name);
    }
    absl::StrAppend(&reasoning,
                    absl::StrFormat("(%.1f, %.1f) to the %s has utility %d at %.2f m%s%s; ",
                                    c.position.x, c.position.y, Direction(in.robot, c.position),
                                    c.utility, c.distance_m, c.visited ? " (visited)" : "", where));
  }
  int best;
  if (p) {
    std::string why;
    best = PreferredChoice(in, *p, &why);
    absl::StrAppend(&reasoning, why);
  } else {
    best = PlainChoice(in);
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
    if (in.preference_regions && in.preference_regions->prioritize_unknown) {
      absl::StrAppend(&reasoning, " (The preference \"", in.preference,
                      "\" asks for unexplored space first, which is what this reasoner weighs "
                      "anyway.)");
    } else if (!in.preference.empty()) {
      absl::StrAppend(&reasoning, " (The preference \"", in.preference,
                      "\" is recorded; this offline reasoner acts on the regions and behaviours "
                      "the rule compiler finds in it, and found none it can steer by.)");
    }
  }
  const PromptCandidate& c = in.candidates[best];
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

absl::StatusOr<LlmGateway> LlmGateway::Create(const LlmGatewayOptions& options) {
  const std::string& backend = options.backend;
  if (backend.empty() || backend == "local") return LlmGateway("local");
  if (backend == "openai") {
    if (options.deadline_reserve_ms < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("deadline_reserve_ms: must be >= 0 (is ", options.deadline_reserve_ms, ")"));
    }
    absl::StatusOr<OpenAiClient> client = OpenAiClient::Create(options.openai);
    if (!client.ok()) return client.status();
    if (options.breaker_failures < 0 || options.breaker_cooldown_ms < 0) {
      return absl::InvalidArgumentError("breaker_failures, breaker_cooldown_ms: must be >= 0");
    }
    LlmGateway g("openai");
    g.openai_ = std::move(*client);
    g.deadline_reserve_ms_ = options.deadline_reserve_ms;
    g.breaker_ = std::make_shared<EndpointBreaker>(
        options.breaker_failures, std::chrono::milliseconds(options.breaker_cooldown_ms));
    return g;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("backend: unknown LLM backend '", backend, "'; known: local, openai"));
}

namespace {

std::string CandidateList(const std::vector<PromptCandidate>& candidates) {
  std::string out;
  for (const PromptCandidate& c : candidates) {
    absl::StrAppend(&out, out.empty() ? "" : ", ",
                    absl::StrFormat("[%.1f, %.1f]", c.position.x, c.position.y));
  }
  return out;
}

// A model's answer or reasoning as kept in a reply (and in the mission's record of every step):
// at most this much. A 3 MB answer, kept whole twice (raw and reasoning), made a Decide reply over
// gRPC's 4 MB limit and failed the mission.
constexpr size_t kMaxKeptAnswerBytes = 32 * 1024;

std::string Kept(const std::string& text) {
  if (text.size() <= kMaxKeptAnswerBytes) return text;
  std::string out = Utf8Prefix(text, kMaxKeptAnswerBytes);
  absl::StrAppend(&out, "\n[… ", text.size() - out.size(), " more bytes not kept]");
  return out;
}

// The answer was cut off by max_tokens: a re-ask with the same budget would be cut off again.
bool CutOff(const ChatReply& r) { return r.finish_reason == "length"; }

// The deadline for the model's attempts: the caller's, less what answering without the model
// takes.
Deadline Reserve(Deadline deadline, int reserve_ms) {
  if (deadline == kNoDeadline) return deadline;
  return deadline - std::chrono::milliseconds(reserve_ms);
}

}  // namespace

absl::StatusOr<DecideOutput> LlmGateway::Decide(const DecideInput& input, Deadline deadline,
                                                const Cancelled& cancelled) const {
  if (input.candidates.empty()) {
    return absl::InvalidArgumentError("candidates: at least one candidate node is needed");
  }
  for (size_t i = 0; i < input.candidates.size(); ++i) {
    const PromptCandidate& c = input.candidates[i];
    if (c.utility < 0 || !std::isfinite(c.distance_m) || c.distance_m < 0 ||
        !std::isfinite(c.position.x) || !std::isfinite(c.position.y)) {
      return absl::InvalidArgumentError(
          absl::StrCat("candidates[", i,
                       "]: utility must be >= 0 and distance_m and position finite (distance "
                       ">= 0); got utility ",
                       c.utility, ", distance_m ", c.distance_m));
    }
  }
  if (!openai_) {
    DecideOutput local = LocalDecide(input);
    local.llm_calls = 1;  // the built-in reasoner stands in for the model
    return local;
  }
  if (input.messages.empty()) return absl::InvalidArgumentError("messages: must not be empty");

  const auto t0 = std::chrono::steady_clock::now();
  DecideOutput out;
  out.backend = "openai";
  std::vector<ChatTurn> messages = input.messages;
  std::string failure;
  const std::optional<std::string> refused = breaker_->Refusal();
  if (refused) failure = *refused;
  for (int ask = 0; !refused && ask < 2; ++ask) {
    int retries = 0;
    absl::StatusOr<ChatReply> reply =
        openai_->Chat(messages, &retries, "", Reserve(deadline, deadline_reserve_ms_), cancelled);
    ++out.llm_calls;
    out.retries += retries;
    if (reply.status().code() == absl::StatusCode::kCancelled) return reply.status();
    Record(reply.status());
    if (!reply.ok()) {
      failure = std::string(reply.status().message());
      break;  // the endpoint itself failed: asking again would fail the same way
    }
    out.prompt_tokens += reply->prompt_tokens;
    out.completion_tokens += reply->completion_tokens;
    // Every answer the model gave is kept: a re-asked one after the first.
    absl::StrAppend(&out.raw_answer, out.raw_answer.empty() ? "" : "\n\n[re-asked]\n\n",
                    Kept(openai_->Redact(reply->raw)));
    out.reasoning =
        Kept(openai_->Redact(reply->reasoning.empty() ? reply->content : reply->reasoning));
    const std::optional<Point2> p = ExtractCoordinate(reply->content);
    const int k = p ? MatchCandidate(*p, input.candidates) : -1;
    if (k >= 0) {
      out.choice = input.candidates[k].position;
      out.latency_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      return out;
    }
    failure =
        p ? absl::StrFormat("the answer named (%.2f, %.2f), which is not a candidate", p->x, p->y)
          : "the answer named no coordinate";
    if (!p && CutOff(*reply)) {
      failure =
          absl::StrCat("the answer was cut off at max_tokens (", openai_->options().max_tokens,
                       ") before it named a node (finish_reason \"length\"; raise "
                       "max_tokens, llm_max_tokens in helm-all, for a model that reasons at "
                       "length)");
      break;  // asked again with the same budget, it would be cut off again
    }
    // The answer without its reasoning (DeepSeek refuses reasoning sent back to it).
    messages.push_back({"assistant", reply->content});
    messages.push_back(
        {"user", absl::StrCat("Your answer did not name one of the candidate nodes (", failure,
                              "). Reply with exactly one of these coordinates, as {\"next\": [x, "
                              "y]}: ",
                              CandidateList(input.candidates))});
  }
  // The local reasoner decides; the model's figures stay in the output.
  failure = Printable(failure);  // (an endpoint's text: one log line, whatever it holds)
  spdlog::warn("llm_gateway: the local reasoner decides this step after {} call(s): {}",
               out.llm_calls, failure);
  DecideOutput local = LocalDecide(input);
  local.backend = "openai";
  local.fallback = true;
  local.fallback_reason = failure;
  local.llm_calls = out.llm_calls;
  local.retries = out.retries;
  local.prompt_tokens = out.prompt_tokens;
  local.completion_tokens = out.completion_tokens;
  // What the model said (nothing, when the endpoint failed), not the local reasoner's text.
  local.raw_answer = out.raw_answer;
  local.latency_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return local;
}

absl::StatusOr<PreferenceCompileOutput> LlmGateway::CompilePreference(
    const std::string& text, Deadline deadline, const Cancelled& cancelled) const {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed_ms = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  // Words that cannot be a preference at all (too long, not UTF-8, blank) go to no model.
  if (absl::Status s = CheckPreferenceText(text); !s.ok()) return s;
  PreferenceCompileOutput out;
  out.backend = backend_;
  std::string failure;
  // Empty words need no model: the rule compiler says what is accepted.
  const std::optional<std::string> refused =
      openai_ ? breaker_->Refusal() : std::optional<std::string>();
  if (refused) failure = absl::StrCat("the endpoint was not asked: ", *refused);
  if (openai_ && !refused && !absl::StripAsciiWhitespace(text).empty()) {
    const std::string& mode = openai_->options().response_format;
    int retries = 0;
    absl::StatusOr<ChatReply> reply =
        openai_->Chat(PreferenceMessages(text, mode), &retries, PreferenceResponseFormat(mode),
                      Reserve(deadline, deadline_reserve_ms_), cancelled);
    out.llm_calls = 1;
    out.retries = retries;
    if (reply.status().code() == absl::StatusCode::kCancelled) return reply.status();
    Record(reply.status());
    if (!reply.ok()) {
      failure = absl::StrCat("the endpoint failed: ", reply.status().message());
    } else {
      out.prompt_tokens = reply->prompt_tokens;
      out.completion_tokens = reply->completion_tokens;
      out.raw_answer = Kept(openai_->Redact(reply->raw));
      absl::StatusOr<StructuredPreference> p = ReadPreferenceAnswer(reply->content, text);
      if (p.ok()) {
        // Names and unused words go into the reply: the key taken out of what was read (a key
        // spelt with JSON escapes, "\u0073k-…", is whole only after decoding), and no control
        // characters (they are printed: understood, events). A failure is redacted below.
        auto clean = [&](std::string& t) { t = Printable(openai_->Redact(t)); };
        for (PreferenceStage& stage : p->stages) {
          for (PreferenceRegion& r : stage.regions) clean(r.name);
        }
        for (PreferenceRegion& r : p->avoid) clean(r.name);
        for (std::string& w : p->unused) clean(w);
        out.structured = std::move(*p);
        out.source = "llm";
        out.latency_ms = elapsed_ms();
        return out;
      }
      failure = Printable(openai_->Redact(std::string(p.status().message())));
      if (CutOff(*reply)) {
        absl::StrAppend(&failure, " (the answer was cut off at max_tokens, ",
                        openai_->options().max_tokens, ": finish_reason \"length\")");
      }
    }
  }
  absl::StatusOr<StructuredPreference> rules = ::helm::CompilePreference(text);
  if (!rules.ok()) {
    if (failure.empty()) return rules.status();
    return absl::InvalidArgumentError(
        absl::StrCat(rules.status().message(),
                     " (the language model gave nothing usable either: ", failure, ")"));
  }
  if (!failure.empty()) {
    spdlog::warn("llm_gateway: the rule compiler compiles the preference after {} call(s): {}",
                 out.llm_calls, failure);
    out.fallback = true;
    out.fallback_reason = failure;
  }
  out.structured = std::move(*rules);
  out.source = "rules";
  out.latency_ms = elapsed_ms();
  return out;
}

void LlmGateway::Record(const absl::Status& status) const {
  if (status.code() == absl::StatusCode::kUnavailable ||
      (status.code() == absl::StatusCode::kDeadlineExceeded &&
       status.GetPayload(kEndpointFailedPayload).has_value())) {
    if (breaker_->Failed(std::string(status.message()))) {
      spdlog::warn("llm_gateway: {}", breaker_->Refusal().value_or("the breaker opened"));
    }
  } else if (status.ok() || status.code() == absl::StatusCode::kDataLoss) {
    // It answered (a reply that is not a completion is still one).
    if (breaker_->Answered()) spdlog::info("llm_gateway: the endpoint answers again");
  }
}

absl::StatusOr<CompleteOutput> LlmGateway::Complete(const std::vector<ChatTurn>& messages,
                                                    Deadline deadline,
                                                    const Cancelled& cancelled) const {
  if (messages.empty()) return absl::InvalidArgumentError("messages: must not be empty");
  // What goes to the endpoint is checked here, not by the endpoint: a role it does not know, or a
  // conversation of megabytes, is the caller's mistake, and forwarding it would spend a model call
  // (and the breaker's patience) on it.
  constexpr size_t kMaxMessages = 256;
  constexpr size_t kMaxContentBytes = 1 << 20;
  if (messages.size() > kMaxMessages) {
    return absl::InvalidArgumentError(
        absl::StrCat("messages: ", messages.size(), "; at most ", kMaxMessages));
  }
  size_t bytes = 0;
  for (size_t i = 0; i < messages.size(); ++i) {
    const std::string& role = messages[i].role;
    if (role != "system" && role != "developer" && role != "user" && role != "assistant") {
      return absl::InvalidArgumentError(
          absl::StrCat("messages[", i, "].role: '", Utf8Abbrev(role),
                       "' is none of system, developer, user, assistant"));
    }
    bytes += messages[i].content.size();
  }
  if (bytes > kMaxContentBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("messages: ", bytes, " bytes of content; at most ", kMaxContentBytes));
  }
  if (!openai_) {
    return absl::FailedPreconditionError(
        "the local backend only decides among candidates (use Decide); Complete needs an "
        "OpenAI-compatible backend");
  }
  if (std::optional<std::string> refused = breaker_->Refusal()) {
    return absl::UnavailableError(*refused);
  }
  // (The reserve: the gateway's own explanation of a deadline reaches the caller before it.)
  absl::StatusOr<ChatReply> reply =
      openai_->Chat(messages, nullptr, "", Reserve(deadline, deadline_reserve_ms_), cancelled);
  Record(reply.status());
  if (!reply.ok()) return reply.status();
  CompleteOutput out;
  out.finish_reason = reply->finish_reason;
  out.text = openai_->Redact(reply->content);
  out.reasoning = openai_->Redact(reply->reasoning);
  out.prompt_tokens = reply->prompt_tokens;
  out.completion_tokens = reply->completion_tokens;
  out.latency_ms = reply->latency_ms;
  out.retries = reply->retries;
  out.backend = "openai";
  return out;
}

}  // namespace helm
