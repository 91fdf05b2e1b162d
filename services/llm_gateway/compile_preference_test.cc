// LlmGateway::CompilePreference: the rule compiler (local), and the model asked for JSON through
// a scripted OpenAI-compatible server on loopback (openai), with its fallbacks.
#include <chrono>
#include <string>

#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "services/llm_gateway/llm_core.h"
#include "services/llm_gateway/preference_answer.h"
#include "services/llm_gateway/testing/fake_openai_server.h"

namespace helm {
namespace {

using Json = nlohmann::json;
using test_support::Completion;
using test_support::FakeOpenAiServer;
using test_support::FakeReply;

constexpr char kKey[] = "sk-test-pref-5ecret-0123456789";

// The model's answer for "the bottom-right corner first, stay out of the top half, no revisits".
constexpr char kBottomRight[] =
    R"({"stages": [{"regions": [{"name": "bottom-right corner", "shape": "box", "frame": "extent",
        "x0": 0.5, "y0": 0, "x1": 1, "y1": 0.5}]}],
        "avoid": [{"name": "top half", "shape": "box", "frame": "extent",
        "x0": 0, "y0": 0.5, "x1": 1, "y1": 1}],
        "avoid_revisit": true, "prioritize_unknown": false, "unused": ["please"]})";

LlmGateway OpenAi(const FakeOpenAiServer& server, const std::string& response_format) {
  LlmGatewayOptions o{.backend = "openai"};
  o.openai.base_url = server.base_url();
  o.openai.model = "fake-model";
  o.openai.api_key = kKey;
  o.openai.timeout_ms = 2000;
  o.openai.retries = 2;
  o.openai.backoff_ms = 1;
  o.openai.response_format = response_format;
  absl::StatusOr<LlmGateway> g = LlmGateway::Create(o);
  EXPECT_TRUE(g.ok()) << g.status();
  return std::move(*g);
}

Json Body(const FakeOpenAiServer& server, size_t k = 0) {
  EXPECT_GT(server.requests().size(), k);
  return Json::parse(server.requests()[k].body);
}

TEST(CompilePreferenceTest, AValidAnswerIsTheStructuredPreferenceAndTheSchemaIsInResponseFormat) {
  FakeOpenAiServer server({Completion(kBottomRight, "", 700, 90)});
  const std::string text = "the south-east first please, not the north, and no going back";
  absl::StatusOr<PreferenceCompileOutput> c = OpenAi(server, "json_schema").CompilePreference(text);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "llm");
  EXPECT_FALSE(c->fallback);
  EXPECT_EQ(c->backend, "openai");
  EXPECT_EQ(c->llm_calls, 1);
  EXPECT_EQ(c->prompt_tokens, 700);
  EXPECT_EQ(c->completion_tokens, 90);
  EXPECT_EQ(c->structured.text, text);
  EXPECT_EQ(c->structured.Summary(),
            "stages: [bottom-right corner]; avoid: [top half]; avoid_revisit");
  ASSERT_EQ(c->structured.stages.size(), 1u);
  const PreferenceRegion& r = c->structured.stages[0].regions[0];
  EXPECT_EQ(r.frame, PreferenceRegion::Frame::kExtent);
  EXPECT_EQ(r.shape, PreferenceRegion::Shape::kBox);
  EXPECT_EQ(r.x0, 0.5);
  EXPECT_EQ(r.y0, 0);
  EXPECT_EQ(r.x1, 1);
  EXPECT_EQ(r.y1, 0.5);
  EXPECT_EQ(c->structured.unused, std::vector<std::string>{"please"});
  EXPECT_NE(c->raw_answer.find("bottom-right corner"), std::string::npos);

  const Json body = Body(server);
  ASSERT_TRUE(body.contains("response_format")) << body.dump();
  const Json& format = body["response_format"];
  EXPECT_EQ(format["type"], "json_schema");
  EXPECT_EQ(format["json_schema"]["name"], "structured_preference");
  EXPECT_EQ(format["json_schema"]["strict"], true);
  EXPECT_EQ(format["json_schema"]["schema"], Json::parse(PreferenceJsonSchema()));
  const Json& schema = format["json_schema"]["schema"];
  EXPECT_EQ(schema["additionalProperties"], false);
  EXPECT_EQ(schema["required"].size(), 5u);
  ASSERT_EQ(body["messages"].size(), 2u);
  const std::string system = body["messages"][0]["content"];
  EXPECT_NE(system.find("y grows upward"), std::string::npos) << system;
  EXPECT_NE(system.find("bottom-right corner [x 0.5..1, y 0..0.5]"), std::string::npos);
  EXPECT_EQ(system.find("JSON Schema"), std::string::npos) << "the schema travels in the request";
  EXPECT_EQ(body["messages"][1]["content"], text);
}

TEST(CompilePreferenceTest, JsonObjectModeAsksForAnObjectAndPutsTheSchemaInThePrompt) {
  FakeOpenAiServer server({Completion(kBottomRight)});
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "json_object").CompilePreference("the south-east first");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "llm");
  const Json body = Body(server);
  EXPECT_EQ(body["response_format"], Json::parse(R"({"type": "json_object"})"));
  const std::string system = body["messages"][0]["content"];
  EXPECT_NE(system.find("JSON Schema:\n" + PreferenceJsonSchema()), std::string::npos) << system;
}

TEST(CompilePreferenceTest, NoneModeSendsNoResponseFormatAndReadsAFencedAnswer) {
  FakeOpenAiServer server({Completion(std::string("```json\n") + kBottomRight + "\n```")});
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "none").CompilePreference("the south-east first");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "llm") << c->fallback_reason;
  const Json body = Body(server);
  EXPECT_FALSE(body.contains("response_format")) << body.dump();
  EXPECT_NE(body["messages"][0]["content"].get<std::string>().find(PreferenceJsonSchema()),
            std::string::npos);
}

TEST(CompilePreferenceTest, TheModelMayUnderstandWordsTheRulesCannot) {
  FakeOpenAiServer server({Completion(kBottomRight)});
  // The rule compiler refuses these words; the model's answer is taken.
  ASSERT_FALSE(CompilePreference("where the kitchen is").ok());
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "json_schema").CompilePreference("where the kitchen is");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "llm");
  EXPECT_EQ(c->structured.stages[0].regions[0].name, "bottom-right corner");
}

TEST(CompilePreferenceTest, InvalidJsonFallsBackToTheRules) {
  FakeOpenAiServer server({Completion("Sure! The robot should head to the bottom-right corner.")});
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "json_schema").CompilePreference("explore the bottom-right corner first");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "rules");
  EXPECT_TRUE(c->fallback);
  EXPECT_EQ(c->fallback_reason.rfind("the answer is not JSON: ", 0), 0u) << c->fallback_reason;
  EXPECT_NE(c->fallback_reason.find("Sure! The robot"), std::string::npos) << c->fallback_reason;
  EXPECT_EQ(c->structured.Summary(), "stages: [bottom-right corner]");
  EXPECT_EQ(c->llm_calls, 1);
  EXPECT_NE(c->raw_answer.find("Sure!"), std::string::npos);
}

TEST(CompilePreferenceTest, AnAnswerOffTheSchemaFallsBackNamingThePath) {
  FakeOpenAiServer server(
      {Completion(
           R"({"stages": [{"regions": [{"name": "wedge", "shape": "triangle"}]}], "avoid": [],
          "avoid_revisit": false, "prioritize_unknown": false, "unused": []})"),
       Completion(R"({"stages": [], "avoid": [], "avoid_revisit": false,
          "prioritize_unknown": false})"),
       Completion(R"({"stages": [], "avoid": [], "avoid_revisit": "yes",
          "prioritize_unknown": false, "unused": []})")});
  LlmGateway g = OpenAi(server, "json_schema");
  for (const char* why : {"stages[0].regions[0].shape: \"triangle\" is not box or disc",
                          "answer: \"unused\" is missing", "avoid_revisit: not true or false"}) {
    absl::StatusOr<PreferenceCompileOutput> c = g.CompilePreference("the left half first");
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_EQ(c->source, "rules");
    EXPECT_TRUE(c->fallback);
    EXPECT_EQ(c->fallback_reason, std::string("the answer does not fit the schema: ") + why);
    EXPECT_EQ(c->structured.Summary(), "stages: [left half]");
  }
}

TEST(CompilePreferenceTest, AnAnswerNestedFarTooDeepFallsBackWithoutCrashing) {
  // Printing a "frame" nested 100,000 deep for the message recursed as deep (the gateway
  // crashed); a long key is quoted short.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  FakeOpenAiServer server(
      {Completion(R"({"stages": [{"regions": [{"name": "a", "shape": "box", "frame": )" + deep +
                  R"(, "x0": 0, "y0": 0, "x1": 1, "y1": 1}]}], "avoid": [],
          "avoid_revisit": false, "prioritize_unknown": false, "unused": []})"),
       Completion(R"({"stages": [{"regions": [{"name": "a", "shape": "box", "frame": [1],
          "x0": 0, "y0": 0, "x1": 1, "y1": 1}]}], "avoid": [], "avoid_revisit": false,
          "prioritize_unknown": false, "unused": []})"),
       Completion(R"({")" + std::string(5000, 'k') + R"(": 1})")});
  LlmGateway g = OpenAi(server, "json_schema");
  for (const char* why :
       {"answer: nested 100005 levels deep (the schema needs 6; at most 32 are read)",
        "stages[0].regions[0].frame: an array is neither \"extent\" nor \"world\""}) {
    absl::StatusOr<PreferenceCompileOutput> c = g.CompilePreference("the left half first");
    ASSERT_TRUE(c.ok()) << c.status();
    EXPECT_TRUE(c->fallback);
    EXPECT_EQ(c->fallback_reason, std::string("the answer does not fit the schema: ") + why);
  }
  absl::StatusOr<PreferenceCompileOutput> c = g.CompilePreference("the left half first");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_LT(c->fallback_reason.size(), 300u) << c->fallback_reason;
}

TEST(CompilePreferenceTest, ASchemaValidAnswerOutOfRangeFallsBackToTheRules) {
  FakeOpenAiServer server({Completion(
      R"({"stages": [{"regions": [{"name": "right half", "shape": "box", "frame": "extent",
          "x0": 0.5, "y0": 0, "x1": 1.5, "y1": 1}]}], "avoid": [], "avoid_revisit": false,
          "prioritize_unknown": false, "unused": []})")});
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "json_schema").CompilePreference("the right half first");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "rules");
  EXPECT_TRUE(c->fallback);
  EXPECT_EQ(c->fallback_reason,
            "the answer's content is invalid: stages[0].regions[0] \"right half\": x1 1.5 is "
            "outside 0..1 (extent boxes are fractions of the map's extent)");
  EXPECT_EQ(c->structured.stages[0].regions[0].x1, 1.0);  // the rule compiler's right half
}

TEST(CompilePreferenceTest, AnEmptyAnswerFallsBackToTheRules) {
  FakeOpenAiServer server({Completion(R"({"stages": [], "avoid": [], "avoid_revisit": false,
      "prioritize_unknown": false, "unused": ["left", "half"]})")});
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "json_schema").CompilePreference("the left half first");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "rules");
  EXPECT_NE(c->fallback_reason.find("names no region"), std::string::npos) << c->fallback_reason;
}

TEST(CompilePreferenceTest, AFailingEndpointFallsBackToTheRulesAfterItsRetries) {
  FakeOpenAiServer server(std::vector<FakeReply>{{500, R"({"error": {"message": "overloaded"}})"}});
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "json_schema").CompilePreference("avoid the east side");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "rules");
  EXPECT_TRUE(c->fallback);
  EXPECT_EQ(c->fallback_reason.rfind("the endpoint failed: ", 0), 0u) << c->fallback_reason;
  EXPECT_NE(c->fallback_reason.find("HTTP 500: overloaded"), std::string::npos)
      << c->fallback_reason;
  EXPECT_EQ(c->llm_calls, 1);
  EXPECT_EQ(c->retries, 2);
  EXPECT_EQ(server.requests().size(), 3u);
  EXPECT_EQ(c->structured.Summary(), "avoid: [right half]");
}

TEST(CompilePreferenceTest, WordsNeitherCanUseAreInvalidArgumentAndTheKeyNeverShows) {
  FakeOpenAiServer server({Completion(std::string("no idea, ") + kKey)});
  LlmGateway g = OpenAi(server, "json_schema");
  absl::StatusOr<PreferenceCompileOutput> c = g.CompilePreference("explore the kitchen");
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("could not use: kitchen"), std::string::npos) << c.status();
  EXPECT_NE(c.status().message().find("the answer is not JSON"), std::string::npos) << c.status();
  EXPECT_NE(c.status().message().find("[redacted]"), std::string::npos) << c.status();
  EXPECT_EQ(c.status().message().find(kKey), std::string::npos) << c.status();
  // Empty words are refused without asking the model.
  const size_t asked = server.requests().size();
  c = g.CompilePreference("  ");
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("empty"), std::string::npos);
  EXPECT_EQ(server.requests().size(), asked);
}

TEST(CompilePreferenceTest, TheLocalBackendIsTheRuleCompiler) {
  LlmGateway g = *LlmGateway::Create("local");
  absl::StatusOr<PreferenceCompileOutput> c = g.CompilePreference("explore the kitchen");
  EXPECT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("could not use: kitchen"), std::string::npos) << c.status();
  c = g.CompilePreference("the left half first, then the right half");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "rules");
  EXPECT_FALSE(c->fallback);
  EXPECT_EQ(c->backend, "local");
  EXPECT_EQ(c->llm_calls, 0);
  EXPECT_EQ(c->structured.Summary(), "stages: [left half] then [right half]");
}

TEST(CompilePreferenceTest, AnUnknownResponseFormatIsRefusedByName) {
  LlmGatewayOptions o{.backend = "openai"};
  o.openai.base_url = "http://127.0.0.1:9/v1";
  o.openai.model = "m";
  o.openai.response_format = "grammar";
  absl::StatusOr<LlmGateway> g = LlmGateway::Create(o);
  EXPECT_EQ(g.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(g.status().message().find("response_format: 'grammar'"), std::string::npos)
      << g.status();
}

TEST(PreferenceAnswerTest, ReadsBoxesAndDiscsAndRefusesUnknownKeys) {
  absl::StatusOr<StructuredPreference> p = ReadPreferenceAnswer(
      R"J({"stages": [{"regions": [{"name": "within 15 m of (20, -10)", "shape": "disc",
          "cx": 20, "cy": -10, "radius": 15}]}],
          "avoid": [{"name": "box (1, 2)-(5, 8)", "shape": "box", "frame": "world",
          "x0": 1, "y0": 2, "x1": 5, "y1": 8}],
          "avoid_revisit": false, "prioritize_unknown": true, "unused": []})J",
      "words");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->text, "words");
  const PreferenceRegion& d = p->stages[0].regions[0];
  EXPECT_EQ(d.shape, PreferenceRegion::Shape::kDisc);
  EXPECT_EQ(d.frame, PreferenceRegion::Frame::kWorld);
  EXPECT_EQ(d.radius, 15);
  EXPECT_EQ(p->avoid[0].frame, PreferenceRegion::Frame::kWorld);
  EXPECT_EQ(p->avoid[0].y1, 8);
  EXPECT_TRUE(p->prioritize_unknown);

  p = ReadPreferenceAnswer(
      R"({"stages": [{"regions": [{"name": "d", "shape": "disc", "cx": 1, "cy": 2,
          "radius": 3, "frame": "world"}]}], "avoid": [], "avoid_revisit": false,
          "prioritize_unknown": false, "unused": []})",
      "");
  EXPECT_EQ(p.status().message(),
            "the answer does not fit the schema: stages[0].regions[0]: unknown key \"frame\" "
            "(known: cx, cy, name, radius, shape, weight)");
  p = ReadPreferenceAnswer(R"([1, 2])", "");
  EXPECT_EQ(p.status().message(), "the answer does not fit the schema: answer: not an object");
  p = ReadPreferenceAnswer(
      R"({"stages": [], "avoid": [{"name": "b", "shape": "box", "frame": "metres", "x0": 0,
          "y0": 0, "x1": 1, "y1": 1}], "avoid_revisit": false, "prioritize_unknown": false,
          "unused": []})",
      "");
  EXPECT_EQ(p.status().message(),
            "the answer does not fit the schema: avoid[0].frame: \"metres\" is neither \"extent\" "
            "nor \"world\"");
}

TEST(PreferenceAnswerTest, ReadsAStageRegionsWeightAndNoneOnAvoidRegions) {
  absl::StatusOr<StructuredPreference> p = ReadPreferenceAnswer(
      R"({"stages": [{"regions": [{"name": "left half", "shape": "box", "frame": "extent",
          "x0": 0, "y0": 0, "x1": 0.5, "y1": 1, "weight": 1},
          {"name": "right half", "shape": "box", "frame": "extent", "x0": 0.5, "y0": 0, "x1": 1,
          "y1": 1, "weight": 0.3},
          {"name": "d", "shape": "disc", "cx": 1, "cy": 2, "radius": 3}]}],
          "avoid": [], "avoid_revisit": false, "prioritize_unknown": false, "unused": []})",
      "mostly the left half, a bit of the right half");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->stages[0].regions[0].weight, 1);
  EXPECT_EQ(p->stages[0].regions[1].weight, 0.3);
  EXPECT_EQ(p->stages[0].regions[2].weight, 1) << "left out: 1";
  EXPECT_EQ(p->Summary(), "stages: [left half + right half (weight 0.3) + d]");

  p = ReadPreferenceAnswer(
      R"({"stages": [{"regions": [{"name": "l", "shape": "box", "frame": "extent", "x0": 0,
          "y0": 0, "x1": 0.5, "y1": 1, "weight": "high"}]}], "avoid": [], "avoid_revisit": false,
          "prioritize_unknown": false, "unused": []})",
      "");
  EXPECT_EQ(p.status().message(),
            "the answer does not fit the schema: stages[0].regions[0].weight: not a number");
  p = ReadPreferenceAnswer(
      R"({"stages": [{"regions": [{"name": "l", "shape": "box", "frame": "extent", "x0": 0,
          "y0": 0, "x1": 0.5, "y1": 1, "weight": -1}]}], "avoid": [], "avoid_revisit": false,
          "prioritize_unknown": false, "unused": []})",
      "");
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(p.status().message().find("weight -1 must be > 0"), std::string::npos) << p.status();
  p = ReadPreferenceAnswer(
      R"({"stages": [], "avoid": [{"name": "c", "shape": "disc", "cx": 1, "cy": 2, "radius": 3,
          "weight": 2}], "avoid_revisit": false, "prioritize_unknown": false, "unused": []})",
      "");
  EXPECT_EQ(p.status().message(),
            "the answer does not fit the schema: avoid[0]: unknown key \"weight\" (known: cx, "
            "cy, name, radius, shape)");
}

TEST(PreferenceAnswerTest, TheSchemaDescribesEveryKeyTheReaderNeeds) {
  const Json schema = Json::parse(PreferenceJsonSchema());
  for (const char* key : {"stages", "avoid", "avoid_revisit", "prioritize_unknown", "unused"}) {
    EXPECT_TRUE(schema["properties"].contains(key)) << key;
  }
  const Json& region = schema["properties"]["avoid"]["items"]["anyOf"];
  ASSERT_EQ(region.size(), 2u);
  EXPECT_EQ(region[0]["properties"]["shape"]["enum"], Json::array({"box"}));
  EXPECT_EQ(region[0]["properties"]["frame"]["enum"], Json::array({"extent", "world"}));
  EXPECT_EQ(region[1]["required"], Json::array({"name", "shape", "cx", "cy", "radius"}));
  // A stage's regions carry a weight, required where the backend enforces the schema.
  const Json& staged = schema["properties"]["stages"]["items"]["properties"]["regions"]["items"];
  EXPECT_EQ(staged["anyOf"][1]["required"],
            Json::array({"name", "shape", "cx", "cy", "radius", "weight"}));
  EXPECT_EQ(staged["anyOf"][0]["properties"]["weight"]["type"], "number");
  EXPECT_EQ(PreferenceResponseFormat("none"), "");
}

TEST(CompilePreferenceTest, AModelSlowerThanTheCallersDeadlineLeavesItToTheRules) {
  FakeReply slow = Completion(kBottomRight);
  slow.delay_ms = 3000;
  FakeOpenAiServer server({slow});
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "json_schema")
          .CompilePreference("the bottom-right corner first",
                             std::chrono::steady_clock::now() + std::chrono::milliseconds(800));
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "rules");
  EXPECT_TRUE(c->fallback);
  EXPECT_NE(c->fallback_reason.find("deadline"), std::string::npos) << c->fallback_reason;
  EXPECT_EQ(c->structured.Summary(), "stages: [bottom-right corner]");
}

// A number no double holds (nlohmann throws out_of_range, not parse_error, for it) is an answer
// that cannot be read: the rules compile the words. It was INTERNAL, and in helm-all it failed
// StartMission.
TEST(CompilePreferenceTest, ANumberNoDoubleHoldsFallsBackToTheRules) {
  std::string answer = kBottomRight;
  answer.replace(answer.find("\"x0\": 0.5"), 9, "\"x0\": 1e400");
  FakeOpenAiServer server({Completion(answer)});
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "json_schema").CompilePreference("explore the bottom-right corner first");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "rules");
  EXPECT_TRUE(c->fallback);
  EXPECT_NE(c->fallback_reason.find("number overflow"), std::string::npos) << c->fallback_reason;
  EXPECT_EQ(c->structured.Summary(), "stages: [bottom-right corner]");
}

// A model that echoes the key (an endpoint that puts the bearer token in the conversation) does
// not bring it into the reply: names and unused words are read from the redacted answer.
TEST(CompilePreferenceTest, AnAnswerThatEchoesTheKeyIsReadRedacted) {
  std::string answer = kBottomRight;
  answer.replace(answer.find("\"bottom-right corner\""), 21,
                 std::string("\"corner ") + kKey + "\"");
  answer.replace(answer.find("\"please\""), 8, std::string("\"x") + kKey + "\"");
  FakeOpenAiServer server({Completion(answer)});
  absl::StatusOr<PreferenceCompileOutput> c =
      OpenAi(server, "json_schema").CompilePreference("the south-east first please");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "llm");
  const std::string all = c->structured.Summary() + " " + c->raw_answer + " " +
                          c->structured.stages[0].regions[0].name + " " +
                          c->structured.unused.at(0);
  EXPECT_EQ(all.find("sk-test"), std::string::npos) << all;
  EXPECT_EQ(c->structured.stages[0].regions[0].name, "corner [redacted]");

  // Spelt with JSON escapes ("\u0073k-…"), the key is whole only once the answer is read; a
  // name with control characters would print them (understood, the mission's events).
  std::string escaped = kBottomRight;
  escaped.replace(escaped.find("\"bottom-right corner\""), 21,
                  std::string("\"corner\\n\\u001b[31m \\u0073") + (kKey + 1) + "\"");
  FakeOpenAiServer server2({Completion(escaped)});
  c = OpenAi(server2, "json_schema").CompilePreference("the south-east first please");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->source, "llm");
  EXPECT_EQ(c->structured.stages[0].regions[0].name, "corner\\n\\x1b[31m [redacted]");
}

}  // namespace
}  // namespace helm
