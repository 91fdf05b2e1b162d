#include "services/preference/preference.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <optional>
#include <regex>
#include <set>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "common/utf8.h"

namespace helm {
namespace {

using Region = PreferenceRegion;

// 12, -3.5, .5, 1e3, 2.5E-1.
const char kNumber[] = R"(([-+]?(?:\d+(?:\.\d+)?|\.\d+)(?:[eE][-+]?\d+)?))";

double Num(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

std::string Fmt(double v) { return absl::StrFormat("%g", v); }

Region WorldDisc(double cx, double cy, double r) {
  Region g;
  g.name = absl::StrCat("within ", Fmt(r), " m of (", Fmt(cx), ", ", Fmt(cy), ")");
  g.frame = Region::Frame::kWorld;
  g.shape = Region::Shape::kDisc;
  g.cx = cx;
  g.cy = cy;
  g.radius = r;
  return g;
}

Region WorldBox(double x0, double y0, double x1, double y1) {
  Region g;
  g.frame = Region::Frame::kWorld;
  g.x0 = std::min(x0, x1);
  g.x1 = std::max(x0, x1);
  g.y0 = std::min(y0, y1);
  g.y1 = std::max(y0, y1);
  g.name =
      absl::StrCat("box (", Fmt(g.x0), ", ", Fmt(g.y0), ")–(", Fmt(g.x1), ", ", Fmt(g.y1), ")");
  return g;
}

Region ExtentBox(std::string name, double x0, double y0, double x1, double y1) {
  Region g;
  g.name = std::move(name);
  g.x0 = x0;
  g.y0 = y0;
  g.x1 = x1;
  g.y1 = y1;
  return g;
}

// Direction words: 'v' = vertical (sign in `sign`: -1 bottom, +1 top), 'h' = horizontal
// (-1 left, +1 right), 'c' = centre.
struct Dir {
  char axis = 0;
  int sign = 0;
};
Dir DirectionOf(const std::string& w) {
  static const std::set<std::string> kBottom = {"bottom", "lower", "south", "southern"};
  static const std::set<std::string> kTop = {"top", "upper", "north", "northern"};
  static const std::set<std::string> kLeft = {"left", "west", "western", "leftmost"};
  static const std::set<std::string> kRight = {"right", "east", "eastern", "rightmost"};
  if (kBottom.count(w)) return {'v', -1};
  if (kTop.count(w)) return {'v', +1};
  if (kLeft.count(w)) return {'h', -1};
  if (kRight.count(w)) return {'h', +1};
  if (w == "centre" || w == "center" || w == "middle" || w == "central") return {'c', 0};
  return {};
}

bool IsFiller(const std::string& w) {
  static const std::set<std::string> k = {
      "corner", "corners", "quadrant",  "quadrants",  "half",    "halves",   "side", "sides",
      "part",   "parts",   "portion",   "portions",   "wing",    "wings",    "end",  "ends",
      "area",   "areas",   "region",    "regions",    "section", "sections", "zone", "zones",
      "box",    "boxes",   "rectangle", "rectangles", "square",  "squares"};
  return k.count(w) > 0;
}

bool IsStopword(const std::string& w) {
  static const std::set<std::string> k = {"the",
                                          "a",
                                          "an",
                                          "of",
                                          "map",
                                          "robot",
                                          "should",
                                          "must",
                                          "please",
                                          "explore",
                                          "explores",
                                          "exploring",
                                          "exploration",
                                          "explored",
                                          "investigate",
                                          "investigating",
                                          "cover",
                                          "covering",
                                          "go",
                                          "going",
                                          "head",
                                          "move",
                                          "to",
                                          "towards",
                                          "toward",
                                          "first",
                                          "firstly",
                                          "initially",
                                          "start",
                                          "starting",
                                          "begin",
                                          "beginning",
                                          "with",
                                          "and",
                                          "or",
                                          "on",
                                          "in",
                                          "at",
                                          "into",
                                          "those",
                                          "that",
                                          "this",
                                          "these",
                                          "it",
                                          "its",
                                          "is",
                                          "are",
                                          "be",
                                          "i",
                                          "we",
                                          "you",
                                          "want",
                                          "would",
                                          "like",
                                          "let's",
                                          "lets",
                                          "let",
                                          "us",
                                          "particularly",
                                          "especially",
                                          "mainly",
                                          "mostly",
                                          "primarily",
                                          "focus",
                                          "focusing",
                                          "prioritize",
                                          "prioritise",
                                          "prioritizing",
                                          "prioritising",
                                          "priority",
                                          "give",
                                          "more",
                                          "attention",
                                          "look",
                                          "check",
                                          "search",
                                          "searching",
                                          "all",
                                          "everything",
                                          "rest",
                                          "remaining",
                                          "other",
                                          "whole",
                                          "entire",
                                          "from",
                                          "for",
                                          "by",
                                          "there",
                                          "of",
                                          "then",
                                          "its",
                                          "as",
                                          "much",
                                          "possible",
                                          "try",
                                          "make",
                                          "sure",
                                          "can",
                                          "could",
                                          "now",
                                          "instead",
                                          "also",
                                          "too",
                                          "do",
                                          "does",
                                          "done",
                                          "finish",
                                          "finishing",
                                          "complete",
                                          "completing",
                                          "area",
                                          "areas",
                                          "region",
                                          "regions",
                                          "part",
                                          "parts",
                                          "space",
                                          "places",
                                          "place",
                                          "once",
                                          "efficiently",
                                          "thoroughly",
                                          "carefully",
                                          "quickly"};
  return k.count(w) > 0;
}

// Words that start a later stage when they lead a clause ("then the right half"); the ones in
// kTrailing also end a clause that belongs to a later stage ("…, the right half next").
bool IsStageBreak(const std::string& w) {
  static const std::set<std::string> k = {"then",   "afterwards", "afterward", "next",
                                          "later",  "finally",    "lastly",    "last",
                                          "before", "second",     "secondly",  "subsequently"};
  return k.count(w) > 0;
}
bool IsTrailingStageMark(const std::string& w) {
  static const std::set<std::string> k = {"next",   "later",    "last",      "lastly",
                                          "second", "secondly", "afterwards"};
  return k.count(w) > 0;
}

bool IsClauseBreak(const std::string& w) {
  return w == "." || w == "but" || w == "however" || w == "while" || w == "whereas";
}

std::vector<std::string> Tokenise(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(std::move(cur));
    cur.clear();
  };
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (static_cast<unsigned char>(c) >= 0x80) {
      // A UTF-8 sequence (the text was checked): letters and symbols are part of a word ("Hälfte",
      // "🚀" — reported unused as a whole), punctuation (U+00A0–U+00BF, U+2000–U+206F,
      // U+3000–U+303F: no-break space, « », dashes, quotes, ellipsis) separates.
      size_t len = 1;
      while (i + len < s.size() && (static_cast<unsigned char>(s[i + len]) & 0xC0) == 0x80) ++len;
      const unsigned char b0 = static_cast<unsigned char>(s[i]);
      const unsigned char b1 = len > 1 ? static_cast<unsigned char>(s[i + 1]) : 0;
      const bool punctuation = (b0 == 0xC2 && b1 >= 0xA0 && b1 <= 0xBF) ||
                               (b0 == 0xE2 && (b1 == 0x80 || b1 == 0x81)) ||
                               (b0 == 0xE3 && b1 == 0x80);
      if (punctuation) {
        flush();
      } else {
        cur.append(s, i, len);
      }
      i += len - 1;
    } else if (absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '@' || c == '\'') {
      cur += c;
    } else if (c == '.' && i + 1 < s.size() && absl::ascii_isdigit(s[i + 1]) && !cur.empty() &&
               absl::ascii_isdigit(cur.back())) {
      cur += c;  // a decimal point
    } else {
      flush();
      if (c == ',') out.push_back(",");
      if (c == '.' || c == ';' || c == '!' || c == '?') out.push_back(".");
    }
  }
  flush();
  // Compass compounds read as their two halves ("southwest" = "south west").
  std::vector<std::string> split;
  for (std::string& w : out) {
    bool done = false;
    for (const char* v : {"south", "north"}) {
      for (const char* h : {"west", "east"}) {
        if (w == absl::StrCat(v, h) || w == absl::StrCat(v, h, "ern")) {
          split.push_back(v);
          split.push_back(h);
          done = true;
        }
      }
    }
    if (!done) split.push_back(std::move(w));
  }
  return split;
}

// The quadrants of the map's extent that no region of `stage` covers, as one stage (two that
// form a half named as the half): what "the rest of the map" is next to halves and corners.
// INVALID_ARGUMENT where a region is not made of quadrants (the centre, a disc, a box) or nothing
// is left.
absl::StatusOr<PreferenceStage> RestOfTheMap(const PreferenceStage& stage) {
  auto on_grid = [](double v) { return v == 0.0 || v == 0.5 || v == 1.0; };
  bool covered[2][2] = {{false, false}, {false, false}};  // [column: left, right][row: bottom, top]
  for (const Region& r : stage.regions) {
    if (r.frame != Region::Frame::kExtent || r.shape != Region::Shape::kBox || !on_grid(r.x0) ||
        !on_grid(r.x1) || !on_grid(r.y0) || !on_grid(r.y1)) {
      return absl::InvalidArgumentError(
          absl::StrCat("the rest of the map beside the ", r.name, " is not a region I can name"));
    }
    for (int c = 0; c < 2; ++c) {
      for (int row = 0; row < 2; ++row) {
        if (r.x0 <= 0.5 * c && r.x1 >= 0.5 * (c + 1) && r.y0 <= 0.5 * row &&
            r.y1 >= 0.5 * (row + 1)) {
          covered[c][row] = true;
        }
      }
    }
  }
  PreferenceStage rest;
  bool taken[2][2] = {{false, false}, {false, false}};
  auto half = [&](const char* name, int c0, int r0, int c1, int r1) {
    if (covered[c0][r0] || covered[c1][r1] || taken[c0][r0] || taken[c1][r1]) return;
    taken[c0][r0] = taken[c1][r1] = true;
    rest.regions.push_back(ExtentBox(name, 0.5 * std::min(c0, c1), 0.5 * std::min(r0, r1),
                                     0.5 * (std::max(c0, c1) + 1), 0.5 * (std::max(r0, r1) + 1)));
  };
  half("left half", 0, 0, 0, 1);
  half("right half", 1, 0, 1, 1);
  half("bottom half", 0, 0, 1, 0);
  half("top half", 0, 1, 1, 1);
  for (int c = 0; c < 2; ++c) {
    for (int row = 0; row < 2; ++row) {
      if (covered[c][row] || taken[c][row]) continue;
      rest.regions.push_back(ExtentBox(
          absl::StrCat(row == 0 ? "bottom" : "top", "-", c == 0 ? "left" : "right", " corner"),
          0.5 * c, 0.5 * row, 0.5 * (c + 1), 0.5 * (row + 1)));
    }
  }
  if (rest.regions.empty()) return absl::InvalidArgumentError("that is the whole map");
  return rest;
}

}  // namespace

absl::Status CheckPreferenceText(std::string_view text) {
  if (text.size() > kMaxPreferenceTextBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat("preference: ", text.size(), " bytes (", QuotedPreference(text), "); at most ",
                     kMaxPreferenceTextBytes, " — say it in fewer words"));
  }
  const std::string valid = Utf8Prefix(text);
  if (valid != text) {
    size_t at = 0;
    while (at < text.size() && valid[at] == text[at]) ++at;
    return absl::InvalidArgumentError(absl::StrCat("preference: not valid UTF-8 (byte ", at, " of ",
                                                   text.size(), "); send the words as UTF-8"));
  }
  if (!text.empty() &&
      absl::StripAsciiWhitespace(absl::string_view(text.data(), text.size())).empty()) {
    return absl::InvalidArgumentError(
        "preference: only whitespace; say where to explore first, what to avoid or how to move, "
        "e.g. \"explore the bottom-left corner first\", \"avoid the east side\" (an empty text, "
        "where allowed, means no preference)");
  }
  return absl::OkStatus();
}

std::string QuotedPreference(std::string_view text) {
  constexpr size_t kChars = 60;
  size_t bytes = 0, chars = 0;
  while (bytes < text.size() && chars < kChars) {
    ++bytes;
    while (bytes < text.size() && (static_cast<unsigned char>(text[bytes]) & 0xC0) == 0x80) ++bytes;
    ++chars;
  }
  std::string out = absl::StrCat("\"", Utf8Prefix(text.substr(0, bytes)));
  absl::StrAppend(&out, bytes < text.size() ? "…\"" : "\"");
  return out;
}

absl::StatusOr<StructuredPreference> CompilePreference(const std::string& text) {
  if (absl::Status s = CheckPreferenceText(text); !s.ok()) return s;
  StructuredPreference p;
  p.text = text;
  // Lower case; typographic apostrophes as ASCII ones ("don’t").
  std::string s = absl::StrReplaceAll(absl::AsciiStrToLower(text), {{"\xe2\x80\x99", "'"}});
  if (text.empty()) {
    return absl::InvalidArgumentError(
        "preference: empty; say where to explore first, what to avoid or how to move, e.g. "
        "\"explore the bottom-left corner first\", \"the left half first, then the right half\", "
        "\"avoid the east side\", \"don't revisit\"");
  }

  // 1. Regions given with coordinates become placeholder tokens "@r<k>".
  std::vector<Region> world;
  auto replace_all = [&](const std::regex& re, auto make) {
    std::string out;
    auto begin = std::sregex_iterator(s.begin(), s.end(), re);
    size_t last = 0;
    for (auto it = begin; it != std::sregex_iterator(); ++it) {
      out.append(s, last, it->position() - last);
      world.push_back(make(*it));
      absl::StrAppend(&out, " @r", world.size() - 1, " ");
      last = it->position() + it->length();
    }
    out.append(s, last, std::string::npos);
    s = out;
  };
  const std::string n = kNumber;
  replace_all(std::regex("within\\s+" + n + "\\s*(?:m|metres|meters|metre|meter)?\\s+" +
                         "(?:of|from|around)\\s+(?:the\\s+point\\s+)?\\(?\\s*" + n + "\\s*,\\s*" +
                         n + "\\s*\\)?"),
              [](const std::smatch& m) {
                return WorldDisc(Num(m[2].str()), Num(m[3].str()), Num(m[1].str()));
              });
  // "near (10, 5) within 8 metres": the radius after the point.
  replace_all(
      std::regex("(?:near|around|close\\s+to)\\s+\\(\\s*" + n + "\\s*,\\s*" + n +
                 "\\s*\\)\\s*,?\\s*within\\s+" + n + "\\s*(?:m|metres|meters|metre|meter)?\\b"),
      [](const std::smatch& m) {
        return WorldDisc(Num(m[1].str()), Num(m[2].str()), Num(m[3].str()));
      });
  replace_all(
      std::regex("(?:near|around|close\\s+to)\\s+\\(\\s*" + n + "\\s*,\\s*" + n + "\\s*\\)"),
      [](const std::smatch& m) {
        return WorldDisc(Num(m[1].str()), Num(m[2].str()), 10.0);  // "near": 10 m
      });
  replace_all(std::regex("(?:from|between)\\s+\\(\\s*" + n + "\\s*,\\s*" + n +
                         "\\s*\\)\\s+(?:to|and)\\s+\\(\\s*" + n + "\\s*,\\s*" + n + "\\s*\\)"),
              [](const std::smatch& m) {
                return WorldBox(Num(m[1].str()), Num(m[2].str()), Num(m[3].str()), Num(m[4].str()));
              });

  // 2. Behaviours.
  static const std::regex kRevisit(
      "(?:(?:don'?t|do\\s+not|never|avoid|no|without|not|minimi[sz]e)\\s+"
      "(?:re-?visit\\w*|going\\s+back|go\\s+back|backtrack\\w*|return\\w*)"
      "(?:\\s+to\\s+(?:visited|explored|old)\\s+\\w+)?)|(?:no\\s+re-?visits?)");
  if (std::regex_search(s, kRevisit)) {
    p.avoid_revisit = true;
    s = std::regex_replace(s, kRevisit, " . ");
  }
  static const std::regex kUnknown(
      "\\b(?:unexplored|unknown|unseen|uncharted|unvisited|new)\\s+"
      "(?:regions?|areas?|parts?|space|places?|territory|ground|spaces)\\b|"
      "\\b(?:unexplored|unknown|unseen|uncharted)\\b");
  if (std::regex_search(s, kUnknown)) {
    p.prioritize_unknown = true;
    s = std::regex_replace(s, kUnknown, " ");
  }

  // 3. Stages, clauses, regions.
  const std::vector<std::string> t = Tokenise(s);
  std::vector<PreferenceStage> stages(1);
  bool avoiding = false;
  size_t clause_start = 0;  // regions of the current stage added before this clause
  size_t last_trigger = 0;  // token index of the last avoid word
  std::vector<std::string> unused;
  auto add = [&](Region g) {
    std::vector<Region>& into = avoiding ? p.avoid : stages.back().regions;
    if (std::none_of(into.begin(), into.end(), [&](const Region& r) { return r.name == g.name; })) {
      into.push_back(std::move(g));
    }
  };
  auto note_unused = [&](const std::string& w) {
    if (std::find(unused.begin(), unused.end(), w) == unused.end()) unused.push_back(w);
  };
  // "the left half last" (nothing before it): the rest of the map first — set below.
  std::string rest_first_word;
  // "the right half after the left half": the regions from after_split on come first; "after the
  // left half, the right half": the clause after "after" is the first stage (after_leads).
  std::optional<size_t> after_split;
  bool after_leads = false;
  auto close_after = [&] {
    std::vector<Region>& cur = stages.back().regions;
    if (after_split && stages.size() == 1 && *after_split < cur.size()) {
      PreferenceStage earlier, later;
      earlier.regions.assign(cur.begin() + static_cast<long>(*after_split), cur.end());
      later.regions.assign(cur.begin(), cur.begin() + static_cast<long>(*after_split));
      stages = {std::move(earlier), std::move(later)};
      clause_start = stages.back().regions.size();
    } else if (after_split) {
      note_unused("after");
    }
    after_split.reset();
    if (after_leads && !stages.back().regions.empty()) {
      stages.emplace_back();
      clause_start = 0;
    }
    after_leads = false;
  };
  for (size_t i = 0; i < t.size(); ++i) {
    const std::string& w = t[i];
    const std::string next = i + 1 < t.size() ? t[i + 1] : "";
    const bool clause_ends = next.empty() || next == "," || IsClauseBreak(next);
    if ((IsTrailingStageMark(w) || w == "after") && clause_ends) {
      // "the left half first, the right half next": this clause's regions form the next stage.
      std::vector<Region>& cur = stages.back().regions;
      if (clause_start > 0 && clause_start < cur.size()) {
        PreferenceStage later;
        later.regions.assign(cur.begin() + static_cast<long>(clause_start), cur.end());
        cur.resize(clause_start);
        stages.push_back(std::move(later));
      } else if (clause_start == 0 && stages.size() == 1 && !cur.empty() && !avoiding) {
        rest_first_word = w;  // nothing came before: the rest of the map does
      }
      clause_start = stages.back().regions.size();
      continue;
    }
    if (w == "after" && next != "that" && next != "this" && !avoiding) {
      if (stages.back().regions.size() > clause_start) {
        after_split = stages.back().regions.size();
      } else if (stages.size() == 1 && stages.back().regions.empty()) {
        after_leads = true;
      } else {
        note_unused("after");
      }
      continue;
    }
    if (IsStageBreak(w) || (w == "after" && (next == "that" || next == "this")) ||
        (w == "followed" && next == "by") || (w == "and" && next == "then")) {
      close_after();
      if (w == "after" || w == "followed") ++i;
      if (!stages.back().regions.empty()) stages.emplace_back();
      avoiding = false;
      clause_start = 0;
      continue;
    }
    if (w == "first" || w == "firstly" || w == "initially") {
      clause_start = stages.back().regions.size();  // what came before is the first stage
      continue;
    }
    if (IsClauseBreak(w) || w == ",") {
      close_after();
      if (w != ",") avoiding = false;
      clause_start = stages.back().regions.size();
      continue;
    }
    if (w == "avoid" || w == "skip" || w == "ignore" || w == "except" || w == "excluding" ||
        w == "exclude" || w == "away" || w == "not" || w == "never" || w == "don't" ||
        w == "dont" || (w == "stay" && next == "out") || (w == "keep" && next == "out") ||
        (w == "steer" && next == "clear")) {
      // "stay away from", "keep out of", "do not go to", "don't enter", "never visit", "not the"
      avoiding = true;
      last_trigger = i;
      if (w == "stay" || w == "keep" || w == "steer") ++i;
      continue;
    }
    static const std::set<std::string> kPositive = {
        "explore",    "exploring",   "cover",         "covering", "focus", "prioritize",
        "prioritise", "investigate", "investigating", "head",     "go",    "going",
        "visit",      "visiting",    "start",         "begin"};
    if (avoiding && kPositive.count(w) && i > last_trigger + 2) {
      avoiding = false;  // "avoid the east side, explore the west": a new, positive clause
    }
    if (w == "stay" || w == "keep" || w == "steer" || w == "do" || w == "clear" || w == "out" ||
        w == "enter" || w == "entering" || w == "visit" || w == "visiting" || w == "apart") {
      continue;  // verbs around an avoid trigger ("do not enter", "keep out of")
    }
    if (w.rfind("@r", 0) == 0) {
      add(world[std::strtoul(w.c_str() + 2, nullptr, 10)]);
      continue;
    }
    const Dir d = DirectionOf(w);
    if (d.axis == 'c') {
      add(ExtentBox("centre", 0.25, 0.25, 0.75, 0.75));
      while (i + 1 < t.size() && IsFiller(t[i + 1])) ++i;
      continue;
    }
    if (d.axis != 0) {
      const Dir e = DirectionOf(next);
      const bool pair = (d.axis == 'v' && e.axis == 'h') || (d.axis == 'h' && e.axis == 'v');
      if (pair) {
        const int v = d.axis == 'v' ? d.sign : e.sign;
        const int h = d.axis == 'h' ? d.sign : e.sign;
        ++i;
        add(ExtentBox(
            absl::StrCat(v < 0 ? "bottom" : "top", "-", h < 0 ? "left" : "right", " corner"),
            h < 0 ? 0.0 : 0.5, v < 0 ? 0.0 : 0.5, h < 0 ? 0.5 : 1.0, v < 0 ? 0.5 : 1.0));
      } else if (d.axis == 'v') {
        add(ExtentBox(d.sign < 0 ? "bottom half" : "top half", 0.0, d.sign < 0 ? 0.0 : 0.5, 1.0,
                      d.sign < 0 ? 0.5 : 1.0));
      } else {
        add(ExtentBox(d.sign < 0 ? "left half" : "right half", d.sign < 0 ? 0.0 : 0.5, 0.0,
                      d.sign < 0 ? 0.5 : 1.0, 1.0));
      }
      while (i + 1 < t.size() && IsFiller(t[i + 1])) ++i;
      continue;
    }
    if (w == "," || IsStopword(w) || IsFiller(w)) continue;
    note_unused(w);
  }
  close_after();
  for (PreferenceStage& st : stages) {
    if (!st.regions.empty()) p.stages.push_back(std::move(st));
  }
  if (!rest_first_word.empty() && p.stages.size() == 1) {
    absl::StatusOr<PreferenceStage> rest = RestOfTheMap(p.stages[0]);
    if (!rest.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("preference ", QuotedPreference(text), ": \"", rest_first_word,
                       "\" with nothing before it means the rest of the map first, but ",
                       rest.status().message(),
                       "; say what comes first, e.g. \"the right half first, then the "
                       "left half\""));
    }
    p.stages.insert(p.stages.begin(), std::move(*rest));
  }
  p.unused = std::move(unused);
  if (p.stages.empty() && p.avoid.empty() && !p.avoid_revisit && !p.prioritize_unknown) {
    return absl::InvalidArgumentError(absl::StrCat(
        "preference: nothing in ", QuotedPreference(text),
        " names a region (a half, a corner, the centre, \"within R m of (x, y)\"), an area to "
        "avoid or a behaviour; say e.g. \"explore the bottom-left corner first\", \"the left half "
        "first, then the right half\", \"avoid the east side\", \"don't revisit\"",
        p.unused.empty()
            ? ""
            : absl::StrCat("; could not use: ", Utf8Prefix(absl::StrJoin(p.unused, ", "), 200),
                           absl::StrJoin(p.unused, ", ").size() > 200 ? "…" : "")));
  }
  // What the words say must also make sense ("within 0 m of …", a box of no area): the same check
  // as for a structured form from a model or a client.
  if (absl::Status valid = ValidatePreference(p); !valid.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("preference ", QuotedPreference(text), ": ", valid.message()));
  }
  return p;
}

namespace {

constexpr double kMaxMetres = 1e6;
constexpr size_t kMaxRegions = 32;

// "the left half", "the area within 8 m of (10, 5)".
std::string TheRegion(const PreferenceRegion& r) {
  return absl::StrCat(r.shape == PreferenceRegion::Shape::kDisc ? "the area " : "the ", r.name);
}

// Whether region `r` lies wholly inside `a`, where both are in the same frame (extent boxes; world
// boxes and discs); regions of different frames are never said to be inside each other.
bool Inside(const PreferenceRegion& r, const PreferenceRegion& a) {
  using Shape = PreferenceRegion::Shape;
  if (r.frame != a.frame) return false;
  double x0 = r.x0, x1 = r.x1, y0 = r.y0, y1 = r.y1;
  if (r.shape == Shape::kDisc) {
    x0 = r.cx - r.radius;
    x1 = r.cx + r.radius;
    y0 = r.cy - r.radius;
    y1 = r.cy + r.radius;
  }
  if (a.shape == Shape::kBox) return x0 >= a.x0 && x1 <= a.x1 && y0 >= a.y0 && y1 <= a.y1;
  // Inside a disc: every corner of r's box (a disc: its bounding box is enough only when it is
  // the same disc or smaller and inside).
  if (r.shape == Shape::kDisc) {
    return std::hypot(r.cx - a.cx, r.cy - a.cy) + r.radius <= a.radius;
  }
  for (double x : {x0, x1}) {
    for (double y : {y0, y1}) {
      if (std::hypot(x - a.cx, y - a.cy) > a.radius) return false;
    }
  }
  return true;
}

absl::Status CheckRegion(const PreferenceRegion& r, const std::string& path) {
  auto bad = [&](const std::string& why) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, r.name.empty() ? "" : absl::StrCat(" ", QuotedPreference(r.name)), ": ", why));
  };
  if (r.name.empty()) return bad("name: must not be empty");
  if (r.name.size() > 120) return bad("name: longer than 120 characters");
  if (!std::isfinite(r.weight) || r.weight <= 0) {
    return bad(absl::StrCat("weight ", Fmt(r.weight), " must be > 0"));
  }
  auto finite = [](std::initializer_list<double> vs) {
    return std::all_of(vs.begin(), vs.end(),
                       [](double v) { return std::isfinite(v) && std::abs(v) <= kMaxMetres; });
  };
  if (r.shape == PreferenceRegion::Shape::kDisc) {
    if (r.frame != PreferenceRegion::Frame::kWorld) {
      return bad("a disc is given in world metres (frame world), not as fractions of the extent");
    }
    if (!finite({r.cx, r.cy, r.radius})) {
      return bad("cx, cy, radius: must be finite metres within 1e6");
    }
    if (r.radius <= 0) return bad(absl::StrCat("radius ", Fmt(r.radius), " m must be > 0"));
    return absl::OkStatus();
  }
  if (!finite({r.x0, r.y0, r.x1, r.y1})) return bad("x0, y0, x1, y1: must be finite within 1e6");
  if (r.frame == PreferenceRegion::Frame::kExtent) {
    for (auto [key, v] : {std::pair{"x0", r.x0}, std::pair{"y0", r.y0}, std::pair{"x1", r.x1},
                          std::pair{"y1", r.y1}}) {
      if (v < 0 || v > 1) {
        return bad(absl::StrCat(
            key, " ", Fmt(v), " is outside 0..1 (extent boxes are fractions of the map's extent)"));
      }
    }
  }
  if (!(r.x0 < r.x1)) return bad(absl::StrCat("x0 ", Fmt(r.x0), " must be < x1 ", Fmt(r.x1)));
  if (!(r.y0 < r.y1)) return bad(absl::StrCat("y0 ", Fmt(r.y0), " must be < y1 ", Fmt(r.y1)));
  return absl::OkStatus();
}

}  // namespace

absl::Status ValidatePreference(const StructuredPreference& p) {
  if (p.stages.size() > kMaxRegions) {
    return absl::InvalidArgumentError(
        absl::StrCat("stages: ", p.stages.size(), " stages; at most ", kMaxRegions));
  }
  for (size_t i = 0; i < p.stages.size(); ++i) {
    const std::vector<PreferenceRegion>& rs = p.stages[i].regions;
    if (rs.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("stages[", i, "]: has no region"));
    }
    if (rs.size() > kMaxRegions) {
      return absl::InvalidArgumentError(
          absl::StrCat("stages[", i, "].regions: ", rs.size(), " regions; at most ", kMaxRegions));
    }
    for (size_t k = 0; k < rs.size(); ++k) {
      if (absl::Status s = CheckRegion(rs[k], absl::StrCat("stages[", i, "].regions[", k, "]"));
          !s.ok()) {
        return s;
      }
    }
  }
  if (p.avoid.size() > kMaxRegions) {
    return absl::InvalidArgumentError(
        absl::StrCat("avoid: ", p.avoid.size(), " regions; at most ", kMaxRegions));
  }
  for (size_t k = 0; k < p.avoid.size(); ++k) {
    if (absl::Status s = CheckRegion(p.avoid[k], absl::StrCat("avoid[", k, "]")); !s.ok()) {
      return s;
    }
  }
  if (p.stages.empty() && p.avoid.empty() && !p.avoid_revisit && !p.prioritize_unknown) {
    return absl::InvalidArgumentError(
        "names no region to explore, region to avoid or behaviour (avoid_revisit, "
        "prioritize_unknown)");
  }
  for (size_t i = 0; i < p.stages.size(); ++i) {
    for (const PreferenceRegion& r : p.stages[i].regions) {
      for (const PreferenceRegion& a : p.avoid) {
        if (Inside(r, a)) {
          return absl::InvalidArgumentError(absl::StrCat(
              TheRegion(r), " is both to explore (stage ", i + 1, ") and inside ", TheRegion(a),
              " to stay out of; drop one, or avoid a smaller part of it"));
        }
      }
    }
  }
  return absl::OkStatus();
}

MapBounds BoundsOf(const Grid& g) {
  return {g.origin_x(), g.origin_y(), g.origin_x() + (g.width() - 1) * kCellSize,
          g.origin_y() + (g.height() - 1) * kCellSize};
}

bool RegionContains(const PreferenceRegion& r, const MapBounds& b, const Point2& p) {
  if (r.shape == PreferenceRegion::Shape::kDisc) {
    return std::hypot(p.x - r.cx, p.y - r.cy) <= r.radius;
  }
  if (r.frame == PreferenceRegion::Frame::kWorld) {
    return p.x >= r.x0 && p.x <= r.x1 && p.y >= r.y0 && p.y <= r.y1;
  }
  const double w = b.x1 - b.x0, h = b.y1 - b.y0;
  return p.x >= b.x0 + r.x0 * w && p.x <= b.x0 + r.x1 * w && p.y >= b.y0 + r.y0 * h &&
         p.y <= b.y0 + r.y1 * h;
}

bool AnyRegionContains(const std::vector<PreferenceRegion>& regions, const MapBounds& b,
                       const Point2& p) {
  return std::any_of(regions.begin(), regions.end(),
                     [&](const PreferenceRegion& r) { return RegionContains(r, b, p); });
}

namespace {

// A box region's corners in world metres.
MapBounds BoxInWorld(const PreferenceRegion& r, const MapBounds& b) {
  if (r.frame == PreferenceRegion::Frame::kWorld) return {r.x0, r.y0, r.x1, r.y1};
  const double w = b.x1 - b.x0, h = b.y1 - b.y0;
  return {b.x0 + r.x0 * w, b.y0 + r.y0 * h, b.x0 + r.x1 * w, b.y0 + r.y1 * h};
}

}  // namespace

double DistanceToRegion(const PreferenceRegion& r, const MapBounds& b, const Point2& p) {
  if (r.shape == PreferenceRegion::Shape::kDisc) {
    return std::max(0.0, std::hypot(p.x - r.cx, p.y - r.cy) - r.radius);
  }
  const MapBounds box = BoxInWorld(r, b);
  const double dx = std::max({box.x0 - p.x, 0.0, p.x - box.x1});
  const double dy = std::max({box.y0 - p.y, 0.0, p.y - box.y1});
  return std::hypot(dx, dy);
}

double DistanceToRegions(const std::vector<PreferenceRegion>& regions, const MapBounds& b,
                         const Point2& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const PreferenceRegion& r : regions) best = std::min(best, DistanceToRegion(r, b, p));
  return best;
}

StructuredPreference InWorldFrame(const StructuredPreference& p, const MapBounds& b) {
  StructuredPreference out = p;
  auto resolve = [&](PreferenceRegion& r) {
    if (r.shape != PreferenceRegion::Shape::kBox || r.frame == PreferenceRegion::Frame::kWorld) {
      return;
    }
    const MapBounds box = BoxInWorld(r, b);
    r.frame = PreferenceRegion::Frame::kWorld;
    r.x0 = box.x0;
    r.y0 = box.y0;
    r.x1 = box.x1;
    r.y1 = box.y1;
  };
  for (PreferenceStage& s : out.stages) {
    for (PreferenceRegion& r : s.regions) resolve(r);
  }
  for (PreferenceRegion& r : out.avoid) resolve(r);
  return out;
}

std::string DescribeInWorld(const StructuredPreference& p, const MapBounds& b) {
  auto regions = [&](const std::vector<PreferenceRegion>& rs) {
    std::vector<std::string> n;
    for (const PreferenceRegion& r : rs) {
      if (r.shape == PreferenceRegion::Shape::kDisc) {
        n.push_back(absl::StrFormat("%s: centre (%.1f, %.1f), radius %.1f m", r.name, r.cx, r.cy,
                                    r.radius));
      } else {
        const MapBounds box = BoxInWorld(r, b);
        n.push_back(absl::StrFormat("%s: x %.1f to %.1f m, y %.1f to %.1f m", r.name, box.x0,
                                    box.x1, box.y0, box.y1));
      }
    }
    return absl::StrCat("[", absl::StrJoin(n, " + "), "]");
  };
  std::vector<std::string> parts;
  if (!p.stages.empty()) {
    std::vector<std::string> st;
    for (size_t i = 0; i < p.stages.size(); ++i) {
      st.push_back(absl::StrCat("stage ", i + 1, " ", regions(p.stages[i].regions)));
    }
    parts.push_back(absl::StrJoin(st, " then "));
  }
  if (!p.avoid.empty()) parts.push_back(absl::StrCat("avoid ", regions(p.avoid)));
  if (p.avoid_revisit) parts.push_back("do not revisit explored places");
  if (p.prioritize_unknown) parts.push_back("unexplored space first");
  return absl::StrJoin(parts, "; ");
}

std::string StructuredPreference::Summary() const {
  auto names = [](const std::vector<PreferenceRegion>& rs) {
    std::vector<std::string> n;
    for (const PreferenceRegion& r : rs) n.push_back(r.name);
    return absl::StrCat("[", absl::StrJoin(n, " + "), "]");
  };
  std::vector<std::string> parts;
  if (!stages.empty()) {
    std::vector<std::string> st;
    for (const PreferenceStage& s : stages) st.push_back(names(s.regions));
    parts.push_back(absl::StrCat("stages: ", absl::StrJoin(st, " then ")));
  }
  if (!avoid.empty()) parts.push_back(absl::StrCat("avoid: ", names(avoid)));
  if (avoid_revisit) parts.push_back("avoid_revisit");
  if (prioritize_unknown) parts.push_back("prioritize_unknown");
  return absl::StrJoin(parts, "; ");
}

std::string StructuredPreference::Understood() const {
  auto named = [](const PreferenceRegion& r) { return TheRegion(r); };
  std::vector<std::string> parts;
  for (size_t i = 0; i < stages.size(); ++i) {
    std::vector<std::string> n;
    for (const PreferenceRegion& r : stages[i].regions) n.push_back(named(r));
    parts.push_back(absl::StrCat(i == 0 ? "first " : "then ", absl::StrJoin(n, " and ")));
  }
  if (!avoid.empty()) {
    std::vector<std::string> n;
    for (const PreferenceRegion& r : avoid) n.push_back(named(r));
    parts.push_back(absl::StrCat("stay out of ", absl::StrJoin(n, " and ")));
  }
  if (avoid_revisit) parts.push_back("do not revisit explored places");
  if (prioritize_unknown) parts.push_back("unexplored space first");
  if (parts.empty()) return "no preference: plain exploration";
  std::string out = absl::StrJoin(parts, "; ");
  if (!unused.empty()) absl::StrAppend(&out, " (could not use: ", absl::StrJoin(unused, ", "), ")");
  return out;
}

}  // namespace helm
