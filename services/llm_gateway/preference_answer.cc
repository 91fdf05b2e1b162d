#include "services/llm_gateway/preference_answer.h"

#include <algorithm>
#include <set>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/utf8.h"
#include "nlohmann/json.hpp"

namespace helm {
namespace {

using Json = nlohmann::json;
using Schema = nlohmann::ordered_json;  // keys in the order written: the order a model writes them

Schema Number(const char* description) {
  return {{"type", "number"}, {"description", description}};
}

Schema Object(Schema properties) {
  Schema required = Schema::array();
  for (const auto& [key, value] : properties.items()) required.push_back(key);
  return {{"type", "object"},
          {"properties", std::move(properties)},
          {"required", std::move(required)},
          {"additionalProperties", false}};
}

// A stage's regions carry a weight; regions to avoid do not.
Schema RegionSchema(bool weighted) {
  const Schema name = {{"type", "string"},
                       {"description",
                        "a short name as a person says it: \"bottom-right corner\", \"left half\", "
                        "\"centre\", \"within 15 m of (20, -10)\""}};
  Schema box = Object(
      {{"name", name},
       {"shape", {{"type", "string"}, {"enum", Schema::array({"box"})}}},
       {"frame",
        {{"type", "string"},
         {"enum", Schema::array({"extent", "world"})},
         {"description", "extent: x0..y1 are fractions 0..1 of the map's extent; world: metres"}}},
       {"x0", Number("left edge, < x1")},
       {"y0", Number("bottom edge, < y1")},
       {"x1", Number("right edge")},
       {"y1", Number("top edge")}});
  Schema disc = Object({{"name", name},
                        {"shape", {{"type", "string"}, {"enum", Schema::array({"disc"})}}},
                        {"cx", Number("centre x, metres")},
                        {"cy", Number("centre y, metres")},
                        {"radius", Number("metres, > 0")}});
  if (weighted) {
    const Schema weight = Number(
        "> 0; 1, or less for a region the person wants less of than the stage's others (\"mostly "
        "X, a bit of Y\": Y 0.3)");
    for (Schema* shape : {&box, &disc}) {
      (*shape)["properties"]["weight"] = weight;
      (*shape)["required"].push_back("weight");
    }
  }
  return {{"anyOf", Schema::array({std::move(box), std::move(disc)})}};
}

Schema AnswerSchema() {
  const Schema region = RegionSchema(/*weighted=*/false);
  return Object(
      {{"stages",
        {{"type", "array"},
         {"description", "stage 1 first; each stage's regions are explored before the next's"},
         {"items",
          Object({{"regions", {{"type", "array"}, {"items", RegionSchema(/*weighted=*/true)}}}})}}},
       {"avoid", {{"type", "array"}, {"description", "regions to stay out of"}, {"items", region}}},
       {"avoid_revisit",
        {{"type", "boolean"}, {"description", "true for \"don't revisit\", \"no backtracking\""}}},
       {"prioritize_unknown",
        {{"type", "boolean"},
         {"description", "true for \"focus on the unexplored / unknown areas\""}}},
       {"unused",
        {{"type", "array"},
         {"description", "the person's words that could not be expressed"},
         {"items", {{"type", "string"}}}}}});
}

constexpr char kSystemPrompt[] =
    R"PROMPT(You turn a person's exploration preference for a mobile robot into a JSON object that a planner follows.

Frame: x grows to the right (east), y grows upward (north). "Top", "upper", "north" mean large y; "bottom", "lower", "south" small y; "left", "west" small x; "right", "east" large x.

Regions:
- Named parts of the map are boxes with "frame": "extent": x0, y0, x1, y1 are fractions from 0 to 1 of the map's extent, (0, 0) its bottom-left and (1, 1) its top-right, with x0 < x1 and y0 < y1. Use exactly these:
  left half [x 0..0.5, y 0..1]; right half [x 0.5..1, y 0..1]; bottom half [x 0..1, y 0..0.5]; top half [x 0..1, y 0.5..1];
  bottom-left corner [x 0..0.5, y 0..0.5]; bottom-right corner [x 0.5..1, y 0..0.5]; top-left corner [x 0..0.5, y 0.5..1]; top-right corner [x 0.5..1, y 0.5..1];
  centre [x 0.25..0.75, y 0.25..0.75].
- Places given in metres: a box with "frame": "world" ("from (1, 2) to (5, 8)": x0 1, y0 2, x1 5, y1 8), or a disc {"shape": "disc", "cx", "cy", "radius"} in metres ("within 15 m of (20, -10)"; "near (x, y)" is a radius of 10 m).
Give every region a short name as a person says it ("bottom-right corner", "left half", "centre", "within 15 m of (20, -10)").

The object:
- "stages": the regions to explore, in order: stage 1 first, then stage 2, ...; each stage is {"regions": [...]}, each region with a "weight": 1, unless the person wants less of it than of the stage's other regions ("mostly the left half, a bit of the right half" is one stage: left half 1, right half 0.3). "The left half first, then the right half" is two stages.
- "avoid": regions to stay out of ("avoid the east side", "don't go to the top half").
- "avoid_revisit": true for "don't revisit", "no backtracking", "don't go back".
- "prioritize_unknown": true for "focus on the unexplored (unknown, unseen) areas".
- "unused": the person's words you could not express with these (for example "kitchen", "hurry"); empty if none.
Use only what the person said. If nothing can be expressed, give empty "stages" and "avoid", false behaviours, and the words in "unused".

Example: "explore the bottom-right corner first, then the left half, and stay away from the centre" is
{"stages": [{"regions": [{"name": "bottom-right corner", "shape": "box", "frame": "extent", "x0": 0.5, "y0": 0, "x1": 1, "y1": 0.5, "weight": 1}]}, {"regions": [{"name": "left half", "shape": "box", "frame": "extent", "x0": 0, "y0": 0, "x1": 0.5, "y1": 1, "weight": 1}]}], "avoid": [{"name": "centre", "shape": "box", "frame": "extent", "x0": 0.25, "y0": 0.25, "x1": 0.75, "y1": 0.75}], "avoid_revisit": false, "prioritize_unknown": false, "unused": []}

Reply with the JSON object only.)PROMPT";

// The answer without one ```json … ``` fence around it.
std::string Unfenced(const std::string& content) {
  std::string s(absl::StripAsciiWhitespace(content));
  if (!absl::StartsWith(s, "```") || !absl::EndsWith(s, "```") || s.size() < 6) return s;
  const size_t first_newline = s.find('\n');
  if (first_newline == std::string::npos) return s;
  return std::string(
      absl::StripAsciiWhitespace(s.substr(first_newline + 1, s.size() - 3 - (first_newline + 1))));
}

// How deeply the JSON text nests arrays and objects (strings skipped), read without recursion:
// the parser would take any depth, but walking or printing a value nested 100,000 deep recurses
// as deep and overflows the stack.
int NestingDepth(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}
constexpr int kMaxAnswerDepth = 32;  // the schema needs 6

// A value from the answer, for a message: strings quoted and short, others by their type.
std::string Describe(const Json& j) {
  if (j.is_string()) return absl::StrCat("\"", Utf8Prefix(j.get<std::string>(), 40), "\"");
  if (j.is_number() || j.is_boolean() || j.is_null()) return j.dump();
  return j.is_array() ? "an array" : "an object";
}

absl::Status Misfit(const std::string& path, const std::string& why) {
  return absl::InvalidArgumentError(
      absl::StrCat("the answer does not fit the schema: ", path, ": ", why));
}

// Exactly the keys `keys`, and of `optional` any, no others.
absl::Status Keys(const Json& j, const std::string& path, const std::set<std::string>& keys,
                  const std::set<std::string>& optional = {}) {
  if (!j.is_object()) return Misfit(path, "not an object");
  for (const auto& [key, value] : j.items()) {
    if (!keys.count(key) && !optional.count(key)) {
      std::set<std::string> known = keys;
      known.insert(optional.begin(), optional.end());
      return Misfit(path, absl::StrCat("unknown key \"", Utf8Prefix(key, 40),
                                       "\" (known: ", absl::StrJoin(known, ", "), ")"));
    }
  }
  for (const std::string& key : keys) {
    if (!j.contains(key)) return Misfit(path, absl::StrCat("\"", key, "\" is missing"));
  }
  return absl::OkStatus();
}

absl::Status NumberAt(const Json& j, const char* key, const std::string& path, double* out) {
  if (!j[key].is_number()) return Misfit(absl::StrCat(path, ".", key), "not a number");
  *out = j[key].get<double>();
  return absl::OkStatus();
}

// `weighted`: a stage's region, which may carry a "weight" (1 when it does not: a model that
// leaves it out means the regions equally).
absl::StatusOr<PreferenceRegion> ReadRegion(const Json& j, const std::string& path, bool weighted) {
  if (!j.is_object()) return Misfit(path, "not an object");
  if (!j.contains("shape") || !j["shape"].is_string()) {
    return Misfit(path, "\"shape\" is missing or not a string");
  }
  const std::string shape = j["shape"].get<std::string>();
  const std::set<std::string> weight =
      weighted ? std::set<std::string>{"weight"} : std::set<std::string>{};
  PreferenceRegion r;
  if (shape == "box") {
    if (absl::Status s = Keys(j, path, {"name", "shape", "frame", "x0", "y0", "x1", "y1"}, weight);
        !s.ok()) {
      return s;
    }
    const std::string frame = j["frame"].is_string() ? j["frame"].get<std::string>() : "";
    if (frame != "extent" && frame != "world") {
      return Misfit(absl::StrCat(path, ".frame"),
                    absl::StrCat(Describe(j["frame"]), " is neither \"extent\" nor \"world\""));
    }
    r.frame = frame == "world" ? PreferenceRegion::Frame::kWorld : PreferenceRegion::Frame::kExtent;
    r.shape = PreferenceRegion::Shape::kBox;
    for (auto [key, field] : {std::pair{"x0", &r.x0}, std::pair{"y0", &r.y0},
                              std::pair{"x1", &r.x1}, std::pair{"y1", &r.y1}}) {
      if (absl::Status s = NumberAt(j, key, path, field); !s.ok()) return s;
    }
  } else if (shape == "disc") {
    if (absl::Status s = Keys(j, path, {"name", "shape", "cx", "cy", "radius"}, weight); !s.ok()) {
      return s;
    }
    r.frame = PreferenceRegion::Frame::kWorld;
    r.shape = PreferenceRegion::Shape::kDisc;
    for (auto [key, field] :
         {std::pair{"cx", &r.cx}, std::pair{"cy", &r.cy}, std::pair{"radius", &r.radius}}) {
      if (absl::Status s = NumberAt(j, key, path, field); !s.ok()) return s;
    }
  } else {
    return Misfit(absl::StrCat(path, ".shape"), absl::StrCat("\"", shape, "\" is not box or disc"));
  }
  if (!j["name"].is_string()) return Misfit(absl::StrCat(path, ".name"), "not a string");
  r.name = std::string(absl::StripAsciiWhitespace(j["name"].get<std::string>()));
  if (j.contains("weight")) {
    if (absl::Status s = NumberAt(j, "weight", path, &r.weight); !s.ok()) return s;
  }
  return r;
}

absl::StatusOr<std::vector<PreferenceRegion>> ReadRegions(const Json& j, const std::string& path,
                                                          bool weighted) {
  if (!j.is_array()) return Misfit(path, "not an array");
  std::vector<PreferenceRegion> out;
  for (size_t k = 0; k < j.size(); ++k) {
    absl::StatusOr<PreferenceRegion> r =
        ReadRegion(j[k], absl::StrCat(path, "[", k, "]"), weighted);
    if (!r.ok()) return r.status();
    out.push_back(std::move(*r));
  }
  return out;
}

}  // namespace

const std::string& PreferenceJsonSchema() {
  static const std::string kSchema = AnswerSchema().dump();
  return kSchema;
}

std::string PreferenceResponseFormat(const std::string& mode) {
  if (mode == "json_schema") {
    return Schema{
        {"type", "json_schema"},
        {"json_schema",
         {{"name", "structured_preference"}, {"schema", AnswerSchema()}, {"strict", true}}}}
        .dump();
  }
  if (mode == "json_object") return R"({"type":"json_object"})";
  return "";
}

std::vector<ChatTurn> PreferenceMessages(const std::string& text, const std::string& mode) {
  std::string system = kSystemPrompt;
  if (mode != "json_schema") {
    absl::StrAppend(&system, " It must match this JSON Schema:\n", PreferenceJsonSchema());
  }
  return {{"system", std::move(system)}, {"user", text}};
}

absl::StatusOr<StructuredPreference> ReadPreferenceAnswer(const std::string& content,
                                                          const std::string& text) {
  const std::string answer = Unfenced(content);
  if (const int depth = NestingDepth(answer); depth > kMaxAnswerDepth) {
    return Misfit("answer", absl::StrCat("nested ", depth,
                                         " levels deep (the schema needs 6; at "
                                         "most ",
                                         kMaxAnswerDepth, " are read)"));
  }
  Json j;
  try {
    j = Json::parse(answer);
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for 1e400
    return absl::InvalidArgumentError(
        absl::StrCat("the answer is not JSON: ", Utf8Prefix(e.what(), 200), " (it begins \"",
                     Utf8Prefix(answer, 60), "\")"));
  }
  if (absl::Status s =
          Keys(j, "answer", {"stages", "avoid", "avoid_revisit", "prioritize_unknown", "unused"});
      !s.ok()) {
    return s;
  }
  StructuredPreference p;
  p.text = text;
  if (!j["stages"].is_array()) return Misfit("stages", "not an array");
  for (size_t i = 0; i < j["stages"].size(); ++i) {
    const std::string path = absl::StrCat("stages[", i, "]");
    if (absl::Status s = Keys(j["stages"][i], path, {"regions"}); !s.ok()) return s;
    absl::StatusOr<std::vector<PreferenceRegion>> regions =
        ReadRegions(j["stages"][i]["regions"], path + ".regions", /*weighted=*/true);
    if (!regions.ok()) return regions.status();
    p.stages.push_back({std::move(*regions)});
  }
  absl::StatusOr<std::vector<PreferenceRegion>> avoid =
      ReadRegions(j["avoid"], "avoid", /*weighted=*/false);
  if (!avoid.ok()) return avoid.status();
  p.avoid = std::move(*avoid);
  for (auto [key, field] : {std::pair{"avoid_revisit", &p.avoid_revisit},
                            std::pair{"prioritize_unknown", &p.prioritize_unknown}}) {
    if (!j[key].is_boolean()) return Misfit(key, "not true or false");
    *field = j[key].get<bool>();
  }
  if (!j["unused"].is_array()) return Misfit("unused", "not an array");
  for (size_t k = 0; k < j["unused"].size(); ++k) {
    if (!j["unused"][k].is_string()) return Misfit(absl::StrCat("unused[", k, "]"), "not a string");
    p.unused.push_back(j["unused"][k].get<std::string>());
  }
  if (absl::Status s = ValidatePreference(p); !s.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("the answer's content is invalid: ", s.message()));
  }
  return p;
}

}  // namespace helm
