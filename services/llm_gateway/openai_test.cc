// The openai backend against a scripted OpenAI-compatible server on loopback.
#include <chrono>

#include "common/utf8.h"
#include "gtest/gtest.h"
#include "services/llm_gateway/llm_core.h"
#include "services/llm_gateway/testing/fake_openai_server.h"

namespace helm {
namespace {

using test_support::Completion;
using test_support::FakeOpenAiServer;
using test_support::FakeReply;

constexpr char kKey[] = "sk-test-5ecret-key-0123456789";

OpenAiOptions Options(const std::string& base_url) {
  OpenAiOptions o;
  o.base_url = base_url;
  o.model = "fake-model";
  o.api_key = kKey;
  o.timeout_ms = 2000;
  o.retries = 2;
  o.backoff_ms = 10;
  return o;
}

LlmGateway Gateway(const std::string& base_url, OpenAiOptions o) {
  o.base_url = base_url;
  absl::StatusOr<LlmGateway> g = LlmGateway::Create({.backend = "openai", .openai = o});
  EXPECT_TRUE(g.ok()) << g.status();
  return std::move(*g);
}

DecideInput Input() {
  DecideInput in;
  in.messages = {{"system", "You explore."}, {"user", "Pick a neighbour."}};
  in.candidates.resize(2);
  in.candidates[0].position = {4, 8};
  in.candidates[0].utility = 3;
  in.candidates[0].distance_m = 4;
  in.candidates[1].position = {8, 4};
  in.candidates[1].utility = 9;
  in.candidates[1].distance_m = 4;
  in.robot = {4, 4};
  return in;
}

void ExpectNoKey(const std::string& text) { EXPECT_EQ(text.find(kKey), std::string::npos) << text; }

TEST(OpenAiTest, ACorrectAnswerIsTheChoice) {
  FakeOpenAiServer server(
      {Completion("The bottom-left is unexplored; go to [4.0, 8.0].", "", 321, 17)});
  LlmGateway g = Gateway(server.base_url(), Options(""));
  absl::StatusOr<DecideOutput> d = g.Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->choice, (Point2{4, 8}));
  EXPECT_FALSE(d->fallback);
  EXPECT_EQ(d->llm_calls, 1);
  EXPECT_EQ(d->retries, 0);
  EXPECT_EQ(d->prompt_tokens, 321);
  EXPECT_EQ(d->completion_tokens, 17);
  EXPECT_EQ(d->backend, "openai");
  ASSERT_EQ(server.requests().size(), 1u);
  const auto r = server.requests()[0];
  EXPECT_NE(r.head.find("POST /v1/chat/completions"), std::string::npos) << r.head;
  EXPECT_NE(r.head.find(std::string("Authorization: Bearer ") + kKey), std::string::npos);
  EXPECT_NE(r.body.find("\"model\":\"fake-model\""), std::string::npos) << r.body;
  EXPECT_NE(r.body.find("Pick a neighbour."), std::string::npos);
}

TEST(OpenAiTest, DeepSeekReasoningContentIsTheReasoning) {
  FakeOpenAiServer server(
      {Completion(R"({"next": [8, 4]})", "Utility 9 beats 3 at the same distance.")});
  absl::StatusOr<DecideOutput> d = Gateway(server.base_url(), Options("")).Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->choice, (Point2{8, 4}));
  EXPECT_EQ(d->reasoning, "Utility 9 beats 3 at the same distance.");
  EXPECT_FALSE(d->fallback);
}

TEST(OpenAiTest, ThinkBlocksAreReasoningAndTheirCoordinatesAreIgnored) {
  FakeOpenAiServer server(
      {Completion("<think>Maybe (4, 8)? No: (8, 4) has more.</think>\nAnswer: (8, 4)")});
  absl::StatusOr<DecideOutput> d = Gateway(server.base_url(), Options("")).Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->choice, (Point2{8, 4}));
  EXPECT_EQ(d->reasoning, "Maybe (4, 8)? No: (8, 4) has more.");
}

TEST(OpenAiTest, ANonCandidateIsReaskedOnceWithACorrection) {
  FakeOpenAiServer server({Completion("Go to [100, 100]."), Completion("Sorry: [4, 8].")});
  absl::StatusOr<DecideOutput> d = Gateway(server.base_url(), Options("")).Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->choice, (Point2{4, 8}));
  EXPECT_FALSE(d->fallback);
  EXPECT_EQ(d->llm_calls, 2);
  ASSERT_EQ(server.requests().size(), 2u);
  const std::string& second = server.requests()[1].body;
  EXPECT_NE(second.find("Go to [100, 100]."), std::string::npos);  // its own answer, as assistant
  EXPECT_NE(second.find("not a candidate"), std::string::npos) << second;
  EXPECT_NE(second.find("[4.0, 8.0], [8.0, 4.0]"), std::string::npos) << second;
}

TEST(OpenAiTest, GarbageTwiceFallsBackToTheLocalReasoner) {
  FakeOpenAiServer server({Completion("I like turtles."), Completion("Still turtles.")});
  absl::StatusOr<DecideOutput> d = Gateway(server.base_url(), Options("")).Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_TRUE(d->fallback);
  EXPECT_EQ(d->llm_calls, 2);
  EXPECT_EQ(d->choice, LocalDecide(Input()).choice);
  EXPECT_NE(d->fallback_reason.find("no coordinate"), std::string::npos) << d->fallback_reason;
  EXPECT_EQ(d->raw_answer, "I like turtles.\n\n[re-asked]\n\nStill turtles.");  // both, in order
}

TEST(OpenAiTest, TooManyRequestsHonoursRetryAfter) {
  FakeOpenAiServer server(
      {FakeReply{429, R"({"error":{"message":"rate limited"}})", {{"Retry-After", "1"}}},
       Completion("[4, 8]")});
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<DecideOutput> d = Gateway(server.base_url(), Options("")).Decide(Input());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->retries, 1);
  EXPECT_FALSE(d->fallback);
  EXPECT_GE(s, 0.9) << "Retry-After: 1 was not honoured (backoff is 10 ms)";
}

TEST(OpenAiTest, AServerErrorIsRetried) {
  FakeOpenAiServer server(
      {FakeReply{500, R"({"error":{"message":"overloaded"}})"}, Completion("[8, 4]")});
  absl::StatusOr<DecideOutput> d = Gateway(server.base_url(), Options("")).Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->choice, (Point2{8, 4}));
  EXPECT_EQ(d->retries, 1);
  EXPECT_EQ(server.requests().size(), 2u);
}

TEST(OpenAiTest, AReplySlowerThanTheTimeoutIsRetried) {
  FakeReply slow = Completion("[100, 100]");
  slow.delay_ms = 6000;
  FakeOpenAiServer server({slow, Completion("[8, 4]")});
  OpenAiOptions o = Options("");
  o.timeout_ms = 1000;  // the retry's whole exchange must fit in it, on a loaded machine too
  absl::StatusOr<DecideOutput> d = Gateway(server.base_url(), o).Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->choice, (Point2{8, 4}));
  EXPECT_EQ(d->retries, 1);

  // Always too slow: Complete reports UNAVAILABLE naming the timeout.
  FakeOpenAiServer never({slow});
  absl::StatusOr<CompleteOutput> c = Gateway(never.base_url(), o).Complete(Input().messages);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(c.status().message().find("timeout_ms"), std::string::npos) << c.status();
}

TEST(OpenAiTest, TheCallersDeadlineEndsTheAttemptsInTimeForTheFallback) {
  // Every reply takes 3 s; 2 s per attempt and 2 retries would take over 6 s. With 1 s left the
  // attempt is cut short and the local reasoner answers, before the first reply would come.
  FakeReply slow = Completion("[4, 8]");
  slow.delay_ms = 3000;
  FakeOpenAiServer server({slow});
  LlmGateway g = Gateway(server.base_url(), Options(""));
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<DecideOutput> d = g.Decide(Input(), t0 + std::chrono::milliseconds(1000));
  const double waited_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_TRUE(d->fallback);
  EXPECT_NE(d->fallback_reason.find("deadline"), std::string::npos) << d->fallback_reason;
  EXPECT_LT(waited_ms, 2900) << "the answer must not wait for the endpoint";

  // Complete has no fallback: DEADLINE_EXCEEDED, and no request at all when no time is left.
  FakeOpenAiServer idle({Completion("hello")});
  absl::StatusOr<CompleteOutput> c =
      Gateway(idle.base_url(), Options(""))
          .Complete(Input().messages, std::chrono::steady_clock::now());
  EXPECT_EQ(c.status().code(), absl::StatusCode::kDeadlineExceeded) << c.status();
  EXPECT_TRUE(idle.requests().empty());

  // A Retry-After longer than the time left: no wait, DEADLINE_EXCEEDED naming the 429.
  FakeReply busy;
  busy.status = 429;
  busy.body = R"({"error":{"message":"slow down"}})";
  busy.headers = {{"Retry-After", "10"}};
  FakeOpenAiServer limited({busy});
  OpenAiOptions o = Options("");
  o.max_backoff_ms = 20000;
  c = Gateway(limited.base_url(), o)
          .Complete(Input().messages, std::chrono::steady_clock::now() + std::chrono::seconds(3));
  EXPECT_EQ(c.status().code(), absl::StatusCode::kDeadlineExceeded) << c.status();
  EXPECT_NE(c.status().message().find("HTTP 429"), std::string::npos) << c.status();
  EXPECT_EQ(limited.requests().size(), 1u);
}

TEST(OpenAiTest, TheReAskSendsTheAnswerBackWithoutItsReasoning) {
  // DeepSeek refuses reasoning sent back in the messages; the key echoed by a model is redacted.
  FakeOpenAiServer server(
      {Completion("<think>the corner [1, 1] looks open</think>I pick [100, 100]"),
       Completion(std::string("[8, 4] ") + kKey)});
  absl::StatusOr<DecideOutput> d = Gateway(server.base_url(), Options("")).Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->choice, (Point2{8, 4}));
  ASSERT_EQ(server.requests().size(), 2u);
  const std::string& again = server.requests()[1].body;
  EXPECT_NE(again.find("I pick [100, 100]"), std::string::npos) << again;
  EXPECT_EQ(again.find("looks open"), std::string::npos) << again;
  ExpectNoKey(d->raw_answer);
  ExpectNoKey(d->reasoning);
}

TEST(OpenAiTest, TheEndpointsTextIsCutAtACharacterAndMadeValidUtf8) {
  // The error message is cut at 300 bytes, which falls inside the 2-byte "é"; a non-JSON body
  // with a stray byte: both end up in a status message that must be valid UTF-8 (proto strings).
  FakeReply bad;
  bad.status = 400;
  bad.body = R"({"error":{"message":")" + std::string(299, 'a') + "\u00e9" + R"("}})";
  FakeReply garbage;
  garbage.body = "not json \xff\xfe at all";
  FakeOpenAiServer server({bad, garbage});
  LlmGateway g = Gateway(server.base_url(), Options(""));
  absl::StatusOr<CompleteOutput> c = g.Complete(Input().messages);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument) << c.status();
  const std::string first(c.status().message());
  EXPECT_EQ(Utf8Prefix(first), first);
  EXPECT_NE(first.find(std::string(299, 'a')), std::string::npos);
  c = g.Complete(Input().messages);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kDataLoss) << c.status();
  const std::string second(c.status().message());
  EXPECT_EQ(Utf8Prefix(second), second) << second;
  EXPECT_NE(second.find("not json ?? at all"), std::string::npos) << second;
}

TEST(OpenAiTest, AHugeBodyIsRefusedWithoutRetrying) {
  FakeReply huge = Completion(std::string(3 << 20, 'x'));
  FakeOpenAiServer server({huge});
  OpenAiOptions o = Options("");
  o.max_response_bytes = 1 << 20;
  LlmGateway g = Gateway(server.base_url(), o);
  absl::StatusOr<CompleteOutput> c = g.Complete(Input().messages);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kResourceExhausted) << c.status();
  EXPECT_EQ(server.requests().size(), 1u);
  absl::StatusOr<DecideOutput> d = g.Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_TRUE(d->fallback);
  EXPECT_NE(d->fallback_reason.find("max_response_bytes"), std::string::npos);
}

TEST(OpenAiTest, ConnectionRefusedIsRetriedThenFallsBack) {
  int port;
  {
    FakeOpenAiServer gone(std::vector<FakeReply>{});
    port = gone.port();
  }  // closed: connections are refused
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/v1";
  LlmGateway g = Gateway(url, Options(""));
  absl::StatusOr<CompleteOutput> c = g.Complete(Input().messages);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(c.status().message().find("3 attempt(s)"), std::string::npos) << c.status();
  absl::StatusOr<DecideOutput> d = g.Decide(Input());
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d->fallback);
  EXPECT_EQ(d->retries, 2);
  EXPECT_EQ(d->choice, LocalDecide(Input()).choice);
  EXPECT_EQ(d->raw_answer, "");  // the model said nothing; the local reasoner's text is not its
  EXPECT_FALSE(d->reasoning.empty());
}

TEST(OpenAiTest, ADeadEndpointIsNotAskedAgainForTheCoolDown) {
  int port;
  {
    FakeOpenAiServer gone(std::vector<FakeReply>{});
    port = gone.port();
  }  // closed: connections are refused
  OpenAiOptions o = Options("");
  o.retries = 1;
  absl::StatusOr<LlmGateway> g =
      LlmGateway::Create({.backend = "openai",
                          .openai =
                              [&] {
                                o.base_url = "http://127.0.0.1:" + std::to_string(port) + "/v1";
                                return o;
                              }(),
                          .breaker_failures = 2,
                          .breaker_cooldown_ms = 60000});
  ASSERT_TRUE(g.ok()) << g.status();
  for (int i = 0; i < 2; ++i) {  // two calls fail (each after its retry)
    absl::StatusOr<DecideOutput> d = g->Decide(Input());
    ASSERT_TRUE(d.ok());
    EXPECT_TRUE(d->fallback);
    EXPECT_EQ(d->llm_calls, 1);
  }
  // The third is answered by the local reasoner at once, without a request, and says why.
  absl::StatusOr<DecideOutput> d = g->Decide(Input());
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d->fallback);
  EXPECT_EQ(d->llm_calls, 0);
  EXPECT_NE(d->fallback_reason.find("failed 2 calls in a row"), std::string::npos)
      << d->fallback_reason;
  EXPECT_EQ(d->choice, LocalDecide(Input()).choice);
  absl::StatusOr<PreferenceCompileOutput> c = g->CompilePreference("the left half first");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "rules");
  EXPECT_EQ(c->llm_calls, 0);
  EXPECT_NE(c->fallback_reason.find("not asked"), std::string::npos) << c->fallback_reason;
  EXPECT_EQ(g->Complete(Input().messages).status().code(), absl::StatusCode::kUnavailable);
}

TEST(OpenAiTest, OtherClientErrorsAreNotRetriedAndNeverShowTheKey) {
  // A server that echoes the Authorization header in its error message.
  FakeOpenAiServer server(
      {FakeReply{401, std::string(R"({"error":{"message":"bad key Bearer )") + kKey + "\"}}"}});
  LlmGateway g = Gateway(server.base_url(), Options(""));
  absl::StatusOr<CompleteOutput> c = g.Complete(Input().messages);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(server.requests().size(), 1u);
  ExpectNoKey(std::string(c.status().message()));
  EXPECT_NE(c.status().message().find("[redacted]"), std::string::npos) << c.status();
  absl::StatusOr<DecideOutput> d = g.Decide(Input());
  ASSERT_TRUE(d.ok());
  EXPECT_TRUE(d->fallback);
  ExpectNoKey(d->fallback_reason);
  ExpectNoKey(d->reasoning);
  ExpectNoKey(d->raw_answer);
}

TEST(OpenAiTest, AKeyAcrossWhereAMessageIsCutIsStillTakenOut) {
  // The endpoint's text is cut short for messages; cut first, the key's first half survived.
  const std::string before(280, 'x');
  FakeOpenAiServer server({FakeReply{401, R"({"error":{"message":")" + before + kKey + R"("}})"},
                           FakeReply{500, std::string(190, 'y') + kKey},
                           FakeReply{200, std::string(100, 'z') + kKey}});
  OpenAiOptions o = Options("");
  o.retries = 0;
  LlmGateway g = Gateway(server.base_url(), o);
  for (int i = 0; i < 3; ++i) {
    absl::StatusOr<CompleteOutput> c = g.Complete(Input().messages);
    ASSERT_FALSE(c.ok());
    const std::string m(c.status().message());
    EXPECT_EQ(m.find("sk-test"), std::string::npos) << m;  // not even the key's start
  }
}

TEST(OpenAiTest, ContentThatIsNotTextIsNamedAndPartsAreJoined) {
  FakeOpenAiServer server(
      {FakeReply{200, R"({"choices":[{"message":{"content":null,"refusal":"I cannot help"}}]})"},
       FakeReply{200, R"({"choices":[{"message":{"content":42}}]})"},
       FakeReply{200, R"({"choices":[{"message":{"content":[{"type":"text","text":"Go to "},)"
                      R"({"type":"text","text":"[8, 4]"}]}}]})"}});
  OpenAiOptions o = Options("");
  o.retries = 0;
  LlmGateway g = Gateway(server.base_url(), o);
  absl::StatusOr<CompleteOutput> c = g.Complete(Input().messages);
  EXPECT_NE(c.status().message().find("the model refused: I cannot help"), std::string::npos)
      << c.status();
  c = g.Complete(Input().messages);
  EXPECT_NE(c.status().message().find("(it is number)"), std::string::npos) << c.status();
  c = g.Complete(Input().messages);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->text, "Go to [8, 4]");
}

TEST(OpenAiTest, ABaseUrlLibcurlWouldNotSendToIsRefusedAtStart) {
  for (const char* bad : {"http://", "http://[::1", "http://127.0.0.1:99999/v1",
                          "http://host/v1?x=1", "http://host/v1#frag", "https://exa mple.com"}) {
    const absl::StatusOr<OpenAiClient> c = OpenAiClient::Create(Options(bad));
    EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_NE(c.status().message().find("base_url"), std::string::npos) << c.status();
  }
  const absl::StatusOr<OpenAiClient> with_password =
      OpenAiClient::Create(Options("https://bob:hunter2@llm.example/v1"));
  EXPECT_EQ(with_password.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(with_password.status().message().find("hunter2"), std::string::npos)
      << with_password.status();
  EXPECT_NE(with_password.status().message().find("api_key"), std::string::npos);
  for (const char* good :
       {"http://[::1]:8080/v1", "https://api.deepseek.com", "http://localhost"}) {
    EXPECT_TRUE(OpenAiClient::Create(Options(good)).ok()) << good;
  }
}

TEST(OpenAiTest, BadOptionsAreRejectedByName) {
  OpenAiOptions o = Options("ftp://x");
  EXPECT_NE(OpenAiClient::Create(o).status().message().find("base_url"), std::string::npos);
  o = Options("http://127.0.0.1:1/v1");
  o.model = "";
  EXPECT_NE(OpenAiClient::Create(o).status().message().find("model"), std::string::npos);
  o = Options("http://127.0.0.1:1/v1/");
  absl::StatusOr<OpenAiClient> c = OpenAiClient::Create(o);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->url(), "http://127.0.0.1:1/v1/chat/completions");
  EXPECT_EQ(LlmGateway::Create("gpt").status().code(), absl::StatusCode::kInvalidArgument);
}

// A completion whose finish_reason is `reason` (Completion's is "stop").
FakeReply Finished(const std::string& content, const std::string& reason) {
  FakeReply r = Completion(content);
  r.body.replace(r.body.find("\"finish_reason\":\"stop\""), 22,
                 "\"finish_reason\":\"" + reason + "\"");
  return r;
}

TEST(OpenAiTest, ARetryAfterDateIsHonouredAndOneOverTheCapFailsAtOnce) {
  // An HTTP date two seconds ahead (second resolution: a wait of more than one second).
  char date[64];
  const time_t when = time(nullptr) + 2;
  tm t{};
  gmtime_r(&when, &t);
  strftime(date, sizeof date, "%a, %d %b %Y %H:%M:%S GMT", &t);
  FakeOpenAiServer server(
      {FakeReply{429, R"({"error":{"message":"rate limited"}})", {{"Retry-After", date}}},
       Completion("hello")});
  const auto t0 = std::chrono::steady_clock::now();
  absl::StatusOr<CompleteOutput> c =
      Gateway(server.base_url(), Options("")).Complete(Input().messages);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->retries, 1);
  EXPECT_GE(s, 0.9) << "Retry-After: " << date << " was not honoured (backoff is 10 ms)";

  // Asked to wait 11 days, more than max_backoff_ms: UNAVAILABLE at once, saying so, one request
  // (it waited the cap, was refused again, and took 40 s a call).
  FakeOpenAiServer limited(
      {FakeReply{429, R"({"error":{"message":"quota"}})", {{"Retry-After", "999999"}}}});
  const auto t1 = std::chrono::steady_clock::now();
  c = Gateway(limited.base_url(), Options("")).Complete(Input().messages);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count(), 5.0);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kUnavailable) << c.status();
  EXPECT_NE(c.status().message().find("Retry-After"), std::string::npos) << c.status();
  EXPECT_NE(c.status().message().find("20 s the gateway waits at most"), std::string::npos)
      << c.status();
  EXPECT_EQ(limited.requests().size(), 1u);
}

TEST(OpenAiTest, AWrongUrlIsFailedPreconditionNamingWhatToCheck) {
  FakeOpenAiServer moved({FakeReply{301, "moved", {{"Location", "https://elsewhere.example/v1"}}}});
  absl::StatusOr<CompleteOutput> c =
      Gateway(moved.base_url(), Options("")).Complete(Input().messages);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kFailedPrecondition) << c.status();
  EXPECT_NE(c.status().message().find("https://elsewhere.example/v1"), std::string::npos)
      << c.status();
  EXPECT_NE(c.status().message().find("check base_url"), std::string::npos) << c.status();
  EXPECT_EQ(moved.requests().size(), 1u);  // not retried, not followed

  FakeOpenAiServer missing({FakeReply{404, R"({"error":{"message":"model not found"}})"}});
  c = Gateway(missing.base_url(), Options("")).Complete(Input().messages);
  EXPECT_EQ(c.status().code(), absl::StatusCode::kFailedPrecondition) << c.status();
  EXPECT_NE(c.status().message().find("model (fake-model)"), std::string::npos) << c.status();

  // 408 (the server timed the request out) is retried like a timeout.
  FakeOpenAiServer slow({FakeReply{408, "timeout"}, Completion("hello")});
  c = Gateway(slow.base_url(), Options("")).Complete(Input().messages);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->retries, 1);
}

TEST(OpenAiTest, AnAnswerCutOffAtMaxTokensSaysSoAndIsNotAskedAgain) {
  FakeOpenAiServer server({Finished("Let me weigh the candidates: the first one", "length")});
  LlmGateway g = Gateway(server.base_url(), Options(""));
  absl::StatusOr<DecideOutput> d = g.Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_TRUE(d->fallback);
  EXPECT_EQ(d->llm_calls, 1);  // a re-ask with the same budget would be cut off again
  EXPECT_NE(d->fallback_reason.find("max_tokens"), std::string::npos) << d->fallback_reason;
  absl::StatusOr<CompleteOutput> c = g.Complete(Input().messages);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->finish_reason, "length");
  // One that named a candidate before it was cut off is still that candidate.
  FakeOpenAiServer named({Finished("[8, 4] because", "length")});
  d = Gateway(named.base_url(), Options("")).Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_FALSE(d->fallback);
  EXPECT_EQ(d->choice, (Point2{8, 4}));
}

TEST(OpenAiTest, AHugeAnswerIsKeptCutShort) {
  // 3 MB of reasoning before the choice: kept whole (twice: raw and reasoning) it made a Decide
  // reply over gRPC's 4 MB and failed the mission.
  FakeOpenAiServer server({Completion(std::string(3 << 20, 'a') + " [8, 4]")});
  OpenAiOptions o = Options("");
  o.max_response_bytes = 8 << 20;
  absl::StatusOr<DecideOutput> d = Gateway(server.base_url(), o).Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->choice, (Point2{8, 4}));
  EXPECT_LT(d->raw_answer.size(), 40u << 10);
  EXPECT_LT(d->reasoning.size(), 40u << 10);
  EXPECT_NE(d->raw_answer.find("more bytes not kept]"), std::string::npos);
}

TEST(OpenAiTest, TheEndpointsTextCannotStartALineOfItsOwn) {
  FakeOpenAiServer server(
      {FakeReply{200, "oops\n2026-12-15T00:00:00.000 critical [helm-llm-gateway] FORGED\x1b[2K"}});
  OpenAiOptions o = Options("");
  o.retries = 0;
  absl::StatusOr<CompleteOutput> c = Gateway(server.base_url(), o).Complete(Input().messages);
  ASSERT_EQ(c.status().code(), absl::StatusCode::kDataLoss) << c.status();
  const std::string m(c.status().message());
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_EQ(m.find('\x1b'), std::string::npos) << m;
  EXPECT_NE(m.find("oops\\n2026"), std::string::npos) << m;
}

// The breaker counts what the endpoint did, not what a caller's deadline did: a slow but healthy
// endpoint whose callers give up first is asked again (it was shut off for every caller), a
// refused connection whose retry the deadline left no time for is a failure.
TEST(OpenAiTest, TheBreakerCountsTheEndpointsFailuresNotTheCallersDeadlines) {
  FakeReply slow = Completion("[8, 4]");
  slow.delay_ms = 1500;
  FakeOpenAiServer server({slow});
  absl::StatusOr<LlmGateway> g = LlmGateway::Create({.backend = "openai",
                                                     .openai = Options(server.base_url()),
                                                     .breaker_failures = 2,
                                                     .breaker_cooldown_ms = 60000});
  ASSERT_TRUE(g.ok()) << g.status();
  for (int i = 0; i < 2; ++i) {
    absl::StatusOr<DecideOutput> d =
        g->Decide(Input(), std::chrono::steady_clock::now() + std::chrono::milliseconds(700));
    ASSERT_TRUE(d.ok()) << d.status();
    EXPECT_TRUE(d->fallback);
  }
  absl::StatusOr<DecideOutput> patient = g->Decide(Input());
  ASSERT_TRUE(patient.ok()) << patient.status();
  EXPECT_FALSE(patient->fallback) << patient->fallback_reason;
  EXPECT_EQ(patient->choice, (Point2{8, 4}));

  int port;
  {
    FakeOpenAiServer gone(std::vector<FakeReply>{});
    port = gone.port();
  }  // closed: connections are refused
  OpenAiOptions o = Options("http://127.0.0.1:" + std::to_string(port) + "/v1");
  o.backoff_ms = 3000;  // longer than the deadline: the retry never starts
  absl::StatusOr<LlmGateway> refused = LlmGateway::Create(
      {.backend = "openai", .openai = o, .breaker_failures = 2, .breaker_cooldown_ms = 60000});
  ASSERT_TRUE(refused.ok()) << refused.status();
  for (int i = 0; i < 2; ++i) {
    absl::StatusOr<DecideOutput> d = refused->Decide(
        Input(), std::chrono::steady_clock::now() + std::chrono::milliseconds(1500));
    ASSERT_TRUE(d.ok()) << d.status();
    EXPECT_EQ(d->llm_calls, 1);
  }
  absl::StatusOr<DecideOutput> d = refused->Decide(Input());
  ASSERT_TRUE(d.ok()) << d.status();
  EXPECT_EQ(d->llm_calls, 0) << d->fallback_reason;
  EXPECT_NE(d->fallback_reason.find("failed 2 calls in a row"), std::string::npos)
      << d->fallback_reason;
}

}  // namespace
}  // namespace helm
