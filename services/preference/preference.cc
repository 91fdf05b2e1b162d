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
#include "absl/strings/str_split.h"
#include "common/utf8.h"

namespace helm {
namespace {

using Region = PreferenceRegion;

// 12, -3.5, .5, 1e3, 2.5E-1, "- 10".
// Repetitions are bounded throughout: std::regex recurses once per repetition, and a long run
// of digits or words must not exhaust a thread's stack.
// The weight of a region said with "a bit of" (or not said beside one said with "mostly"), against
// 1 for the others of its stage.
constexpr double kLessWeight = 0.3;

const char kNumber[] = R"(([-+]?\s?(?:\d{1,24}(?:\.\d{0,24})?|\.\d{1,24})(?:[eE][-+]?\d{1,4})?))";

double Num(const std::string& s) {
  std::string t;
  for (char c : s) {
    if (c != ' ') t += c;
  }
  return std::strtod(t.c_str(), nullptr);
}

bool IsNumberWord(const std::string& w) {
  if (w.empty()) return false;
  char* end = nullptr;
  std::strtod(w.c_str(), &end);
  return end == w.c_str() + w.size();
}

// Words that change what the rest means — a negation, a quantity, an order — when the compiler
// could not place them: it refuses rather than act on a reading the person did not mean. The
// hint says how to put it instead; none for other words.
std::string GuardHint(const std::string& w) {
  static const std::set<std::string> kNegation = {
      "no",        "not",    "never",    "none",    "nothing", "nowhere", "without",
      "unless",    "except", "leave",    "leaving", "off",     "limits",  "forbidden",
      "dangerous", "forget", "anywhere", "nor",     "neither", "ever"};
  static const std::set<std::string> kRelation = {
      "far",       "below",     "above",   "under",   "beneath",        "beyond",
      "outskirts", "periphery", "edges",   "borders", "relative_place", "or",
      "either",    "whichever", "between", "random",  "randomly"};
  if (w == "if") {
    return "\"if\" makes it depend on something I cannot see; say what to do, e.g. \"explore the "
           "top-right corner first\"";
  }
  static const std::set<std::string> kQuantity = {
      "percent", "quarter", "quarters", "third", "thirds", "fifth", "tenth", "fraction", "radius",
      "m",       "metre",   "metres",   "meter", "meters", "km",    "x",     "y"};
  static const std::set<std::string> kOrder = {"step", "stage", "phase", "only"};
  if (kNegation.count(w)) {
    return absl::StrCat("\"", w,
                        "\" may turn a part of it around, and I cannot tell which part; "
                        "say what to keep out of, e.g. \"avoid the east side\"");
  }
  if (IsNumberWord(w) || kQuantity.count(w)) {
    return absl::StrCat("\"", w,
                        "\" is a number or measure I could not place; give a region "
                        "with coordinates, e.g. \"within 15 m of (20, -10)\", \"the box from "
                        "(0, 0) to (20, 10)\", or name a half, a corner or the centre");
  }
  if (w == "relative_place") {
    return "a place named from \"it\" (\"next to it\", \"to its right\") is not one I can find; "
           "name the region itself, e.g. \"the top-right corner\"";
  }
  if (kRelation.count(w)) {
    return absl::StrCat("\"", w,
                        "\" places a region beside another or offers a choice, which I cannot "
                        "do; name the region itself (a half, a corner, the centre, \"the left half "
                        "of the top half\") or give a box, e.g. \"the box from (0, 0) to (20, "
                        "10)\"");
  }
  if (kOrder.count(w)) {
    return absl::StrCat("\"", w,
                        "\" limits or orders something I could not tell; say e.g. "
                        "\"the left half first, then the right half\" or \"stay in the left "
                        "half\"");
  }
  return "";
}

// Edit distance (insertions, deletions, substitutions) with a swap of two neighbours as one
// edit ("thne": "then").
size_t SwapEditDistance(const std::string& a, const std::string& b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

// The word that orders or negates that `w` is probably a misspelling of ("avoud": "avoid",
// "revist": "revisit", "thne": "then"), or "".
std::string NearOrderWord(const std::string& w) {
  static const std::set<std::string> kWords = {"than", "them", "they",   "when",
                                               "thin", "thee", "avoids", "except"};
  if (w == "les" || w == "lesss" || w == "lees") return "less";
  if (w.size() < 4 || w.size() > 12 || kWords.count(w)) return "";
  // Misspelt, these change what the rest means; a misspelt "explore" or "first" does not.
  // ("the left half, especialy the top" was both halves, the top-right corner too.)
  // So do the words that weigh ("les time in the left half" was the left half first, "the left
  // half, mosty the bottom" both halves).
  for (const char* k : {"avoid", "revisit", "except", "then", "especially", "particularly",
                        "mostly", "mainly", "briefly", "slightly"}) {
    const std::string word = k;
    if (w != word && w[0] == word[0] && SwapEditDistance(w, word) <= 1) return word;
  }
  return "";
}

// The region word `w` is probably a misspelling of ("botom": "bottom"), or "".
std::string NearRegionWord(const std::string& w) {
  // Direction words only: a misspelt "corner" or "half" changes nothing the direction says.
  static const char* const kWords[] = {
      "bottom", "top",    "left",   "right",  "upper",    "lower",    "north",   "south",  "east",
      "west",   "centre", "center", "middle", "northern", "southern", "eastern", "western"};
  if (w.size() < 3 || IsNumberWord(w)) return "";
  std::string best;
  size_t best_d = 3;
  for (const char* k : kWords) {
    const std::string word = k;
    const size_t d = SwapEditDistance(w, word);
    const bool near = d == 1 || (d == 2 && word.size() >= 6 && w.compare(0, 2, word, 0, 2) == 0);
    if (w != word && near && d < best_d) {
      best = word;
      best_d = d;
    }
  }
  return best;
}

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
  static const std::set<std::string> kBottom = {"bottom",   "lower",     "south",
                                                "southern", "southward", "southwards"};
  static const std::set<std::string> kTop = {"top",      "upper",     "north",
                                             "northern", "northward", "northwards"};
  static const std::set<std::string> kLeft = {"left",     "west",     "western",
                                              "leftmost", "westward", "westwards"};
  static const std::set<std::string> kRight = {"right",     "east",     "eastern",
                                               "rightmost", "eastward", "eastwards"};
  if (kBottom.count(w)) return {'v', -1};
  if (kTop.count(w)) return {'v', +1};
  if (kLeft.count(w)) return {'h', -1};
  if (kRight.count(w)) return {'h', +1};
  if (w == "centre" || w == "center" || w == "middle" || w == "central") return {'c', 0};
  return {};
}

// "centre-left", "bottom centre": the middle of one side (half the map's width or height, the
// centre half of the other).
Region EdgeCentre(Dir d) {
  if (d.axis == 'h') {
    return ExtentBox(d.sign < 0 ? "centre-left" : "centre-right", d.sign < 0 ? 0.0 : 0.5, 0.25,
                     d.sign < 0 ? 0.5 : 1.0, 0.75);
  }
  return ExtentBox(d.sign < 0 ? "bottom centre" : "top centre", 0.25, d.sign < 0 ? 0.0 : 0.5, 0.75,
                   d.sign < 0 ? 0.5 : 1.0);
}

std::string TheRegionName(const Region& r) {
  return absl::StrCat(r.shape == Region::Shape::kDisc ? "the area " : "the ", r.name);
}

// "the left half of the top half": the part of `whole` that `part` (a box of the extent's
// fractions) names, in `whole`'s frame. INVALID_ARGUMENT for a part of a disc, or a part that is
// not named by fractions.
absl::StatusOr<Region> PartOf(const Region& part, const Region& whole) {
  if (part.frame != Region::Frame::kExtent || part.shape != Region::Shape::kBox) {
    return absl::InvalidArgumentError(absl::StrCat(
        "\"", part.name, " of ", whole.name,
        "\": only a half, a corner or the centre can be a "
        "part of a region; give the region itself, e.g. \"the box from (0, 0) to (20, 10)\""));
  }
  if (whole.shape != Region::Shape::kBox) {
    return absl::InvalidArgumentError(
        absl::StrCat("\"", part.name, " of ", TheRegionName(whole),
                     "\": a part of a disc is not a region I "
                     "can name; give a box, e.g. \"the box from (0, 0) to (20, 10)\""));
  }
  Region g = whole;
  const double w = whole.x1 - whole.x0, h = whole.y1 - whole.y0;
  g.x0 = whole.x0 + part.x0 * w;
  g.x1 = whole.x0 + part.x1 * w;
  g.y0 = whole.y0 + part.y0 * h;
  g.y1 = whole.y0 + part.y1 * h;
  g.name = absl::StrCat(part.name, " of the ", whole.name);
  return g;
}

// `avoid` without `exceptions`, where each exception is a quadrant of an avoided half or corner
// of the extent: "avoid the left half except the top-left corner" keeps out of the bottom-left
// corner only. INVALID_ARGUMENT where that cannot be said in quadrants.
absl::StatusOr<std::vector<Region>> AvoidExcept(const std::vector<Region>& avoid,
                                                const std::vector<Region>& exceptions) {
  auto quadrant = [](const Region& r, int c, int row) {
    return r.frame == Region::Frame::kExtent && r.shape == Region::Shape::kBox && r.x0 <= 0.5 * c &&
           r.x1 >= 0.5 * (c + 1) && r.y0 <= 0.5 * row && r.y1 >= 0.5 * (row + 1);
  };
  auto on_grid = [](const Region& r) {
    auto g = [](double v) { return v == 0.0 || v == 0.5 || v == 1.0; };
    return r.frame == Region::Frame::kExtent && r.shape == Region::Shape::kBox && g(r.x0) &&
           g(r.x1) && g(r.y0) && g(r.y1);
  };
  std::vector<Region> out;
  for (const Region& a : avoid) {
    bool cut = false;
    for (const Region& e : exceptions) {
      if (!on_grid(e) || (e.x1 - e.x0) != 0.5 || (e.y1 - e.y0) != 0.5) {
        return absl::InvalidArgumentError(absl::StrCat(
            "an exception to an avoid must be a corner (\"except the top-left corner\"); ",
            TheRegionName(e), " is not one"));
      }
      const int c = e.x0 == 0.0 ? 0 : 1, row = e.y0 == 0.0 ? 0 : 1;
      cut |= quadrant(a, c, row);
    }
    if (!cut) {
      out.push_back(a);
      continue;
    }
    if (!on_grid(a)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "I cannot take a corner out of ", TheRegionName(a), "; name what to avoid instead"));
    }
    for (int row = 0; row < 2; ++row) {
      for (int c = 0; c < 2; ++c) {
        if (!quadrant(a, c, row)) continue;
        bool excepted = false;
        for (const Region& e : exceptions) {
          excepted |= (e.x0 == 0.0 ? 0 : 1) == c && (e.y0 == 0.0 ? 0 : 1) == row;
        }
        if (excepted) continue;
        out.push_back(ExtentBox(
            absl::StrCat(row == 0 ? "bottom" : "top", "-", c == 0 ? "left" : "right", " corner"),
            0.5 * c, 0.5 * row, 0.5 * (c + 1), 0.5 * (row + 1)));
      }
    }
  }
  for (const Region& e : exceptions) {
    const bool inside_one = std::any_of(avoid.begin(), avoid.end(), [&](const Region& a) {
      return a.frame == e.frame && a.x0 <= e.x0 && a.x1 >= e.x1 && a.y0 <= e.y0 && a.y1 >= e.y1;
    });
    if (!inside_one) {
      return absl::InvalidArgumentError(absl::StrCat(
          TheRegionName(e), " is excepted from an avoid it is not part of; say what to avoid"));
    }
  }
  return out;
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
                                          "quickly",
                                          "preferably",
                                          "ideally",
                                          "possibly",
                                          "perhaps",
                                          "maybe",
                                          "kindly",
                                          "just",
                                          "simply",
                                          "finished",
                                          "ok",
                                          "okay",
                                          "so",
                                          "think",
                                          "hey",
                                          "hi",
                                          "hello",
                                          "thanks",
                                          "thank",
                                          "pls",
                                          "plz",
                                          "u",
                                          "great",
                                          "job",
                                          "good",
                                          "probably",
                                          "i'd",
                                          "i'll",
                                          "we'll",
                                          "we'd",
                                          "well",
                                          "alright",
                                          "cool",
                                          "yeah",
                                          "yes",
                                          "continue",
                                          "proceed",
                                          "concentrate",
                                          "prefer",
                                          "preferred",
                                          "both"};
  return k.count(w) > 0;
}

// The token "a bit of" and its kin become ("a_bit_of", "some_time_in"): the region after it
// weighs less.
bool IsLessMarker(const std::string& w) {
  return w.rfind("a_bit", 0) == 0 || w.rfind("a_little", 0) == 0 || w.rfind("some_", 0) == 0 ||
         w == "less_of" || w == "briefly" || w == "slightly";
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
  int depth = 0;         // parentheses open
  size_t opened_at = 0;  // words before the last one opened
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
    } else if (absl::ascii_isalnum(static_cast<unsigned char>(c)) || c == '@' || c == '\'' ||
               c == '_') {
      cur += c;
    } else if (c == '.' && i + 1 < s.size() && absl::ascii_isdigit(s[i + 1]) && !cur.empty() &&
               absl::ascii_isdigit(cur.back())) {
      cur += c;  // a decimal point
    } else {
      // (Not one that closes a parenthesis around more than it: "within 15 m of (20, -10, 3)";
      // "(1) top half (2) bottom half" is.)
      const bool step_mark = c == ')' && !cur.empty() &&
                             cur.find_first_not_of("0123456789") == std::string::npos &&
                             (depth == 0 || out.size() == opened_at);
      if (c == ')' && depth > 0) --depth;
      flush();
      if (c == '(') {
        ++depth;
        opened_at = out.size();
      }
      if (step_mark) out.push_back(".");  // "1) the left half 2) the right half"
      if (c == ',') out.push_back(",");
      const bool number_before = !out.empty() && !out.back().empty() &&
                                 out.back().find_first_not_of("0123456789") == std::string::npos;
      if (c == '.' || c == ';' || c == '!' || c == '?' || (c == ':' && number_before)) {
        out.push_back(".");
      }
    }
  }
  flush();
  // Compass compounds read as their two halves ("southwest" = "south west", "bottomleft" =
  // "bottom left"); the abbreviations too where they name a part ("the SW corner", "NE").
  std::vector<std::string> split;
  for (size_t k = 0; k < out.size(); ++k) {
    std::string& w = out[k];
    bool done = false;
    for (const char* v : {"south", "north", "bottom", "top", "upper", "lower"}) {
      for (const char* h : {"west", "east", "left", "right"}) {
        if (w == absl::StrCat(v, h) || w == absl::StrCat(v, h, "ern")) {
          split.push_back(v);
          split.push_back(h);
          done = true;
        }
      }
    }
    // Run together with its noun too: "lefthalf", "bottomleftcorner", "northside".
    for (const char* v :
         {"left", "right", "top", "bottom", "upper", "lower", "north", "south", "east", "west"}) {
      const std::string vs = v;
      if (done || w.size() <= vs.size() || w.compare(0, vs.size(), vs) != 0) continue;
      std::vector<std::string> parts{vs};
      std::string tail = w.substr(vs.size());
      for (const char* h : {"left", "right", "west", "east"}) {
        const std::string hs = h;
        if (tail.size() > hs.size() && tail.compare(0, hs.size(), hs) == 0) {
          parts.push_back(hs);
          tail = tail.substr(hs.size());
          break;
        }
      }
      for (const char* noun : {"half", "side", "corner", "quadrant", "part"}) {
        if (tail == noun || tail == absl::StrCat(noun, "s")) {
          split.insert(split.end(), parts.begin(), parts.end());
          split.push_back(tail);
          done = true;
          break;
        }
      }
    }
    if (!done && w.size() == 2 && (w[0] == 's' || w[0] == 'n') && (w[1] == 'w' || w[1] == 'e')) {
      static const std::set<std::string> kBefore = {
          "the",   "explore", "visit", "cover", "go",    "to",   "in",     "at",   "head",
          "start", "then",    "and",   ",",     "first", "next", "search", "avoid"};
      static const std::set<std::string> kAfter = {"first", "then", "next", "last", ","};
      const bool names_a_part =
          out.size() == 1 || k + 1 == out.size() ||
          (k + 1 < out.size() && (IsFiller(out[k + 1]) || kAfter.count(out[k + 1]))) ||
          (k > 0 && kBefore.count(out[k - 1]));
      if (names_a_part) {
        split.push_back(w[0] == 's' ? "south" : "north");
        split.push_back(w[1] == 'w' ? "west" : "east");
        done = true;
      }
    }
    if (!done) split.push_back(std::move(w));
  }
  return split;
}

// `s` with each match of `re` made one word ("a bit of" → "a_bit_of", "east gate" → "east_gate"),
// except where `keep` says to leave the match as it is.
std::string OneWordEach(const std::string& s, const std::regex& re,
                        bool (*keep)(const std::smatch&) = nullptr) {
  std::string out;
  size_t last = 0;
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it) {
    if (keep && keep(*it)) continue;
    out.append(s, last, static_cast<size_t>(it->position()) - last);
    absl::StrAppend(
        &out, " ",
        absl::StrJoin(absl::StrSplit(it->str(), absl::ByAnyChar(" -"), absl::SkipEmpty()), "_"),
        " ");
    last = static_cast<size_t>(it->position() + it->length());
  }
  out.append(s, last, std::string::npos);
  return out;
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
      return absl::InvalidArgumentError(absl::StrCat(
          "the rest of the map beside ", TheRegionName(r), " is not a region I can name"));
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

const std::regex& NegatedAvoid() {
  static const std::regex re(
      "\\b(?:no\\s+need\\s+to|needn'?t|(?:don'?t|do\\s+not|doesn'?t|does\\s+not)\\s+(?:need|have)"
      "\\s+to|"
      "don'?t|do'nt|do\\s+not|never|not|stop|quit)\\s+(?:avoid|exclude|stay\\s+away|keep\\s+away|"
      "keep\\s+out|stay\\s+out|steer\\s+clear|stay\\s+clear|keep\\s+clear)\\w{0,12}|"
      "\\b(?:don'?t|do\\s+not|never)\\s+not\\b|\\bnot\\s+true\\s+that\\b");
  return re;
}

// Rewrites applied in order (ECMAScript syntax; $1 is the first group).
const std::vector<std::pair<std::regex, std::string>>& Rewrites() {
  static const std::vector<std::pair<std::regex, std::string>> k = [] {
    // A region said in words ("the left half", "the upper-left corner", "the centre"), for the
    // rules that compare two of them.
    const std::string rp =
        "(?:the\\s+)?(?:(?:top|bottom|upper|lower|left|right|north|south|east|west|northern|"
        "southern|eastern|western|centre|center|middle)(?:[\\s-]{1,8}|\\b)){1,2}(?:(?:half|halves|"
        "corner|side|part|quadrant|region|area|portion|section)s?\\b)?";
    const std::string in = "(?:(?:of|in|on|at)\\s+)?";
    const std::string rest =
        "(?:the\\s+rest(?:\\s+of\\s+the\\s+map)?|anything\\s+else|anywhere\\s+else|elsewhere|"
        "everything\\s+else|everywhere\\s+else|the\\s+others?)\\b";
    const std::string degree =
        "(?:(?:much|far|a\\s+lot|slightly|a\\s+bit|a\\s+little|somewhat|way)\\s+)?";
    std::vector<std::pair<std::string, std::string>> rules = {
        // A leading "no," answers something said before: not a negation.
        {"^\\s*no\\s*[,.!]{1,10}", " "},
        // Idioms with "no", "not", "step" that negate or order nothing.
        {"\\bno\\s+(?:rush|hurry)\\s+(?:on|with|for)\\s+(" + rp + ")", " $1 later "},
        // Idioms with no direction in them: "no doubt", "no one", "if in doubt", "around the
        // corner", "half an hour", "side by side", "first off", "at the end of the day".
        {"\\bno\\s+(?:doubt|question|kidding)\\b|\\bif\\s+in\\s+doubt\\b|"
         "\\baround\\s+the\\s+corner\\b|\\bhalf\\s+(?:an?\\s+(?:hour|minute|day|second|moment)|"
         "the\\s+"
         "(?:team|time|effort|battery|crew))\\b|\\bside\\s+by\\s+side\\b|\\bfirst\\s+off\\b|"
         "\\bat\\s+the\\s+end\\s+of"
         "\\s+the\\s+day\\b|\\bafter\\s+all\\s*,|\\bon\\s+top\\s+of\\s+(?:that|this|it|everything)"
         "\\b|\\b"
         "(?:the\\s+)?bottom\\s+line\\b|\\b(?:i|we)\\s+(?:don't|do\\s+not)\\s+mind\\b|\\bdon't\\s+"
         "worry\\b(?!\\s+about)|"
         "\\bfirst\\s+aid(?:\\s+kits?)?\\b|\\b(?:half|corner|side|quadrant)\\s+from\\s+(?:the\\s+)?"
         "(?:bottom|"
         "top)\\s+(?:up|down)\\b|"
         "\\bfrom\\s+"
         "(?:top|bottom|corner|side)\\s+to\\s+(?:bottom|top|corner|side)\\b|\\brock\\s+bottom\\b|"
         "\\btop\\s+"
         "brass\\b|\\bcent(?:re|er)\\s+of\\s+(?:attention|it\\s+all|things)\\b|\\b(?:get|got|"
         "getting)\\s+to"
         "\\s+the\\s+bottom\\s+of\\s+(?:it|this|that|things)\\b|\\bunless\\s+told\\s+otherwise\\b|"
         "\\boff\\s+the\\s+"
         "top\\s+of\\s+my\\s+head\\b|\\b(?:(?:don't|do\\s+not|never)\\s+)?cut(?:ting)?\\s+"
         "corners\\b|\\bon\\s+the\\s+(?:plus|bright|"
         "other|flip)\\s+"
         "side\\s*,|\\bhalf\\s+of\\s+(?:the\\s+)?(?:survivors|people|victims|team|crew|time|"
         "battery)\\b",
         " "},
        {"\\b(?:at\\s+)?the\\s+top\\s+of\\s+(?:the|my|our|your)\\s+list\\b", " first "},
        // "work your way from the top down": the top half, then the bottom half.
        {"\\bfrom\\s+(?:the\\s+)?top\\s+down(?:wards?)?\\b",
         " the top half , then the bottom half "},
        {"\\bfrom\\s+(?:the\\s+)?bottom\\s+up(?:wards?)?\\b",
         " the bottom half , then the top half "},
        {"\\b(?:there's|there\\s+is)?\\s*nothing\\s+(?:is\\s+)?left\\s+in\\b", " avoid "},
        {"\\b(?:is|are)\\s+off\\s+the\\s+table\\b", " avoid_previous "},
        // "the last survivor", "the last signal": no order.
        {"\\bthe\\s+last\\s+(?=(?:survivors?|person|people|victims?|signals?|sightings?|reports?|"
         "messages?|calls?|contacts?|robot|team|crew|time|known|seen)\\b)",
         " the "},
        {"\\blast\\s+of\\s+all\\b", " last "},
        {"\\bin\\s+the\\s+end\\s*,?\\s*(?=(?:the\\s+)?(?:top|bottom|upper|lower|left|right|north|"
         "south|"
         "east|west|centre|center|middle)\\b(?![^.;!?]{0,80}\\b(?:is|are|matters?)\\b))",
         " finally "},
        {"\\b(?:is|are)\\s+(?:further\\s+|way\\s+)?(?:down|low|at\\s+the\\s+bottom\\s+of|the\\s+"
         "bottom\\s+of|"
         "last\\s+on)\\s+(?:the|my|our|your)\\s+list\\b|\\bdown\\s+the\\s+line\\b",
         " later "},
        {"\\bhold\\s+(?:back|off)\\s+(?:on|with)\\s+(" + rp + ")", " $1 later "},
        {"\\bnot\\s+(" + rp + ")\\s*first\\b", " $1 later "},
        // Moves that name no side: "skip ahead to", "off to", "start right at", "go right to".
        {"\\bskip\\s+(?:ahead|straight|right)\\s+to\\b", " go to "},
        {"\\boff\\s+to\\b", " to "},
        {"\\b(start|go|head|move|drive|come|get|begin|stay)\\s+right\\s+(at|to|into|in|on|for|up|"
         "down|"
         "back|through|by)\\b",
         " $1 $2 "},
        {"\\btake\\s+(?:a|the)\\s+(?:first\\s+|second\\s+|next\\s+|third\\s+)?(?:left|right)\\b",
         " take_a_turn "},
        // Keep out, said other ways: "rule out", "keep off", "clear out of", "leave out", "in no
        // case", "you don't need to search".
        {"\\b(?:can't|cannot|can\\s+not|don't|do\\s+not|never|won't|shouldn't)\\s+(?:rule|leave)"
         "\\s+out\\b",
         " "},
        // "no one should enter the left half", "there's no way through the left half".
        {"\\b(?:no\\s+one|no-one|nobody)\\s+(?:(?:should|may|can|must|is\\s+(?:allowed|permitted)"
         "\\s+to|"
         "is\\s+to)\\s+)?(?:enter|enters|go|goes|get|gets|walk|walks)(?:\\s+(?:in(?:to)?|to|"
         "through))?\\b|"
         "\\b(?:there's\\s+|there\\s+is\\s+)?no\\s+way\\s+(?:through|into|in(?:\\s+to)?|across)\\b",
         " avoid "},
        {"\\brule\\s+out\\b|\\bkeep\\s+off\\b|\\bclear\\s+out\\s+of\\b|\\bleave\\s+out\\b|\\bin\\s+"
         "no\\s+"
         "case\\b|\\b(?:you|we)\\s+(?:don't|do\\s+not|won't|will\\s+not)\\s+(?:need|have)\\s+to\\s+"
         "(?:search|"
         "explore|visit|cover|check|go\\s+(?:in)?to)\\b(?![^,.;!?]{0,60}\\b(?:twice|again)\\b)",
         " avoid "},
        // (Not "cleared of rubble" or "cleared for entry", not before "explore it" or "go in", not
        // in a condition: "once the left half is cleared, …" is an order, below. A soft avoid: a
        // region named to explore as well is explored.)
        {"(^|[,.;!?]\\s*|\\b(?:and|so|but)\\s+)((?:(?!\\b(?:once|when|after|until|till|before|if)"
         "\\b)"
         "[^,.;!?]){1,80}?)\\s+(?:is|are|was|were|has\\s+been|have\\s+been)\\s+(?:all\\s+clear|"
         "cleared|"
         "empty|ruled\\s+out)\\b(?!\\s+(?:of|for)\\b)(?![^.;!?]{0,80}\\b(?:explore|search|enter|go|"
         "head|"
         "move|check|visit|cover)\\s+(?:it|there|them|inside|in|back)\\b)",
         "$1 $2 soft_avoid_previous "},
        {"\\bcan\\s+be\\s+(?:ignored|skipped|left\\s+out|ruled\\s+out)\\b", " avoid_previous "},
        // A hazard somewhere: kept out of, as "… has a fire" is, unless the words say what to do
        // there ("the fire is on the east side, so avoid it", "…, search it", "… is out now") or
        // name the region to explore (below: a soft avoid gives way).
        {"(?:\\bthe\\s+(?:fire|gas\\s+leak|leak|flood|flooding|smoke|hazard|danger|collapse|debris)"
         "\\s+(?:is|are)|\\b(?:there\\s+is|there's)\\s+(?:a\\s+|some\\s+)?(?:fire|gas\\s+leak|leak|"
         "flood|flooding|smoke|hazard|danger|collapse|debris))\\s+(?:in|at|on)\\s+(" +
             rp +
             ")(?![^.;!?]{0,200}\\b(?:(?:avoid|skip|explore|search|check|enter|visit|go\\s+in(?:to)"
             "?|"
             "go)\\s+(?:it|there|inside|them)|stay\\s+(?:away|out|clear)|keep\\s+(?:away|out|clear)"
             "|"
             "don't\\s+go|last|later|out\\s+now|too)\\b)",
         " $1 soft_avoid_previous , "},
        {"\\bno\\s+(?:rush|hurry|problem|problems|worries|matter\\s+what|exceptions?|pressure)\\b",
         " "},
        {"\\b(?:i\\s+am\\s+|i'm\\s+)?not\\s+sure\\b", " "},
        // "right" that is no side: "right away", "go right ahead", "that's right".
        {"\\bright\\s+(?:away|ahead|there|here|off)\\b", " "},
        {"\\bright\\s+(after|before|then)\\b", " $1 "},
        {"\\b(?:that's|thats|that\\s+is|yes|you're|you\\s+are|quite|exactly|all)\\s+right\\b", " "},
        // (A leading "right," before an instruction: "right, explore the left half"; "right, then
        // left" and "right, top, left" are regions.)
        {"(^|[.!;:]\\s*)right\\s*[,!](?=\\s*(?:now|so|let's|lets|please|ok|okay|explore|search|go|"
         "head|start|begin|cover|visit|check|look|do|i|we|you|first|next\\s+explore)\\b)",
         "$1 "},
        {"\\b(?:do|get|doing|getting)\\s+(?:it|this|that)\\s+right\\b", " "},
        {"\\blast\\s+(?:time|week|night|run|mission|attempt|round|try)\\b", " "},
        {"\\b(?:we|i|they)\\s+(?:have\\s+|'ve\\s+)?(?:explored|searched|covered|mapped|cleared|"
         "checked)\\b",
         " avoid "},
        {"\\b(?:was|were|has\\s+been|have\\s+been)\\s+(?:searched|explored|covered|mapped|checked)"
         "\\b(?!\\s+(?:for|by)\\b)(?![^.;!?]{0,80}\\bagain\\b)",
         " soft_avoid_previous "},
        // "last seen in …" orders nothing.
        {"\\blast\\s+(?=(?:seen|known|spotted|heard|reported|located|position|location|sighting|"
         "signal|contact)\\b)",
         " "},
        {"\\b(?:after|once|when)\\s+(?:you're|you\\s+are|you've|you\\s+have|it's|it\\s+is|we're|"
         "we\\s+"
         "are)?\\s*(?:done|finished)\\s+(?:with\\s+)?(?:that|this|it|there)\\b",
         " then "},
        // "the right half's top half": the top half of the right half.
        {"\\b((?:the\\s+)?(?:left|right|top|bottom|upper|lower|north|south|east|west)(?:[\\s-](?:"
         "left|"
         "right|east|west))?\\s+(?:half|corner|side|quadrant))'s\\s+((?:left|right|top|bottom|"
         "upper|"
         "lower|north|south|east|west)(?:[\\s-](?:left|right|east|west))?(?:\\s+(?:half|corner|"
         "side|"
         "part|quadrant))?)",
         " $2 of $1 "},
        {"\\b(?:is|are)\\s+(?:too|very|quite|so)\\s+far(?:\\s+away)?\\b", " avoid_previous "},
        {"\\bfar\\s+away\\s+from\\b", " avoid "},
        {"\\b(?:far|well)\\s+away\\b", " away "},
        {"\\b(?:avoid|skip)\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+"
         "then)"
         "\\b)[^,.;!?]){1,80}?)\\s*,?\\s*(?:but|and)\\s+(?:do|explore|visit|cover|search)\\s+(?:it|"
         "them|that|"
         "there)\\s+(?:last|later|at\\s+the\\s+end)\\b",
         " $1 later "},
        // "the left half, do it last": that region after the rest (it came first, without a word).
        {"\\s*,?\\s*(?:but\\s+|and\\s+|so\\s+)?\\b(?:do|explore|visit|cover|leave|save|keep|search|"
         "check)\\s+"
         "(?:it|"
         "that|this|them|those|these)\\s+(?:for\\s+|until\\s+|till\\s+)?(?:the\\s+(?:very\\s+)?)?(?"
         ":last|"
         "later|end)\\b",
         " later "},
        // Points said in words.
        {"\\bthe\\s+origin\\b", " (0, 0) "},
        {"\\b(?:the\\s+)?(?:point|position|location|coordinates?)\\s+(?=\\()", " "},
        {"\\bstep\\s+by\\s+step\\b|\\bone\\s+step\\s+at\\s+a\\s+time\\b|\\bstep\\s+back\\b|"
         "\\bwatch\\s+your\\s+step\\b|\\btake\\s+it\\b",
         " "},
        {"\\bkick\\s+off\\b", " start "},
        // Ordinals as words; "both left corners" is the left half.
        {"\\b1st\\b", " first "},
        {"\\b2nd\\b", " second "},
        {"\\b3rd\\b|\\bthirdly\\b", " next "},
        {"\\b(?:both|the\\s+two|2)\\s+(left|right|top|bottom|upper|lower)\\s+corners\\b",
         " $1 half "},
        {"\\b(left|right|top|bottom|upper|lower)\\s+(?:two|2)\\s+corners\\b", " $1 half "},
        {"\\b(left|right)[\\s-]?hand(?:ed)?\\b", " $1 "},
        // Avoid, said other ways.
        {"\\b(?:there\\s+is\\s+)?no\\s+need\\s+to\\s+(?:explore|go\\s+to|go\\s+into|visit|cover|"
         "search|check)"
         "\\b",
         " avoid "},
        {"\\bneither\\b", " avoid "},
        {"\\bswitch\\s+to\\b", " "},
        {"\\b(?:don't|dont|do\\s+not|never)\\s+(?:go\\s+(?:there|to\\s+it)|explore\\s+it|visit\\s+"
         "it|do\\s+it)\\s+"
         "(?:before|until)\\b",
         " after "},
        {"\\bno[\\s-]{0,3}go(?:\\s+(?:zone|area))?\\s*:", " avoid "},
        {"\\bapart\\s+from\\b|\\bexcept\\s+for\\b|,?\\s*but\\s+without\\b", " except "},
        {"\\b(?:has|have|gets?)\\s+(?:the\\s+)?(?:top\\s+|highest\\s+)?priority\\b", " priority "},
        {"\\bnor\\b", " and "},
        {"\\b(?:stop|quit|cease)\\s+(?:exploring|going\\s+(?:in)?to|visiting|covering)\\b",
         " avoid "},
        {"\\bbeware\\s+of\\b|\\bwatch\\s+out\\s+for\\b|\\bsteer\\s+clear\\s+of\\b|\\bstay\\s+"
         "clear\\s+of\\b",
         " avoid "},
        {"\\bde-?prioriti[sz]e\\b", " avoid "},
        // Two regions weighed against each other: "more of the left half than the right half",
        // "the left half more than the right half", "less time in the right half than in the left
        // half" (an order before: the left half, then the right half, "than" unused).
        {"\\b(?:spend\\s+)?more\\s+(?:time\\s+)?" + in + "(" + rp + ")\\s*than\\s+" + in + "(" +
             rp + ")",
         " a bit of $2 , mostly $1 "},
        {"(" + rp + ")\\s*,?\\s*" + degree + "more\\s+than\\s+" + in + "(" + rp + ")",
         " a bit of $2 , mostly $1 "},
        {"\\b(?:spend\\s+)?less\\s+(?:time\\s+)?" + in + "(" + rp + ")\\s*than\\s+" + in + "(" +
             rp + ")",
         " a bit of $1 , mostly $2 "},
        {"(" + rp + ")\\s*,?\\s*" + degree + "less\\s+than\\s+" + in + "(" + rp + ")",
         " a bit of $1 , mostly $2 "},
        // "more of the left half than anywhere else": the rest at 0.3.
        {"\\b(?:spend\\s+)?more\\s+(?:time\\s+)?" + in + "(" + rp + ")\\s*than\\s+" + in + rest,
         " mostly $1 , a bit of the rest "},
        {"(" + rp + ")\\s*,?\\s*" + degree + "more\\s+than\\s+" + in + rest,
         " mostly $1 , a bit of the rest "},
        // "low priority: the left half", "the left half - low priority".
        {"\\b(?:a\\s+)?low(?:er)?[\\s-]priority\\s*:\\s*(" + rp + ")", " $1 later "},
        {"(" + rp + ")\\s*[:-]?\\s*(?:a\\s+)?low(?:er)?[\\s-]priority\\b", " $1 later "},
        // "more of the left half" (beside "less of the right half"): weighed, like "mostly".
        {"\\b(?:spend\\s+)?more\\s+(?:time\\s+)?(?:of|in|on|at)\\s+(?=" + rp + ")", " mostly "},
        // "only slightly the right half": a bit of it.
        {"\\b(?:only\\s+)?slightly\\s+(?:(?:of|in|on|at)\\s+)?(?=the\\s+" + rp + ")", " slightly "},
        // Lower in priority: after the rest ("the bottom half is low priority"), or after the
        // region named ("… is less important than the right half"); kept out of it was before.
        {"\\b(?:is\\s+|are\\s+)?(?:less\\s+(?:important|urgent|pressing)|(?:of\\s+)?(?:a\\s+)?"
         "lower\\s+priority)\\s+than\\b",
         " after "},
        {"\\b(?:isn't|aren't|is\\s+not|are\\s+not)\\s+(?:as|so)\\s+(?:important|urgent|pressing|"
         "interesting)\\s+as\\b|\\b(?:is|are)\\s+secondary\\s+to\\b|\\bmatters?\\s+less\\s+than\\b",
         " after "},
        {"\\b(?:has|have)\\s+(?:a\\s+)?(?:low|lower|lowest)[\\s-]priority\\b|\\bmatters?\\s+"
         "less\\b|"
         "\\b(?:is|are)\\s+less\\s+interesting\\b",
         " later "},
        {"\\b(?:isn't|aren't|is\\s+not|are\\s+not)\\s+(?:(?:very|that|so|as|too|all\\s+that|"
         "terribly|particularly)\\s+(?:important|urgent|pressing)|(?:a\\s+)?(?:high|top|big)\\s+"
         "priority|urgent)\\b",
         " later "},
        {"\\b(?:is|are)\\s+(?:(?:a\\s+|of\\s+)?(?:low|lower|lowest|less)[\\s-]priority|less\\s+(?:"
         "important|urgent|pressing)|less\\s+of\\s+a\\s+priority|(?:the\\s+)?least\\s+important|"
         "(?:of\\s+)?secondary(?:\\s+importance)?)\\b",
         " later "},
        // "not so much the left half": less of it, not kept out of it.
        {"\\bnot\\s+(?:(?:so|too|that|very)\\s+much|a\\s+lot|lots)(?:\\s+time)?(?:\\s+(?:in|on|at|"
         "of|"
         "with))?\\s+(?=" +
             rp + ")",
         " less_of "},
        // Less of a region (weighed below the rest, not kept out of): "spend less time in the
        // bottom half", "not much time in the left half", "don't spend too long in the centre".
        {"\\b(?:(?:do\\s+not|don'?t)\\s+spend\\s+(?:too\\s+)?(?:much|long|a\\s+lot\\s+of)(?:\\s+"
         "time)?|"
         "(?:spend\\s+)?(?:less|not\\s+much|barely\\s+any|hardly\\s+any)(?:\\s+time)?)\\s+"
         "(?:in|on|at|of|with)\\s+(?=(?:the\\s+)?(?:left|right|top|bottom|upper|lower|north|south|"
         "east|west|centre|center|middle)\\b)",
         " less_of "},
        // "little time in …" (not "a little time in …", which is some).
        {"(^|[,.;:!?]\\s*)little(?:\\s+time)?\\s+(?:in|on|at|of|with)\\s+(?=(?:the\\s+)?"
         "(?:left|right|top|bottom|upper|lower|north|south|east|west|centre|center|middle)\\b)",
         "$1 less_of "},
        {"\\bspend\\s+little(?:\\s+time)?\\s+(?:in|on|at|of|with)\\s+(?=(?:the\\s+)?"
         "(?:left|right|top|bottom|upper|lower|north|south|east|west|centre|center|middle)\\b)",
         " less_of "},
        {"\\b(and|but)\\s+little(?:\\s+time)?\\s+(?:in|on|at|of|with)\\s+(?=(?:the\\s+)?"
         "(?:left|right|top|bottom|upper|lower|north|south|east|west|centre|center|middle)\\b)",
         " $1 less_of "},
        {"\\b(?:spend\\s+)?most\\s+(?:of\\s+(?:the|your|its)\\s+)?time\\s+(?:in|on|at)\\b",
         " mostly "},
        // "only a bit of the right half": a weight, not a confinement.
        {"\\bonly\\s+(?=(?:a\\s+(?:little\\s+)?bit|a\\s+little|some|briefly|slightly)\\b)", " "},
        // Weights among a stage's regions: "mostly the left half, a bit of the right half".
        {"\\bfor\\s+the\\s+most\\s+part\\b|\\bmost\\s+of\\s+the\\s+time\\b", " mostly "},
        {"\\bleave\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+then)\\b)[^,"
         ".;!?]){1,80}?)\\s+alone\\b",
         " avoid $1 "},
        // A region that needs no visit: "the top half is restricted", "… was already mapped".
        {"\\b(?:is|are|was|were|has\\s+been|have\\s+been)\\s+(?:restricted|unreachable|"
         "inaccessible|private(?:\\s+property)?|a\\s+dead\\s+end|flooded|on\\s+fire|"
         "not\\s+a\\s+priority|a\\s+waste\\s+of\\s+time)\\b",
         " avoid_previous "},
        {"\\b(?:is|are|was|were|has|have)\\s+(?:been\\s+)?already\\s+(?:been\\s+)?(?:explored|"
         "mapped|covered|seen|visited|done)\\b",
         " avoid_previous "},
        {"\\b(?:is|are|was|were|has\\s+been|have\\s+been)\\s+(?:explored|mapped|covered|seen|"
         "visited)\\s+already\\b",
         " avoid_previous "},
        {"\\b(?:i|we)\\s+(?:have\\s+|'ve\\s+)?already\\s+(?:explored|mapped|covered|visited|saw|"
         "seen|did|"
         "done)\\b",
         " avoid "},
        {"\\b(?:isn't|aren't|wasn't)\\s+(?:important|interesting|relevant|needed|necessary|a\\s+"
         "priority)\\b|\\b(?:doesn't|does\\s+not|don't|do\\s+not)\\s+matter\\b",
         " avoid_previous "},
        {"\\bhas\\s+(?:a\\s+|an\\s+)?(?:fire|gas\\s+leak|leak|flood|hazard)\\b",
         " avoid_previous "},
        // Stay inside, said other ways.
        {"\\bavoid\\s+(?:everything|all|anything|everywhere|the\\s+rest)\\s+(?:but|except|other\\s+"
         "than|apart\\s+from|outside(?:\\s+of)?)\\b",
         " confine "},
        {"\\bavoid\\s+(?:the\\s+area\\s+|the\\s+space\\s+|anything\\s+|everything\\s+)?outside(?:"
         "\\s+of)?\\b",
         " confine "},
        {"\\b(?:everything|anything|all|everywhere)\\s+(?:other\\s+than|outside(?:\\s+of)?)\\b",
         " except "},
        {"\\bexplore\\s+outside(?:\\s+of)?\\b", " explore except "},
        {"\\b(?:no|nothing|nowhere)\\s+(?:but|except|other\\s+than|else\\s+than)\\b", " confine "},
        {"\\b(?:explore\\s+)?no\\s+more\\s+than\\b", " confine "},
        {"\\b(?:and\\s+)?(?:no\\s+others?(?:\\s+(?:place|part|region|area|half)s?)?|nothing\\s+(?:"
         "else|more))\\b",
         " confine_previous "},
        {"\\bstay\\s+(?:there|in\\s+it|inside\\s+it|within\\s+it)\\b", " confine_previous "},
        {"\\b(?:limit|restrict|confine)\\w{0,4}\\s+(?:\\w{1,20}\\s+){0,2}?to\\b", " confine "},
        {"\\b(?:don't|dont|do\\s+not|never)\\s+go\\s+(?:any\\s+)?(?:further|farther|more)\\s+"
         "than\\b",
         " confine "},
        {"\\balone\\b", " confine_previous "},
        {"\\bpurely\\b", " confine "},
        {"\\bnot\\s+to\\s+(?:skip|ignore|miss|forget|neglect|overlook)\\w{0,12}(?:\\s+about)?\\b",
         " "},
        // Relative to a pronoun; "not … yet" and "avoid … until later": later.
        {"\\b(?:to|on)\\s+(?:its|the)\\s+(?:left|right)(?:\\s+side)?\\s+of\\s+(?:it|that|this)\\b|"
         "\\b(?:to|on)\\s+its\\s+(?:left|right)\\b|\\bnext\\s+to\\s+(?:it|that|this|them)\\b|\\b(?:"
         "beside|besides|adjacent\\s+to)\\s+(?:it|that|this|them)\\b",
         " relative_place "},
        {"\\bnot\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+then)\\b)[^,.;"
         "!?]){1,80}?)\\s+yet\\b",
         " $1 later "},
        {"\\b(?:avoid|skip|stay\\s+out\\s+of|keep\\s+out\\s+of|(?:don'?t|do\\s+not|never)\\s+(?:"
         "go\\s+"
         "(?:in)?to|enter|visit|explore))\\s+((?:(?!\\b(?:explore|cover|"
         "visit|go|head|start|begin|then|and\\s+then)\\b)[^,.;!?]){1,80}?)\\s+(?:until|till)\\s+(?"
         ":later|the\\s+end|last)\\b",
         " $1 later "},
        {"\\bfar\\s+(?=(?:left|right|top|bottom|north|south|east|west|upper|lower)\\b)", " "},
        // Done with a region: not to be explored again.
        {"\\b(?:(?:we're|we\\s+are|i'm|i\\s+am)\\s+)?(?:done|finished)\\s+with\\s+", " avoid "},
        {"\\b(?:that's\\s+|that\\s+is\\s+)?enough\\s+(?:of|with)\\b", " avoid "},
        {"\\bno\\s+more\\s+(?!than\\b)", " avoid "},
        {"\\b(?:finished|completed)\\s+(?=the\\b)", " avoid "},
        {"\\bwhat(?:'s|\\s+is)\\s+left\\b|\\bwhatever\\s+is\\s+left\\b|\\bwhat\\s+remains\\b",
         " the rest "},
        // More ways to keep out, to be done with, to retract, to order, and point forms.
        {"\\b(?:keep|stay)\\s+clear\\s+of\\b|\\b(?:bypass|circumvent)\\b|\\bgo\\s+around\\b",
         " avoid "},
        {"\\bgive\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+then|search|"
         "concentrate|focus)\\b)[^,.;!?]){1,80}?)\\s+a\\s+wide\\s+berth\\b",
         " avoid $1 "},
        {"\\b(?:skipping|omitting|omit|ignoring|minus|steering\\s+clear\\s+of)\\b", " avoid "},
        {"\\b(?:excluded|omitted|skipped)\\b", " avoid_previous "},
        {"\\b(?:collapsed|destroyed|burning|burned|burnt|caved\\s+in|blocked\\s+off)\\b",
         " avoid_previous "},
        {"\\b(?:searchers|rescuers|they|others|someone|team\\s+\\w{1,20}|the\\s+\\w{1,20}\\s+team)"
         "\\s+(?:have\\s+|has\\s+)?already\\s+(?:covered|searched|explored|mapped|visited|checked|"
         "cleared)\\b",
         " avoid "},
        {"\\b(?:is|are|was|were|has|have)\\s+(?:been\\s+)?already\\s+(?:been\\s+)?(?:searched|"
         "checked|cleared)\\b",
         " avoid_previous "},
        {"\\b(?:is|are)\\s+(?:fine|ok|okay|allowed|acceptable|safe)\\b", " except_previous "},
        {"\\bunder\\s+no\\s+circumstances?\\b", " never "},
        {"\\bunder\\s+any\\s+circumstances?\\b|\\bat\\s+any\\s+(?:time|cost)\\b|\\bat\\s+all\\b",
         " "},
        {"\\bnever\\s+mind\\b(?!\\s*[,.;:!])", " retract "},
        {"\\b(?:stay|remain|keep)\\s+(?:in|within|inside)\\s+((?:(?!\\b(?:explore|cover|visit|go|"
         "head|start|begin|then|and\\s+then|search|concentrate|focus)\\b)[^,.;!?]){1,80}?)\\s+"
         "until\\b[^,.;!?]{0,120}",
         " $1 "},
        {"\\b(?:should|must)\\s+not\\s+be\\s+(?:explored|visited|done|covered|searched)\\s+"
         "first\\b",
         " later "},
        {"\\b(?:is\\s+|are\\s+)?(?:more\\s+(?:urgent|important|pressing)|(?:of\\s+)?(?:a\\s+)?"
         "higher\\s+priority)\\s+than\\b|\\bhas\\s+(?:a\\s+)?higher\\s+priority\\s+than\\b",
         " before "},
        {",\\s*(?:starting|beginning)\\s+(?:with|in|at|from)\\b", " . first "},
        {"\\bpriority\\s+one\\b", " priority 1 "},
        {"\\bpriority\\s+two\\b", " priority 2 "},
        {"\\bpriority\\s+three\\b", " priority 3 "},
        {"\\bnext\\s+to\\b", " relative_place "},
        {"\\bthe\\s+map's\\s+", " the "},
        {"\\b([ns])\\.\\s?([ew])\\.?", " $1$2 "},
        {"\xf0\x9f\x9a\xab|\xe2\x9b\x94|\xe2\x9d\x8c", " avoid "},
        {"\\bwaste\\s+(?:no\\s+)?time\\s+(?:on\\s+)?re-?visit\\w{0,6}\\b", " no revisiting "},
        {"\\b(?:great|nice|good|helpful|ideal|lovely|appreciate\\s+it|appreciated|grateful)\\s+"
         "if\\b",
         " "},
        {"\\bif\\s+(?:you|we)\\s+(?:could|can|would|don't\\s+mind|do\\s+not\\s+mind|please)\\b|"
         "\\bif\\s+"
         "(?:possible|you\\s+please|it's\\s+ok(?:ay)?|it\\s+is\\s+ok(?:ay)?)\\b",
         " "},
        // Spelling.
        {"\\bdo'nt\\b|\\bdon t\\b", "don't"},
        // Points written other ways: [20, -10], (20; -10), x=20 y=-10.
        {"\\[\\s*([-+]?\\s?[\\d.]{1,40})\\s*[,;]\\s*([-+]?\\s?[\\d.]{1,40})\\s*\\]", "($1, $2)"},
        {"\\(\\s*([-+]?\\s?[\\d.]{1,40})\\s*;\\s*([-+]?\\s?[\\d.]{1,40})\\s*\\)", "($1, $2)"},
        {"\\(?\\s*\\bx\\s*=\\s*([-+]?\\s?[\\d.]{1,40})\\s*[,;]?\\s*(?:and\\s+)?y\\s*=\\s*([-+]?\\s?"
         "[\\d.]{1,40})\\s*\\)?",
         " ($1, $2) "},
        // Not a negation.
        {"\\bnot\\s+(?:only|just)\\b", " "},
        {"\\bbut\\s+also\\b", " , also "},
        // Negated skip-verbs ask for the place: "don't skip the centre".
        {"\\b(?:don'?t|do\\s+not|never|not)\\s+(?:skip|ignore|miss|forget|neglect|overlook)\\w{0,"
         "12}"
         "(?:\\s+about)?\\b",
         " "},
        // Everywhere but there: avoid it.
        {"\\b(?:anywhere|everywhere|anything|everything|all)\\s+(?:but|except|apart\\s+from)\\b",
         " except "},
        // Stay inside: "stay in", "don't leave", "only".
        {"\\b(?:stay|remain|keep|stick)\\s+(?:only\\s+)?(?:in|within|inside|to)\\b", " confine "},
        {"\\b(?:don'?t|do\\s+not|never)\\s+(?:leave|exit|go\\s+outside(?:\\s+of)?|go\\s+out\\s+of)"
         "\\b",
         " confine "},
        {"\\bconfined?\\s+to\\b", " confine "},
        {"\\bleave\\s+(?:it|them|there|that)\\b", " "},
        {"\\bonly\\s+(?=(?:after|once|when|then|later|at\\s+the\\s+(?:very\\s+)?end|at\\s+last|"
         "eventually|"
         "afterwards)\\b)",
         " "},
        {"\\b(?:only|solely|exclusively)\\b", " confine "},
        // A region that is no place to go: "the left half is off-limits".
        {"\\b(?:is|are|seems?|looks?)\\s+(?:a\\s+|an\\s+)?(?:off[\\s-]{0,3}limits|forbidden|"
         "dangerous|"
         "unsafe|"
         "hazardous|blocked|closed|out\\s+of\\s+bounds|no[\\s-]{0,3}go(?:\\s+(?:area|zone))?|"
         "not\\s+"
         "safe|"
         "not\\s+(?:interesting|important|relevant|needed|necessary|worth\\s+\\w+)|boring|"
         "irrelevant|"
         "unimportant|uninteresting)\\b",
         " avoid_previous "},
        {"\\bforget\\s+(?:about\\s+)?", " avoid "},
        {"\\bwithout\\s+(?:entering|visiting|going\\s+(?:in)?to|touching|crossing)\\b", " avoid "},
        // Not yet: "don't explore the left half first", "avoid the left half at first",
        // "first avoid the left half, then explore it" — there later, the rest first.
        {"\\bfirst\\s+(?:avoid|skip)\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|"
         "then|and\\s+then)\\b)[^,.;!?]){1,80}?)\\s*,?\\s+(?:and\\s+)?(?:then|later|"
         "afterwards)\\s+"
         "(?:explore|cover|visit|do)\\s+(?:it|them|there|that)\\b",
         " $1 later "},
        {"\\b(?:don'?t|do\\s+not|never)\\s+(?:explore|cover|visit|go\\s+to|do|start\\s+with|"
         "begin\\s+with)\\s+"
         "((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+then)\\b)[^,.;!?])"
         "{1,80}?)\\s+(?:first|initially|at\\s+first|yet|for\\s+now)\\b",
         " $1 later "},
        {"\\b(?:don'?t|do\\s+not|never)\\s+(?:start|begin)\\s+(?:with|in|at|by)\\s+([^,.;!?]{1,80}"
         ")",
         " $1 later "},
        {"\\b(?:avoid|skip)\\s+(?:going\\s+(?:in)?to\\s+|entering\\s+|visiting\\s+)?((?:(?!\\b(?:"
         "explore|cover|visit|go|head|start|begin|then|and|search|check|look|scan|sweep)\\b)[^,.;!?"
         "]){1,80}?)\\s+"
         "(?:at\\s+first|initially|first|for\\s+now|for\\s+the\\s+moment)\\b",
         " $1 later "},
        // Order phrases.
        {"\\bto\\s+finish\\b", " finally "},
        {"\\b(?:is|are|would\\s+be|will\\s+be|should\\s+be|be)\\s+the\\s+last\\s+(?:thing|one|part|"
         "place|"
         "region|area|resort|stop|priority)\\b(?:\\s+(?:to|i'd|i\\s+would|we'd|we\\s+would)\\s+\\w{"
         "1,20})?",
         " last "},
        {"\\bafter\\s+(?:everything|all|anything)\\s+else\\b", " last "},
        {"\\bcan\\s+wait(?:\\s+(?:until|till)\\s+(?:later|the\\s+end|last))?\\b", " later "},
        {"\\b(?:postpone|defer|delay)\\s+([^,.;!?]{1,80})", " $1 later "},
        {"\\beventually\\b", " later "},
        {",?\\s*but\\s+(?:only\\s+)?(?:at\\s+the\\s+(?:very\\s+)?end|last|later|afterwards|not\\s+"
         "first|not\\s+yet|not\\s+now)\\b",
         " later "},
        {",?\\s*not\\s+(?:first|yet|now)\\b", " later "},
        {"\\bnot\\s+(?:be\\s+\\w{1,20}\\s+)?before\\b", " after "},
        {"\\b(?:and\\s+)?(?:once|when|after)\\s+(?:it\\s+is\\s+|it's\\s+|that\\s+is\\s+|that's\\s+|"
         "you\\s+are\\s+|you're\\s+|this\\s+is\\s+)?(?:done|finished|complete|completed|covered|"
         "explored)\\b",
         " then "},
        {"\\b(?:don't|dont|do\\s+not|never)\\s+(?:start|begin|explore|visit|enter|go\\s+to)\\s+((?:"
         "(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+then)\\b)[^,.;!?]){1,80}?)"
         "\\s+(?:before|until|till)\\b",
         " $1 after "},
        // "the right half once the left half is done": the left half first.
        {"\\b(?:once|when)\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+"
         "then|search|concentrate|focus)\\b)[^,.;!?]){1,80}?)\\s+(?:is|are|has\\s+been|have\\s+"
         "been)\\s+(?:done|finished|complete|completed|covered|explored)\\b",
         " after $1 "},
        // "until the left half is done": the condition names the region; the status is not one.
        {"\\b(until|till|before|after|once|when)\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|"
         "begin|then|and\\s+then)\\b)[^,.;!?]){1,80}?)\\s+(?:is|are|has\\s+been|have\\s+been)\\s+("
         "?:done|finished|complete|completed|covered|explored|cleared|searched|checked)\\b",
         " $1 $2 "},
        {"\\b(?:is|are)\\s+(?:done|finished|complete|completed)\\b", " avoid_previous "},
        {"\\b(?:avoid|skip)\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+"
         "then)\\b)[^,.;!?]){1,80}?)\\s+until\\b",
         " $1 after "},
        {"\\b(?:don't|dont|do\\s+not)\\s+(?:explore|visit|go\\s+(?:in)?to|enter)\\s+((?:(?!\\b(?:"
         "explore|"
         "cover|visit|go|head|start|begin|then|and\\s+then)\\b)[^,.;!?]){1,80}?)\\s+until\\b",
         " $1 after "},
        {"\\b(?:must\\s+|should\\s+|can\\s+|will\\s+)?wait\\s+(?:until|till|for)\\b", " after "},
        {"\\b(?:is\\s+)?more\\s+important\\s+than\\b", " before "},
        {"\\bprefer\\w{0,4}\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+"
         "then)\\b)[^,.;!?]){1,80}?)\\s+(?:over|to|rather\\s+than)\\b",
         " $1 before "},
        {"\\brather\\s+than\\b|\\binstead\\s+of\\b|\\bin\\s+place\\s+of\\b", " except "},
        {"\\bin\\s+(?:that|this|the\\s+given|the\\s+same|the\\s+listed)\\s+order\\b", " in_order "},
        {"\\bin\\s+(?:the\\s+)?(?:reverse|reversed|opposite)(?:\\s+order)?\\b", " reverse_order "},
        {"\\breplace\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+then)\\b)["
         "^,.;!?]){1,80}?)\\s+(?:with|by)\\b",
         " "},
        {"\\bswitch\\s+from\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+"
         "then)\\b)[^,.;!?]){1,80}?)\\s+to\\b",
         " "},
        {"\\b(?:(?:pass\\w{0,4}|driv\\w{0,4}|travel\\w{0,4}|mov\\w{0,4}|head\\w{0,4}|cross\\w{0,4})"
         "\\s+(?:through|via|across)|via|across)\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|"
         "begin|then|and\\s+then)\\b)[^,.;!?]){1,80}?)\\s+(?:to\\s+get\\s+to|to\\s+reach|to|"
         "and\\s+then|and|then|on\\s+the\\s+way\\s+to)\\b",
         " and "},
        {"\\bcross\\w{0,4}\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then|and\\s+"
         "then)\\b)[^,.;!?]){1,80}?)\\s+(?:and|to|then)\\b",
         " and "},
        {"\\b(?:leave|save|keep)\\s+((?:(?!\\b(?:explore|cover|visit|go|head|start|begin|then)\\b)"
         "[^,.;!?]){1,80}?)\\s+(?:for|till|until|to)\\s+(?:the\\s+)?(?:very\\s+)?(?:last|later|"
         "end)\\b",
         " $1 last "},
        {"\\b(?:for|at|until|till)\\s+the\\s+(?:very\\s+)?end\\b", " last "},
        {"\\b(?:finish|end)(?:ing)?\\s+(?:in|with|at|by|on)\\b", " finally "},
        // Soft words: an avoided region is a cost, not a wall, already.
        {"\\bunless\\s+(?:it\\s+is\\s+|it's\\s+)?(?:necessary|needed|required|unavoidable)\\b",
         " "},
        {"\\b(?:if|where|when|whenever)\\s+(?:at\\s+all\\s+)?(?:possible|needed|necessary)\\b",
         " "},
        {"\\bif\\s+you\\s+can\\b", " "},
        // "right", "left", "top", "bottom" that name no place.
        {",\\s*right\\s*\\?", " . "},
        {"\\bright\\s+(now|away|then|here|there|after|before|afterwards)\\b", " $1 "},
        {"\\bstraight\\s+away\\b", " now "},
        {"\\btop\\s+priority\\b", " priority "},
        {"\\bbottom\\s+line\\b", " bottom_line "},
        {"\\bleft[\\s-]{0,3}overs?\\b", " left_over "},
        {"\\bturn(?:ing|s)?\\s+(left|right|around)\\b", " turn_$1 "},
        {"\\b(the|a)\\s+right\\s+(way|thing|choice|order|direction|place|time)\\b", " right_$2 "},
        {"\\b(i|we|you|he|she|they|it|robot)\\s+left\\b", " $1_left "},
        {"\\b(?:from\\s+)?(left|right|top|bottom)\\s+to\\s+(left|right|top|bottom)\\b",
         " from_$1_to_$2 "},
    };
    std::vector<std::pair<std::regex, std::string>> out;
    for (auto& [re, with] : rules) out.emplace_back(std::regex(re), with);
    return out;
  }();
  return k;
}

// What the compiler answers when the words cannot be acted on: the text, quoted short, and why.
absl::Status Refused(const std::string& text, absl::string_view why) {
  return absl::InvalidArgumentError(absl::StrCat("preference ", QuotedPreference(text), ": ", why));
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

  // 0. Phrases whose words mean something else together. Idioms that name no place keep their
  // words joined ("bottom_line": reported unused as "bottom line"); negated avoid-verbs, "only"
  // and "stay in", avoid-predicates after a region, deferrals and order phrases become the words
  // the loop below reads.
  std::replace(s.begin(), s.end(), '_', ' ');           // "bottom_left"; "_" joins idioms below
  s = absl::StrReplaceAll(s, {{"\xe2\x88\x92", "-"}});  // U+2212 minus sign
  // One space for every run of white space (the patterns below then never scan a long run from
  // each of its positions).
  {
    std::string one;
    for (char c : s) {
      const bool space = c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
      if (space && !one.empty() && one.back() == ' ') continue;
      one += space ? ' ' : c;
    }
    s = std::move(one);
  }
  {
    // A correction replaces what came before it: "the left half first. actually, the right half",
    // "the left half, or rather the right half" (no choice between them).
    static const std::regex kCorrection(
        "(?:[.!;]\\s*(?:ok(?:ay)?\\s*,?\\s*)?now\\b|\\bnew\\s+plan\\b|\\b(?:cancel|disregard|belay)"
        "\\s+that\\b|(?:^|[.!;,]\\s*)(?:wait|sorry)(?=\\s*[,.;:!]))|"
        "[,;]\\s*no\\s*[,;!]|\\b(?:actually|or\\s+rather|i\\s+mean|scratch\\s+that|correction|"
        "never\\s+mind(?=\\s*[,.;:"
        "!])|no\\s+"
        "wait|on\\s+"
        "second\\s+thoughts?|change\\s+of\\s+plans?|now\\s+switch\\s+to|forget\\s+(?:about\\s+)?(?:"
        "it|that)(?=\\s*[,.;:!])|(?:forget|ignore)\\s+(?:"
        "the\\s+|my\\s+|that\\s+|what\\s+i\\s+"
        "said\\s*)?(?:previous|last|earlier|above|first|old)?\\s*(?:instructions?|ones?|"
        "preferences?|"
        "requests?|plan)?(?=\\s*(?:[,.;:!]|and\\b|then\\b|$)))\\b");
    size_t cut = std::string::npos;
    for (auto it = std::sregex_iterator(s.begin(), s.end(), kCorrection);
         it != std::sregex_iterator(); ++it) {
      cut = static_cast<size_t>(it->position() + it->length());
    }
    if (cut != std::string::npos) s = s.substr(cut);
  }
  static const std::regex kNoPreference(
      "^\\s*(?:no\\s+preference|none|nothing|anything\\s+goes|whatever|(?:just\\s+)?explore(?:\\s+"
      "the\\s+"
      "(?:whole\\s+)?map)?|(?:(?:just\\s+)?(?:explore|cover|map|search)\\s+)?(?:the\\s+)?(?:whole|"
      "entire)\\s+"
      "(?:map|building|area|place|floor|site|thing)|(?:explore\\s+)?(?:anywhere|everywhere|"
      "everything)(?:\\s+you\\s+(?:like|"
      "want))?)"
      "\\s*[.!]?\\s*$");
  if (std::regex_match(s, kNoPreference)) {
    return Refused(
        text,
        absl::StrCat(
            "that asks for no preference; send none (an empty text where the call allows it) and "
            "the robot explores everywhere, or say what to explore first, e.g. \"the bottom-left "
            "corner first\""));
  }
  static const std::regex kFloor(
      "\\b(?:(?:top|upper|bottom|lower|ground|first|second|third|fourth|next|other|main)\\s+"
      "(?:floor|storey|story)|basement|upstairs|downstairs|attic|rooftop)\\b");
  // A storey ("the top floor", "upstairs") is no part of the map the robot makes of the floor it
  // is on: one word, listed unused ("the top floor" was the top half).
  s = OneWordEach(s, kFloor);
  static const std::regex kOtherUnit(
      "\\b(?:within|radius(?:\\s+of)?)\\s+[-+]?[\\d.]{1,40}\\s*(ft|feet|foot|km|kilometres?|"
      "kilometers?|cm|mm|"
      "yards?|yd|miles?|mi|inch(?:es)?)\\b");
  if (std::smatch m; std::regex_search(s, m, kOtherUnit)) {
    return Refused(text, absl::StrCat("distances are in metres, not \"", m[1].str(),
                                      "\"; e.g. \"within 15 m of (20, -10)\""));
  }
  static const std::regex kPercent(
      "\\b\\d{1,3}(?:\\.\\d{1,6})?\\s*(?:%|percent\\b|per\\s+cent\\b)");
  if (std::smatch m; std::regex_search(s, m, kPercent)) {
    return Refused(
        text,
        absl::StrCat("a percentage (\"", m.str(),
                     "\") is neither a region I can name nor a share I can read; name the "
                     "region (\"the top half\", \"the box from (0, 0) to (20, 10)\") or weigh "
                     "regions in words: \"mostly the left half, a bit of the right half\""));
  }
  // "twice as much time in the left half as in the right half": a ratio the rule weights (1 and
  // 0.3) cannot hold; read as an order it was "the left half, then the right half".
  // ("the left half as much as possible" is a half, not a ratio.) Bounded repeats: std::regex
  // recurses once per repetition (LongRunsCompileOnASmallStack).
  static const std::regex kRatio(
      "\\b(?:(?:twice|thrice|(?:two|three|four|five|ten|\\d{1,3})\\s{1,8}times|half)\\s{1,8}as"
      "\\s{1,8}(?:much|long|many|often|little)|(?:two|three|four|five|ten|\\d{1,3})\\s{1,8}times"
      "\\s{1,8}(?:more|less|longer))\\b");
  // (std::regex is slow: skip it where it cannot match)
  const bool has_as = s.find(" as ") != std::string::npos || s.find(" times ") != std::string::npos;
  for (auto it = has_as ? std::sregex_iterator(s.begin(), s.end(), kRatio) : std::sregex_iterator();
       it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    if (m.str().rfind("half", 0) == 0) {
      size_t end = static_cast<size_t>(m.position());
      while (end > 0 && s[end - 1] == ' ') --end;
      size_t begin = end;
      while (begin > 0 && absl::ascii_isalpha(static_cast<unsigned char>(s[begin - 1]))) --begin;
      if (DirectionOf(s.substr(begin, end - begin)).axis != 0) continue;
    }
    return Refused(text, absl::StrCat("a ratio (\"", m.str(),
                                      "\") is a share I cannot weigh exactly; weigh regions in "
                                      "words: \"mostly the left half, a bit of the right half\""));
  }
  static const std::regex kNotANumber("\\(\\s*[^(),]{0,40}\\b(?:nan|inf|infinity)\\b");
  if (std::regex_search(s, kNotANumber)) {
    return Refused(
        text, absl::StrCat(
                  "a coordinate is not a number; give metres, e.g. \"within 15 m of (20, -10)\""));
  }
  if (std::regex_search(s, NegatedAvoid())) {
    return Refused(
        text,
        absl::StrCat(
            "a negated avoid (\"don't avoid\", \"no need to avoid\") asks for nothing I can act "
            "on; say what to explore first, e.g. \"explore the left half first\" (with no "
            "preference the robot explores everywhere)"));
  }
  for (const auto& [re, with] : Rewrites()) s = std::regex_replace(s, re, with);
  {
    // "between x=0 and x=10", "east of x=10", "where y > 5": a strip or a half-plane, which no
    // region is (points "x=3, y=4" were read above).
    static const std::regex kLine("\\b[xy]\\s{0,8}(?:[<>]=?|=|≥|≤)\\s{0,8}[-+]?\\d[\\d.]{0,20}");
    if (std::smatch m; std::regex_search(s, m, kLine)) {
      return Refused(text, absl::StrCat("\"", m.str(),
                                        "\" bounds one coordinate only, a strip or a half of the "
                                        "plane, which is not a region I can name; give a box in "
                                        "metres, e.g. \"the box from (0, -50) to (10, 50)\""));
    }
  }
  if (s.find("within ") != std::string::npos || s.find("radius") != std::string::npos) {
    // Radii said in words: "within fifteen metres of (20, -10)".
    static const std::vector<std::pair<std::regex, std::string>> kRadii = [] {
      std::vector<std::pair<std::regex, std::string>> out;
      const std::pair<const char*, const char*> words[] = {
          {"one", "1"},      {"two", "2"},         {"three", "3"},    {"four", "4"},
          {"five", "5"},     {"six", "6"},         {"seven", "7"},    {"eight", "8"},
          {"nine", "9"},     {"ten", "10"},        {"eleven", "11"},  {"twelve", "12"},
          {"fifteen", "15"}, {"twenty", "20"},     {"thirty", "30"},  {"forty", "40"},
          {"fifty", "50"},   {"a hundred", "100"}, {"hundred", "100"}};
      for (const auto& [word, digits] : words) {
        out.emplace_back(std::regex(absl::StrCat("\\b(within|radius(?:\\s+of)?)\\s+", word,
                                                 "\\s*(?=(?:m|metres?|meters?)\\b)")),
                         absl::StrCat("$1 ", digits, " "));
      }
      return out;
    }();
    for (const auto& [re, with] : kRadii) s = std::regex_replace(s, re, with);
  }
  {
    // Words that name a side inside something else: "the east exit", "North Street" (one token,
    // reported unused), and "left" as the past of "leave" ("the survivors left the building").
    static const std::regex kLandmark(
        "\\b((?:top|bottom|upper|lower|north|south)[\\s-])?(?:(?:north|south|east|west|left|right|"
        "top|"
        "bottom|front|back|main|rear)(?:[\\s-](?:east|west))?)\\s(?:gates?|entrances?|exits?|doors?"
        "|"
        "stairs|stairwells?|staircases?|elevators?|lifts?|street|road|avenue|station|lobby|windows?"
        "|"
        "parking|garage|tower|car\\s+park)\\b");
    // "left" after someone who can leave, before what was left or when: "the survivors left the
    // building", "the team left an hour ago", "the intruder left, so …".
    static const std::regex kLeftVerb(
        "\\b(i|we|you|they|he|she|someone|somebody|everyone|everybody|people|survivors?|team|crew|"
        "guards?|intruders?|robots?|victims?|residents|workers|staff|firefighters|responders|"
        "medics|"
        "who|already|just|had|has|have|recently|finally|family|families|children|dog|men|women)"
        "\\s+left(?=\\s*(?:[,.;!?]|$)|\\s+(?:the|a|an|us|them|it|through|via|behind|early|already|"
        "yesterday|earlier|before|after|when|from|with|for|by|this|that|here|there|our|their|his|"
        "her|"
        "its|my|your|some|everything|nothing|so|and|but|ago|hours?|minutes?)\\b)");
    // (Only where the rest of the text names a region: "check near the left exit" is the left
    // half, as it was; "enter from the east gate and search the left half" the left half only.)
    static const std::regex kRegionWord(
        "\\b(?:left|right|top|bottom|upper|lower|north|south|east|west|northern|southern|eastern|"
        "western|centre|center|middle|half|corner|quadrant)\\b|\\(|@r");
    const std::string without = std::regex_replace(s, kLandmark, " ");
    const bool named_elsewhere = std::regex_search(without, kRegionWord);
    if (named_elsewhere) {
      // (A corner's is the corner: "the top-left door" is the top-left corner, "door" unused.)
      s = OneWordEach(s, kLandmark, [](const std::smatch& m) { return m[1].matched; });
    }
    std::string out;
    size_t last = 0;
    for (auto it = std::sregex_iterator(s.begin(), s.end(), kLeftVerb);
         it != std::sregex_iterator(); ++it) {
      const size_t at = static_cast<size_t>(it->position(0) + (*it)[1].length());
      out.append(s, last, at - last);
      out += " departed ";
      last = static_cast<size_t>(it->position() + it->length());
    }
    out.append(s, last, std::string::npos);
    s = std::move(out);
  }
  {
    // "a bit of the right half", "some time in the top half": one token, the words kept
    // ("some_of"), that weights the region after it.
    static const std::regex kLess(
        "\\b(?:a\\s+(?:little\\s+)?bit(?:\\s+of)?|(?:a\\s+little|some)(?:\\s+(?:time|while))?\\s+"
        "(?:of|in|on|at))\\s+(?=(?:the\\s+)?(?:left|right|top|bottom|upper|lower|north|south|east|"
        "west|centre|center|middle|rest|remainder|remaining|everything\\s+else)\\b)");
    s = OneWordEach(s, kLess);
  }

  // 1. Regions given with coordinates become placeholder tokens "@r<k>".
  std::vector<Region> world;
  auto replace_all = [&](const std::regex& re, auto make, const char* before = "") {
    std::string out;
    auto begin = std::sregex_iterator(s.begin(), s.end(), re);
    size_t last = 0;
    for (auto it = begin; it != std::sregex_iterator(); ++it) {
      out.append(s, last, it->position() - last);
      world.push_back(make(*it));
      absl::StrAppend(&out, " ", before, " @r", world.size() - 1, " ");
      last = it->position() + it->length();
    }
    out.append(s, last, std::string::npos);
    s = out;
  };
  const std::string n = kNumber;
  // A disc from a match: the radius before the point (groups 1; 2, 3) or after it (1, 2; 3).
  auto radius_first = [](const std::smatch& m) {
    return WorldDisc(Num(m[2].str()), Num(m[3].str()), Num(m[1].str()));
  };
  auto radius_last = [](const std::smatch& m) {
    return WorldDisc(Num(m[1].str()), Num(m[2].str()), Num(m[3].str()));
  };
  const std::string point = "\\(\\s*" + n + "\\s*,\\s*" + n + "\\s*\\)";
  const std::string unit = "(?:m|metres|meters|metre|meter)\\b";
  // "in a 10 m radius around (5, 3)".
  replace_all(std::regex("(?:in\\s+)?(?:a\\s+)?" + n + "\\s*(?:" + unit +
                         ")?\\s*radius\\s+(?:around|of|from|about)\\s+" +
                         "(?:the\\s+)?(?:point\\s+)?" + point),
              radius_first);
  // "a radius of 5 m around (2, 3)", "within a radius of 5 m of (2, 3)".
  replace_all(std::regex("(?:within\\s+)?(?:a\\s+)?radius\\s+(?:of\\s+)?" + n + "\\s*(?:" + unit +
                         ")?\\s*(?:of|from|around|about)\\s+(?:the\\s+)?(?:point\\s+)?" + point),
              radius_first);
  // "around (20, -10) with radius 5", "near (2, 3), radius 4 m".
  replace_all(std::regex("(?:near|around|close\\s+to|about|at)\\s+" + point +
                         "\\s*,?\\s*(?:with\\s+|in\\s+)?(?:a\\s+)?radius\\s*(?:of\\s+)?" + n +
                         "\\s*(?:" + unit + ")?"),
              radius_last);
  // "stay at least 5 m away from (10, 10)": a disc to keep out of.
  replace_all(std::regex("(?:at\\s+least\\s+)?" + n + "\\s*" + unit +
                         "\\s+away\\s+from\\s+(?:the\\s+)?(?:point\\s+)?" + point),
              radius_first, "away");
  replace_all(std::regex("(?:keep|stay)\\s+(?:at\\s+least\\s+)?" + n + "\\s*" + unit +
                         "\\s+(?:away\\s+)?from\\s+(?:the\\s+)?(?:point\\s+)?" + point),
              radius_first, "away");
  // "x from 0 to 20, y from 0 to 10": a box.
  replace_all(std::regex("\\bx\\s+(?:from\\s+)?" + n + "\\s+(?:to|-)\\s+" + n +
                         "\\s*,?\\s*(?:and\\s+)?y\\s+(?:from\\s+)?" + n + "\\s+(?:to|-)\\s+" + n),
              [](const std::smatch& m) {
                return WorldBox(Num(m[1].str()), Num(m[3].str()), Num(m[2].str()), Num(m[4].str()));
              });
  // "15 m around (20, -10)".
  replace_all(std::regex("(?:within\\s+)?" + n + "\\s*" + unit +
                         "\\s+(?:around|of|from|about)\\s+(?:the\\s+)?(?:point\\s+)?" + point),
              radius_first);
  replace_all(std::regex("within\\s+" + n + "\\s*(?:m|metres|meters|metre|meter)?\\s+" +
                         "(?:of|from|around)\\s+(?:the\\s+)?(?:point\\s+)?\\(?\\s*" + n +
                         "\\s*,\\s*" + n + "\\s*\\)?"),
              radius_first);
  // "near (10, 5) within 8 metres": the radius after the point.
  replace_all(
      std::regex("(?:near|around|close\\s+to)\\s+\\(\\s*" + n + "\\s*,\\s*" + n +
                 "\\s*\\)\\s*,?\\s*within\\s+" + n + "\\s*(?:m|metres|meters|metre|meter)?\\b"),
      radius_last);
  replace_all(
      std::regex("(?:near|around|close\\s+to)\\s+\\(\\s*" + n + "\\s*,\\s*" + n + "\\s*\\)"),
      [](const std::smatch& m) {
        return WorldDisc(Num(m[1].str()), Num(m[2].str()), 10.0);  // "near": 10 m
      });
  replace_all(std::regex("(?:from|between|(?:box|rectangle|square)\\s+(?:with\\s+corners\\s+|"
                         "from\\s+|between\\s+)?)\\s*\\(\\s*" +
                         n + "\\s*,\\s*" + n + "\\s*\\)\\s*(?:to|and|-|\xe2\x80\x93)\\s*\\(\\s*" +
                         n + "\\s*,\\s*" + n + "\\s*\\)"),
              [](const std::smatch& m) {
                return WorldBox(Num(m[1].str()), Num(m[2].str()), Num(m[3].str()), Num(m[4].str()));
              });

  // A point with no extent around it.
  static const std::regex kBarePoint(
      "\\(\\s*[-+]?\\s?[\\d.]{1,40}(?:e[-+]?\\d{1,4})?\\s*,\\s*[-+]?\\s?[\\d.]{1,40}"
      "(?:e[-+]?\\d{1,4})?\\s*\\)");
  if (std::smatch m; std::regex_search(s, m, kBarePoint)) {
    return Refused(
        text,
        absl::StrCat(Utf8Prefix(m.str(), 60),
                     " is a point, not a region; say how far around it, e.g. \"within 10 m of ",
                     Utf8Prefix(m.str(), 60), "\""));
  }

  // 2. Behaviours.
  static const std::regex kRevisit(
      "(?:(?:don'?t|do\\s+not|never(?:\\s+ever)?|avoid|no\\s+need\\s+to|no|without|not|minimi[sz]e|"
      "stop|quit|try\\s+not\\s+to)"
      "\\s+"
      "(?:re-?visit\\w{0,12}|going\\s+back|go\\s+back|backtrack\\w{0,12}|return\\w{0,12}|"
      "retrac\\w{0,12}(?:\\s+(?:your|its|my|our|the)\\s+(?:steps|path|route))?|"
      "repeat\\w{0,12}(?:\\s+(?:visits?|passes|trips))?|"
      "(?:go\\w{0,6}\\s+)?(?:over|through|to)\\s+the\\s+same\\s+(?:place|area|ground|spot|route|"
      "path|room)s?"
      "(?:\\s+(?:twice|again))?|visit\\w{0,4}\\s+(?:any|a|the\\s+same)\\s+(?:place|area|spot|room|"
      "part)s?"
      "\\s+(?:twice|again)"
      "|go\\s+(?:back\\s+)?(?:to\\s+)?where\\s+(?:you've|you\\s+have|it\\s+has|it's|we've|we\\s+"
      "have)\\s+"
      "(?:already\\s+)?been|(?:go\\s+to\\s+)?(?:areas?|places?|parts?)\\s+(?:you've|you\\s+have|we'"
      "ve|"
      "it\\s+has|it's)\\s+already\\s+(?:explored|seen|visited|been\\s+to)|waste\\s+time\\s+(?:on|"
      "in)\\s+"
      "(?:the\\s+)?(?:explored|visited|known|seen)\\s+(?:areas?|places?|parts?))"
      "(?:\\s+to\\s+(?:visited|explored|old)\\s+\\w+)?)|(?:no\\s+re-?visits?)");
  static const std::regex kRevisitARegion(
      "\\b(?:don'?t|do\\s+not|never|avoid|no)\\s+re-?visit\\w{0,4}\\s+(?:the\\s+)?(?:left|right|"
      "top|bottom|"
      "upper|lower|north|south|east|west|centre|center|middle|@r)");
  if (std::regex_search(s, kRevisitARegion)) {
    return Refused(
        text,
        absl::StrCat(
            "\"don't revisit\" is about every explored place, not one region; to keep out of the "
            "region say e.g. \"avoid the left half\", and \"don't revisit\" on its own"));
  }
  if (std::regex_search(s, kRevisit)) {
    p.avoid_revisit = true;
    s = std::regex_replace(s, kRevisit, " . ");
  }
  static const std::regex kUnknown(
      "\\b(?:unexplored|unknown|unseen|uncharted|unvisited|new)\\s+"
      "(?:regions?|areas?|parts?|space|places?|territory|ground|spaces)\\b|"
      "\\b(?:unexplored|unknown|unseen|uncharted|frontiers?)\\b|"
      "\\bwhere\\s+(?:you|it|we|the\\s+robot)\\s+(?:haven'?t|hasn'?t|have\\s+not|has\\s+not|never|"
      "did\\s+not|didn'?t)\\s+(?:been|gone|explored|visited|looked)\\b|"
      "\\b(?:areas?|places?|parts?|regions?)\\s+(?:that\\s+)?(?:we|you|it|the\\s+robot)\\s+(?:"
      "haven'?t|"
      "hasn'?t|have\\s+not|has\\s+not)\\s+(?:yet\\s+)?(?:seen|explored|visited|been\\s+to)(?:\\s+"
      "yet)?\\b");
  // "don't prioritize unknown space", "ignore unexplored regions": not a behaviour to act on.
  static const std::regex kNegatedClause(
      "\\b(?:don'?t|do\\s+not|not|never|no|ignore|avoid|skip|stop|without|less)\\b"
      "(?:\\s+(?!and\\b|but\\b|then\\b)[\\w']{1,40}){0,3}\\s*$");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), kUnknown); it != std::sregex_iterator();
       ++it) {
    const std::string before = s.substr(0, static_cast<size_t>(it->position()));
    if (std::regex_search(before, kNegatedClause)) {
      return Refused(
          text,
          absl::StrCat(
              "\"", Utf8Prefix(it->str(), 60),
              "\" comes with a negation; not favouring unexplored space needs no preference (the "
              "robot explores everywhere), and avoiding it is not something I can do; say what to "
              "explore first or what to keep out of, e.g. \"avoid the east side\""));
    }
  }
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
  std::string refusal;  // set: the words cannot be acted on as read (the reason)
  // Per clause, for "avoid it", "stay there", "the top part of it": the regions it named to
  // explore (and the clause before's), an avoid word still without its region, "except" inside
  // an avoid ("avoid the left half except the top-left corner").
  std::vector<Region> clause_positive, prev_clause_positive;
  bool avoid_pending = false, pronoun_seen = false, negation_only = false;
  bool avoid_verb = false;  // the pending avoid is a verb ("avoid", "skip"), not a bare "not"
  size_t avoid_at_clause = 0;
  bool last_clause_avoided = false, excepting = false;
  size_t unused_at_trigger = 0;
  bool avoided_since_trigger = false;  // a region named after the avoid word (even a repeat)
  bool positive_verb = false, prev_positive_verb = false;  // "explore …" in the clause
  std::vector<Region> exceptions;
  std::optional<size_t> rest_stage;    // "the rest first": the stage that is what is left
  std::optional<Region> narrow_from;   // "the right half, especially the top": narrowed next
  std::optional<Region> less_part_of;  // "the left half, a bit of the top": the top of it
  // "avoid the left half, especially the bottom": the next region is a part of what is avoided
  // already (it added the whole bottom half to the avoided regions).
  bool absorb_next = false;
  bool absorb_if_part = false;  // only if it is a part of it ("mostly": it may start a clause)
  std::string absorb_word;
  // Weights: "mostly the left half, a bit of the right half". A marker weights the regions after
  // it in its clause; the marker words, for the unused list where they changed nothing.
  std::optional<double> clause_weight;
  std::string clause_weight_words;
  bool clause_weight_used = false;
  std::vector<std::pair<std::string, std::string>> weighted;  // region name, marker words
  std::optional<size_t> less_rest_stage;  // "…, a bit of the rest": that stage's rest, weighed
  std::set<std::string> briefly_after;    // "the left half only briefly": less of it, as less_of
  std::string which_one;                  // a "corner", "half" or "side" no direction word named
  bool retract_next = false;              // "never mind the centre": the next region is taken back
  std::vector<std::string> later_names;   // "X later" with nothing before: X's regions
  // Regions said to come last ("…, but the bottom-right corner last", "finally the …").
  std::vector<std::string> marked_last;
  bool stage_is_last = false;
  auto add = [&](Region g) {
    if (excepting) {
      exceptions.push_back(std::move(g));
      return;
    }
    if (avoiding) avoided_since_trigger = true;
    if (!avoiding && stage_is_last) marked_last.push_back(g.name);
    const std::vector<Region>& in_stage = stages.back().regions;
    const bool again = std::any_of(in_stage.begin(), in_stage.end(),
                                   [&](const Region& r) { return r.name == g.name; });
    // (Named again with a weight, "the left half, a bit of the left": the words change nothing,
    // and are reported so.)
    if (!avoiding && clause_weight && !again) {
      g.weight = *clause_weight;
      weighted.emplace_back(g.name, clause_weight_words);
      clause_weight_used = true;
    }
    if (!avoiding && std::none_of(clause_positive.begin(), clause_positive.end(),
                                  [&](const Region& r) { return r.name == g.name; })) {
      clause_positive.push_back(g);
    }
    std::vector<Region>& into = avoiding ? p.avoid : stages.back().regions;
    if (std::none_of(into.begin(), into.end(), [&](const Region& r) { return r.name == g.name; })) {
      into.push_back(std::move(g));
    }
  };
  // A stage inserted at `k`: the stages noted by index from there on moved one up ("mostly the
  // left half, a bit of the rest, especially the top" weighed the rest into the top's stage).
  auto shift_stage_indices = [&](size_t k) {
    if (less_rest_stage && *less_rest_stage >= k) ++*less_rest_stage;
    if (rest_stage && *rest_stage >= k) ++*rest_stage;
  };
  auto note_unused = [&](const std::string& w, size_t at) {
    const std::string shown = absl::StrReplaceAll(w, {{"_", " "}});
    if (std::find(unused.begin(), unused.end(), shown) == unused.end()) unused.push_back(shown);
    if (!refusal.empty()) return;
    if (std::string hint = GuardHint(w); !hint.empty()) {
      refusal = hint;
      return;
    }
    // A misspelt region word beside another one ("botom left corner"): said, not guessed.
    const bool beside_region =
        (at > 0 && (DirectionOf(t[at - 1]).axis != 0 || IsFiller(t[at - 1]))) ||
        (at + 1 < t.size() && (DirectionOf(t[at + 1]).axis != 0 || IsFiller(t[at + 1])));
    if (std::string near = NearRegionWord(w);
        !near.empty() && (beside_region || (at > 0 && t[at - 1] == "the"))) {
      refusal = absl::StrCat("\"", w, "\" is not a word I know; did you mean \"", near, "\"?");
    } else if (std::string verb = NearOrderWord(w); !verb.empty()) {
      refusal = absl::StrCat("\"", w, "\" is not a word I know; did you mean \"", verb, "\"?");
    }
  };
  // "the left half last" (nothing before it): the rest of the map first — set below.
  std::string rest_first_word;
  std::vector<Region> soft_avoided;  // kept out of by a hazard or a done region: gives way
  bool leading_later = false;        // "lastly …" led the text: its clause's regions wait
  // "the right half after the left half": the regions from after_split on come first; "after the
  // left half, the right half": the clause after "after" is the first stage (after_leads);
  // "before the left half, the right half": that clause's regions come second (before_leads).
  std::optional<size_t> after_split;
  bool after_leads = false;
  bool before_leads = false;
  std::vector<Region> before_later;
  // Per clause: "first" after other regions (the clause's regions go first), "only"/"stay in"
  // (they are all there is), "X is off-limits" (avoid them), a "not" after a region.
  bool clause_front = false, clause_confine = false;
  std::string post_negation;
  size_t post_negation_avoid = 0;
  std::vector<Region> confined;
  // "the left half of the top half": the index of the first region in its list, and the list.
  std::optional<size_t> part_of;
  bool part_of_avoiding = false;
  int last_step = 0;  // "1. …  2. …", "step 1: … step 2: …"
  // Takes the region called `name` out of every stage; whether it was in one.
  auto drop_from_stages = [&](const std::string& name) {
    bool dropped = false;
    for (PreferenceStage& st : stages) {
      const size_t before = st.regions.size();
      st.regions.erase(std::remove_if(st.regions.begin(), st.regions.end(),
                                      [&](const Region& q) { return q.name == name; }),
                       st.regions.end());
      dropped |= st.regions.size() != before;
    }
    return dropped;
  };
  // Moves `rs` (named to explore) into the avoid list.
  auto avoid_these = [&](const std::vector<Region>& rs) {
    for (const Region& r : rs) {
      drop_from_stages(r.name);
      if (std::none_of(p.avoid.begin(), p.avoid.end(),
                       [&](const Region& a) { return a.name == r.name; })) {
        p.avoid.push_back(r);
      }
    }
  };
  // "the left half, avoid it", "…, don't go there": an avoid word with no region after it is
  // about what this clause named before it, else what the clause before named.
  auto resolve_pending_avoid = [&] {
    if (avoid_pending && !avoided_since_trigger &&
        (avoid_verb || pronoun_seen ||
         (clause_positive.empty() && post_negation.empty() &&
          unused.size() == unused_at_trigger))) {
      const std::vector<Region>& target =
          !clause_positive.empty() ? clause_positive : prev_clause_positive;
      if (&target == &prev_clause_positive && !target.empty() && prev_positive_verb &&
          refusal.empty()) {
        // "explore the bottom-left corner, then avoid it": both at once cannot be.
        refusal = absl::StrCat("\"it\" is ", TheRegionName(target.back()),
                               ", which is also to be explored; say what to keep out of by name, "
                               "or \"don't revisit\" to not go back");
      } else if (!target.empty()) {
        const std::vector<Region> moving = target;
        avoid_these(moving);
        post_negation.clear();
        if (&target == &clause_positive) clause_positive.clear();
      } else if (pronoun_seen && refusal.empty() && !last_clause_avoided) {
        refusal = "\"it\" or \"there\" refers to no region named before it; name the region";
      }
    }
    avoid_pending = false;
  };
  auto end_clause = [&] {
    resolve_pending_avoid();
    if (leading_later && !stages.back().regions.empty()) {
      // "not yet the left half, start with the right half": what the first clause named waits.
      for (const Region& r : stages.back().regions) later_names.push_back(r.name);
      leading_later = false;
    }
    if (clause_weight && !clause_weight_used) {
      const std::string shown = absl::StrReplaceAll(clause_weight_words, {{"_", " "}});
      if (std::find(unused.begin(), unused.end(), shown) == unused.end()) unused.push_back(shown);
    }
    clause_weight.reset();
    clause_weight_used = false;
    std::vector<Region>& cur = stages.back().regions;
    const bool added = cur.size() > clause_start;
    if (!post_negation.empty() && p.avoid.size() == post_negation_avoid && refusal.empty()) {
      refusal = absl::StrCat("\"", post_negation,
                             "\" comes after the region it would negate, and I cannot tell what it "
                             "turns around; to keep out of a region say e.g. \"avoid the bottom "
                             "half\"");
    }
    post_negation.clear();
    if (clause_confine && !clause_positive.empty()) {
      confined.insert(confined.end(), clause_positive.begin(), clause_positive.end());
    }
    clause_confine = false;
    if (before_leads && added) {
      before_later.insert(before_later.end(), cur.begin() + static_cast<long>(clause_start),
                          cur.end());
      cur.resize(clause_start);
    }
    before_leads = false;
    if (clause_front && added && (stages.size() > 1 || clause_start > 0)) {
      PreferenceStage front;
      front.regions.assign(cur.begin() + static_cast<long>(clause_start), cur.end());
      cur.resize(clause_start);
      stages.insert(stages.begin(), std::move(front));
      shift_stage_indices(0);
      rest_first_word.clear();
    }
    clause_front = false;
    part_of.reset();
    if (!clause_positive.empty()) {
      prev_clause_positive = clause_positive;
      prev_positive_verb = positive_verb;
    }
    clause_positive.clear();
    positive_verb = false;
    if (p.avoid.size() > avoid_at_clause || !prev_clause_positive.empty()) {
      last_clause_avoided = p.avoid.size() > avoid_at_clause;
    }
    avoid_at_clause = p.avoid.size();
    avoid_pending = pronoun_seen = avoid_verb = excepting = false;
  };
  auto close_after = [&] {
    std::vector<Region>& cur = stages.back().regions;
    if (after_split && stages.size() == 1 && *after_split < cur.size()) {
      PreferenceStage earlier, later;
      earlier.regions.assign(cur.begin() + static_cast<long>(*after_split), cur.end());
      later.regions.assign(cur.begin(), cur.begin() + static_cast<long>(*after_split));
      stages = {std::move(earlier), std::move(later)};
      clause_start = stages.back().regions.size();
    } else if (after_split) {
      note_unused("after", 0);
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
    const std::string prev = i > 0 ? t[i - 1] : "";
    const bool clause_ends = next.empty() || next == "," || next == "and" || IsClauseBreak(next);
    const bool leads_clause = i == 0 || prev == "," || prev == "and" || IsClauseBreak(prev);
    // Numbered steps: "1. the left half 2. the right half", "step 1: …".
    const bool step_word =
        (w == "step" || w == "stage" || w == "phase" || w == "priority") && IsNumberWord(next);
    const bool step_number = IsNumberWord(w) && next == "." &&
                             w.find_first_not_of("0123456789") == std::string::npos &&
                             (leads_clause || std::atoi(w.c_str()) == last_step + 1);
    if (step_word || step_number) {
      const int n = std::atoi((step_word ? next : w).c_str());
      if (n != last_step + 1 && refusal.empty()) {
        refusal = last_step == 0
                      ? absl::StrCat("the first step is numbered ", n,
                                     "; number the steps 1, 2, 3, … in the order they are to be "
                                     "done")
                      : absl::StrCat("step ", n, " comes after step ", last_step,
                                     "; number the steps 1, 2, 3, … in the order they are to be "
                                     "done");
      }
      last_step = n;
      end_clause();
      close_after();
      if (!stages.back().regions.empty()) stages.emplace_back();
      avoiding = false;
      clause_start = 0;
      ++i;  // the number, or the "." after it
      continue;
    }
    if ((IsTrailingStageMark(w) || w == "after") && clause_ends && !leads_clause) {
      if (avoiding && p.avoid.size() > avoid_at_clause) {
        // "avoid the top-left corner, the left half last": an avoid said in a clause before does
        // not reach a region this clause orders (it kept the robot out of the left half).
        size_t begins = i;
        while (begins > 0 && t[begins - 1] != "," && !IsClauseBreak(t[begins - 1])) {
          --begins;
        }
        if (begins > 0 && last_trigger < begins) {
          for (size_t k = avoid_at_clause; k < p.avoid.size(); ++k) {
            stages.back().regions.push_back(p.avoid[k]);
            clause_positive.push_back(p.avoid[k]);
          }
          p.avoid.resize(avoid_at_clause);
          avoiding = false;
          avoid_pending = false;
        }
      }
      // "the left half first, the right half next": this clause's regions form the next stage.
      std::vector<Region>& cur = stages.back().regions;
      if (clause_start > 0 && clause_start < cur.size()) {
        PreferenceStage later;
        later.regions.assign(cur.begin() + static_cast<long>(clause_start), cur.end());
        for (const Region& r : later.regions) marked_last.push_back(r.name);
        cur.resize(clause_start);
        stages.push_back(std::move(later));
      } else if (clause_start == 0 && stages.size() == 1 && !cur.empty() && !avoiding) {
        for (const Region& r : cur) later_names.push_back(r.name);
        // Nothing before: the rest of the map first ("the top-right corner next", said mid-mission,
        // is where to go now).
        if (w != "next") rest_first_word = w;
      } else if (avoiding && std::find(unused.begin(), unused.end(), w) == unused.end()) {
        unused.push_back(w);  // "avoid the top-left corner and the left half last": avoided
      }
      end_clause();
      clause_start = stages.back().regions.size();
      continue;
    }
    if (w == "after" && next != "that" && next != "this" && !avoiding) {
      if (stages.back().regions.size() > clause_start) {
        after_split = stages.back().regions.size();
      } else if (stages.size() == 1 && stages.back().regions.empty()) {
        after_leads = true;
      } else if (leads_clause && stages.size() == 1 && clause_start > 0) {
        after_split = clause_start;  // "explore the left half, but after the right half"
      } else {
        note_unused("after", i);
      }
      continue;
    }
    if (w == "before" && stages.size() == 1 && stages.back().regions.empty() && !avoiding) {
      before_leads = true;  // "before the left half, the right half"
      continue;
    }
    if (IsStageBreak(w) || (w == "after" && (next == "that" || next == "this")) ||
        (w == "followed" && next == "by") || (w == "and" && next == "then")) {
      const bool nothing_yet =
          stages.size() == 1 && stages.back().regions.empty() && p.avoid.empty() && !rest_stage;
      if (nothing_yet && (w == "finally" || w == "lastly" || w == "last" || w == "later")) {
        rest_first_word = w;  // "lastly the top half": what it names comes after the rest
        leading_later = true;
      }
      end_clause();
      close_after();
      stage_is_last = w == "finally" || w == "lastly" || w == "last" || w == "later";
      if (w == "after" || w == "followed") ++i;
      if (!stages.back().regions.empty() || (rest_stage && *rest_stage == stages.size() - 1)) {
        stages.emplace_back();
      }
      avoiding = false;
      clause_start = 0;
      continue;
    }
    if (w == "first" || w == "firstly" || w == "initially") {
      if (stages.size() > 1 || clause_start > 0 || !rest_first_word.empty()) {
        clause_front = true;  // "…, but first the right half": this clause goes first
      } else {
        clause_start = stages.back().regions.size();  // what came before is the first stage
      }
      continue;
    }
    if (IsClauseBreak(w) || w == ",") {
      const bool contrast = negation_only;  // "not the left half, the right half"
      const bool keep_front = clause_front && clause_positive.empty();  // "first, the bottom half"
      end_clause();
      clause_front = keep_front;
      close_after();
      if (w != "," || contrast) avoiding = false;
      negation_only = false;
      clause_start = stages.back().regions.size();
      continue;
    }
    if (w == "confine") {
      // "mostly stay in the left half": the left half weighed first, the rest not kept out of.
      if (prev == "mostly" || prev == "mainly" || prev == "primarily" || prev == "largely" ||
          prev == "chiefly" || prev == "predominantly") {
        continue;
      }
      clause_confine = true;
      avoiding = false;
      continue;
    }
    if (w == "retract") {
      retract_next = true;  // "never mind the centre": take it back
      continue;
    }
    if (w == "except_previous") {
      // "avoid the bottom half, but the bottom-left corner is fine"
      for (const Region& r : clause_positive) {
        drop_from_stages(r.name);
        exceptions.push_back(r);
      }
      clause_positive.clear();
      continue;
    }
    if (w == "confine_previous") {
      // "go to the left half and stay there", "the left half and nothing else"
      const std::vector<Region>& target =
          !clause_positive.empty() ? clause_positive : prev_clause_positive;
      confined.insert(confined.end(), target.begin(), target.end());
      continue;
    }
    if (w == "in_order" || w == "reverse_order") {
      // "top left and bottom right, in that order": one stage each; "in reverse": backwards.
      std::vector<PreferenceStage> named;
      for (PreferenceStage& st : stages) {
        if (!st.regions.empty()) named.push_back(std::move(st));
      }
      if (named.size() == 1) {
        std::vector<PreferenceStage> each;
        for (Region& r : named[0].regions) each.push_back(PreferenceStage{{std::move(r)}});
        named = std::move(each);
      }
      if (w == "reverse_order") std::reverse(named.begin(), named.end());
      stages = std::move(named);
      stages.emplace_back();
      clause_start = 0;
      continue;
    }
    if (w == "rest" || w == "elsewhere" || w == "remainder" ||
        (w == "remaining" && (IsFiller(next) || next == "map" || next == "space")) ||
        (w == "everything" && next == "else")) {
      if (avoiding) {
        // "explore the left half and avoid the rest": stay in what was named.
        for (const PreferenceStage& st : stages) {
          confined.insert(confined.end(), st.regions.begin(), st.regions.end());
        }
        if (!avoided_since_trigger) avoid_pending = false;
      } else if (stages.back().regions.empty()) {
        rest_stage = stages.size() - 1;  // "the rest first, then the left half"
      } else if (clause_weight && *clause_weight < 1.0) {
        // "mostly the left half, a bit of the rest": the rest of this stage's map, weighed less.
        less_rest_stage = stages.size() - 1;
        clause_weight_used = true;
      }
      if (w == "everything") ++i;
      continue;
    }
    if (w == "soft_avoid_previous" && positive_verb) continue;  // "search X even though it was …"
    if (w == "avoid_previous" || w == "soft_avoid_previous") {
      // "the left half is off-limits": what this clause named is to be kept out of. (Soft: "the
      // fire is in the left half", "the left half is all clear" — unless it is named to explore
      // too, "…, explore the left half".)
      std::vector<Region>& cur = stages.back().regions;
      for (size_t k = clause_start; k < cur.size(); ++k) {
        if (w == "soft_avoid_previous") soft_avoided.push_back(cur[k]);
        if (std::none_of(p.avoid.begin(), p.avoid.end(),
                         [&](const Region& r) { return r.name == cur[k].name; })) {
          p.avoid.push_back(cur[k]);
        }
      }
      cur.resize(clause_start);
      continue;
    }
    if ((w == "except" && avoiding) ||
        (w == "not" && prev == "but" && last_clause_avoided && !avoiding)) {
      excepting = true;  // "avoid the left half except the top-left corner", "…, but not …"
      continue;
    }
    if (w == "away" && !leads_clause) {
      // "stay away from", "keep away": an avoid; "the left half away from the fire", "the
      // robot is far away": not one (it kept out of the left half).
      static const std::set<std::string> kAwayVerbs = {
          "stay",   "keep",    "go",      "get",    "move",   "steer",     "run",
          "turn",   "staying", "keeping", "stays",  "keeps",  "moving",    "going",
          "remain", "well",    "clear",   "always", "please", "search",    "explore",
          "look",   "head",    "drive",   "travel", "work",   "searching", "exploring"};
      // ("keep the robot away from", "keep it well away from": the verb a few words before.)
      bool verb_before = false;
      for (size_t k = 1; k <= 3 && k <= i; ++k) {
        if (kAwayVerbs.count(t[i - k]) && t[i - k] != "well" && t[i - k] != "clear" &&
            t[i - k] != "always" && t[i - k] != "please") {
          verb_before = true;
        }
        if (t[i - k] == "," || IsClauseBreak(t[i - k])) break;
      }
      if (!verb_before) {
        note_unused(w, i);
        if (next == "from") {
          note_unused(next, i + 1);
          ++i;
        }
        continue;
      }
    }
    if (w == "avoid" || w == "avoiding" || w == "avoids" || w == "avoided" || w == "skip" ||
        w == "ignore" || w == "except" || w == "excluding" || w == "exclude" || w == "away" ||
        w == "not" || w == "never" || w == "don't" || w == "dont" ||
        (w == "stay" && next == "out") || (w == "keep" && next == "out") ||
        (w == "steer" && next == "clear")) {
      avoid_pending = true;
      avoided_since_trigger = false;
      unused_at_trigger = unused.size();
      avoid_verb = !(w == "not" || w == "never" || w == "don't" || w == "dont");
      negation_only = w == "not";
      // "stay away from", "keep out of", "do not go to", "don't enter", "never visit", "not the"
      if ((w == "not" || w == "never" || w == "don't" || w == "dont") &&
          stages.back().regions.size() > clause_start && !avoiding) {
        post_negation = w;  // "the bottom half is not …": a region must follow for an avoid
        post_negation_avoid = p.avoid.size();
      }
      avoiding = true;
      last_trigger = i;
      if (w == "stay" || w == "keep" || w == "steer") ++i;
      continue;
    }
    static const std::set<std::string> kPositive = {
        "explore",    "exploring",   "cover",         "covering", "focus",       "prioritize",
        "prioritise", "investigate", "investigating", "head",     "go",          "going",
        "visit",      "visiting",    "start",         "begin",    "do",          "move",
        "moving",     "proceed",     "continue",      "try",      "search",      "searching",
        "look",       "check",       "scan",          "sweep",    "concentrate", "concentrating"};
    if (avoiding && w == "now" && prev == "," && i > last_trigger + 2) {
      avoiding = false;  // "done with the left half, now the right half"
      resolve_pending_avoid();
      continue;
    }
    if (avoiding && kPositive.count(w) && i > last_trigger + 2) {
      avoiding = false;         // "avoid the east side, explore the west": a new, positive clause
      resolve_pending_avoid();  // "…, keep out of it and explore the left half"
    }
    if (!avoiding && kPositive.count(w) && w != "do") {
      positive_verb = true;
      if (clause_confine && !clause_positive.empty()) {
        // "stay in the bottom-left corner and explore …": the stay ends with what it named.
        confined.insert(confined.end(), clause_positive.begin(), clause_positive.end());
        clause_confine = false;
      }
    }
    const bool less_marker = IsLessMarker(w);
    const bool most_marker = w == "mostly" || w == "mainly" || w == "primarily" || w == "chiefly" ||
                             w == "largely" || w == "predominantly";
    const bool emphasis =
        w == "especially" || w == "particularly" || (w == "in" && next == "particular");
    const std::string after_next = i + 2 < t.size() ? t[i + 2] : "";
    if ((most_marker || emphasis) && prev == "," &&
        (next.empty() || IsClauseBreak(next) || IsStageBreak(next) ||
         (next == "," && (IsStageBreak(after_next) || after_next == "and")))) {
      // A bare "…, mostly, then the right half": it narrowed the next stage's region into this
      // one. Nothing to weigh or narrow.
      note_unused(w, i);
      continue;
    }
    if (avoiding && (emphasis || (most_marker && prev == ",")) && !p.avoid.empty()) {
      absorb_next = true;  // "avoid the right half, mostly the top": within what is avoided
      absorb_if_part = !emphasis;
      absorb_word = w;
      if (w == "in") ++i;
      continue;
    }
    if (!avoiding && most_marker && !clause_positive.empty() && clause_ends) {
      // "the top half mostly, and …": the region before it.
      weighted.emplace_back(clause_positive.back().name, w);
      continue;
    }
    const bool trailing_less = w == "briefly" || w == "slightly" || w == "less" ||
                               ((w == "bit" || w == "little") && prev == "a");
    // "the left half, only briefly": the clause before's region, where it is in this stage.
    const bool after_comma =
        clause_positive.empty() && !prev_clause_positive.empty() && prev == "," &&
        std::any_of(stages.back().regions.begin(), stages.back().regions.end(),
                    [&](const Region& r) { return r.name == prev_clause_positive.back().name; });
    if (!avoiding && trailing_less && (!clause_positive.empty() || after_comma) && clause_ends) {
      // "the right half only briefly", "the left half a bit": less of the region before it.
      const std::string name =
          !clause_positive.empty() ? clause_positive.back().name : prev_clause_positive.back().name;
      for (PreferenceStage& st : stages) {
        for (Region& q : st.regions) {
          if (q.name == name) q.weight = kLessWeight;
        }
      }
      weighted.emplace_back(name, w == "bit" || w == "little" ? absl::StrCat("a_", w) : w);
      if (w == "briefly" || w == "slightly" || w == "less") briefly_after.insert(name);
      continue;
    }
    if (!avoiding && (less_marker || most_marker)) {
      // Leading a clause after a region of this stage, "mostly" narrows it like "especially"
      // ("the right half, mostly the top"); otherwise it weights what follows against the stage's
      // other regions.
      const std::vector<Region>& before =
          !clause_positive.empty() ? clause_positive : prev_clause_positive;
      const std::vector<Region>& cur = stages.back().regions;
      const bool in_stage =
          !before.empty() && std::any_of(cur.begin(), cur.end(), [&](const Region& r) {
            return r.name == before.back().name;
          });
      // Not after a region itself weighed ("a bit of the top, mostly the left half", "mostly the
      // left half, mostly the right half": side by side).
      const bool before_weighed =
          in_stage && std::any_of(weighted.begin(), weighted.end(),
                                  [&](const auto& m) { return m.first == before.back().name; });
      const bool leads = prev == "," || IsClauseBreak(prev) ||
                         ((prev == "and" || prev == "with") && i >= 2 &&
                          (t[i - 2] == "," || IsClauseBreak(t[i - 2])));
      // Not after a region said to come last ("the top half last, mostly the left half": the
      // left half is what comes first, not a part of the top half).
      const bool before_waits = in_stage && std::find(later_names.begin(), later_names.end(),
                                                      before.back().name) != later_names.end();
      // A bare half across the region before it ("the left half, less time in the top"): a part
      // of that region.
      bool bare_across = false;
      if (in_stage) {
        size_t j = i + 1;
        if (j < t.size() && t[j] == "the") ++j;
        const Dir d = j < t.size() ? DirectionOf(t[j]) : Dir{};
        const std::string after = j + 1 < t.size() ? t[j + 1] : "";
        static const std::set<std::string> kNouns = {"half",   "halves",  "side",     "sides",
                                                     "corner", "corners", "quadrant", "quadrants"};
        const Region& wide = before.back();
        bare_across =
            (d.axis == 'v' || d.axis == 'h') && DirectionOf(after).axis == 0 &&
            !kNouns.count(after) && wide.frame == Region::Frame::kExtent &&
            wide.shape == Region::Shape::kBox &&
            (d.axis == 'v' ? wide.y0 == 0.0 && wide.y1 == 1.0 : wide.x0 == 0.0 && wide.x1 == 1.0);
      }
      if (most_marker && in_stage && !before_weighed && (!before_waits || bare_across) && leads) {
        narrow_from = before.back();
      } else {
        clause_weight = less_marker ? kLessWeight : 1.0;
        clause_weight_words = w;
        // (It was the whole top half, the top-right corner at 0.3 too.)
        if (less_marker && in_stage && !before_weighed && leads && bare_across) {
          less_part_of = before.back();
        }
      }
      continue;
    }
    if (!avoiding &&
        (w == "especially" || w == "particularly" || (w == "in" && next == "particular"))) {
      // "explore the right half, especially the top": the top of the right half.
      const std::vector<Region>& before =
          !clause_positive.empty() ? clause_positive : prev_clause_positive;
      if (!before.empty()) narrow_from = before.back();
      if (w == "in") ++i;
      continue;
    }
    if (avoid_pending && (w == "it" || w == "there" || w == "them" || w == "that" || w == "this")) {
      pronoun_seen = true;
    }
    if (w == "stay" || w == "keep" || w == "steer" || w == "do" || w == "clear" || w == "out" ||
        w == "enter" || w == "entering" || w == "visit" || w == "visiting" || w == "apart") {
      continue;  // verbs around an avoid trigger ("do not enter", "keep out of")
    }
    // A region: added, then combined with the one before it if that was "… of".
    std::optional<Region> region;
    if (w.rfind("@r", 0) == 0) {
      region = world[std::strtoul(w.c_str() + 2, nullptr, 10)];
    } else if (const Dir d = DirectionOf(w); d.axis == 'c') {
      const Dir e = DirectionOf(next);
      if (e.axis == 'h' || e.axis == 'v') {
        ++i;  // "centre-left", "middle left"
        region = EdgeCentre(e);
      } else {
        region = ExtentBox("centre", 0.25, 0.25, 0.75, 0.75);
      }
    } else if (d.axis != 0) {
      const Dir e = DirectionOf(next);
      const bool pair = (d.axis == 'v' && e.axis == 'h') || (d.axis == 'h' && e.axis == 'v');
      if (pair) {
        const int v = d.axis == 'v' ? d.sign : e.sign;
        const int h = d.axis == 'h' ? d.sign : e.sign;
        ++i;
        region = ExtentBox(
            absl::StrCat(v < 0 ? "bottom" : "top", "-", h < 0 ? "left" : "right", " corner"),
            h < 0 ? 0.0 : 0.5, v < 0 ? 0.0 : 0.5, h < 0 ? 0.5 : 1.0, v < 0 ? 0.5 : 1.0);
      } else if (e.axis == d.axis && e.sign != d.sign && refusal.empty() && i + 2 < t.size() &&
                 (t[i + 2] == "corner" || t[i + 2] == "quadrant" || t[i + 2] == "corners")) {
        refusal =
            absl::StrCat("\"", w, " ", next,
                         "\" names opposite sides at once; name one, e.g. \"the ", w, " half\"");
        ++i;
        continue;
      } else if (e.axis == 'c') {
        ++i;  // "bottom centre", "left-middle"
        region = EdgeCentre(d);
      } else if (d.axis == 'v') {
        region = ExtentBox(d.sign < 0 ? "bottom half" : "top half", 0.0, d.sign < 0 ? 0.0 : 0.5,
                           1.0, d.sign < 0 ? 0.5 : 1.0);
      } else {
        region = ExtentBox(d.sign < 0 ? "left half" : "right half", d.sign < 0 ? 0.0 : 0.5, 0.0,
                           d.sign < 0 ? 0.5 : 1.0, 1.0);
      }
    }
    if (region) {
      while (i + 1 < t.size() && IsFiller(t[i + 1])) ++i;
      if (retract_next) {
        retract_next = false;
        const std::string name = region->name;
        const size_t avoided = p.avoid.size();
        p.avoid.erase(std::remove_if(p.avoid.begin(), p.avoid.end(),
                                     [&](const Region& q) { return q.name == name; }),
                      p.avoid.end());
        const bool was_named = drop_from_stages(name) || p.avoid.size() != avoided;
        if (!was_named) p.avoid.push_back(*region);  // "never mind the bottom half": skip it
        continue;
      }
      if (i + 2 < t.size() && t[i + 1] == "of" &&
          (t[i + 2] == "it" || t[i + 2] == "that" || t[i + 2] == "this" || t[i + 2] == "them")) {
        // "avoid the top part of it": of the region named before.
        const std::vector<Region>& before =
            !clause_positive.empty() ? clause_positive : prev_clause_positive;
        if (!before.empty()) {
          absl::StatusOr<Region> sub = PartOf(*region, before.back());
          if (!sub.ok()) {
            if (refusal.empty()) refusal = std::string(sub.status().message());
          } else {
            region = *sub;
          }
          i += 2;
        }
      }
      if (absorb_next) {
        absorb_next = false;
        // A part of a region avoided already. ("Instead of the left half, mostly the right
        // half": no part of it, a clause of its own.)
        // Inside it, or a half across it ("the top" of the right half); "the right half" beside
        // "the left half" is neither.
        auto part_of_avoided = [&](const Region& r, const Region& a) {
          if (r.frame != a.frame || r.shape != Region::Shape::kBox ||
              a.shape != Region::Shape::kBox) {
            return false;
          }
          if (r.x0 >= a.x0 && r.x1 <= a.x1 && r.y0 >= a.y0 && r.y1 <= a.y1) return true;
          const bool r_rows = r.x0 == 0 && r.x1 == 1, r_cols = r.y0 == 0 && r.y1 == 1;
          const bool a_rows = a.x0 == 0 && a.x1 == 1, a_cols = a.y0 == 0 && a.y1 == 1;
          return r.frame == Region::Frame::kExtent && ((r_rows && a_cols) || (r_cols && a_rows));
        };
        if (avoiding && !p.avoid.empty() &&
            (!absorb_if_part || part_of_avoided(*region, p.avoid.back()))) {
          continue;
        }
        if (avoiding && absorb_if_part) {
          // A positive clause that "mostly" leads: weighed as outside an avoid.
          avoiding = false;
          resolve_pending_avoid();
          clause_weight = 1.0;
          clause_weight_words = absorb_word;
        }
      }
      if (less_part_of && !avoiding) {
        absl::StatusOr<Region> sub = PartOf(*region, *less_part_of);
        less_part_of.reset();
        if (sub.ok()) region = *std::move(sub);
      }
      if (narrow_from && !avoiding) {
        // The narrower part first, then the rest of the wider region it is in ("the top": the
        // top of the right half; a region already inside it, "the top-left corner", as it is).
        const Region& w0 = *narrow_from;
        // (The region itself again, "the left half, especially the left": its left part.)
        const bool same = region->x0 == w0.x0 && region->x1 == w0.x1 && region->y0 == w0.y0 &&
                          region->y1 == w0.y1;
        const bool inside = region->frame == w0.frame && region->shape == Region::Shape::kBox &&
                            w0.shape == Region::Shape::kBox && region->x0 >= w0.x0 &&
                            region->x1 <= w0.x1 && region->y0 >= w0.y0 && region->y1 <= w0.y1 &&
                            !same;
        absl::StatusOr<Region> sub =
            inside ? absl::StatusOr<Region>(*region) : PartOf(*region, *narrow_from);
        const std::string wider = narrow_from->name;
        narrow_from.reset();
        if (!sub.ok()) {
          if (refusal.empty()) refusal = std::string(sub.status().message());
          continue;
        }
        auto holds = [&](const PreferenceStage& st) {
          return std::any_of(st.regions.begin(), st.regions.end(),
                             [&](const Region& q) { return q.name == wider; });
        };
        auto at = std::find_if(stages.begin(), stages.end(), holds);
        if (at != stages.end()) {
          // The lighter region of a weighted stage narrows in place, at its weight ("mostly the
          // left half, a bit of the right half, especially the top": a bit of the top of the
          // right half), not ahead of the stage's heavier regions.
          auto wide = std::find_if(at->regions.begin(), at->regions.end(),
                                   [&](const Region& q) { return q.name == wider; });
          if (wide->weight < 1.0) {
            std::string marker;
            for (auto& m : weighted) {
              if (m.first == wider) marker = m.second;
            }
            if (marker == "less_of") {
              // "less time in the left half, especially the top": less of the top, or of all but
              // it? Either reading is a guess.
              if (refusal.empty()) {
                refusal = absl::StrCat("less of ", TheRegionName(w0), ", and especially ",
                                       TheRegionName(*sub),
                                       ": less of that part or more of it? Name the part to "
                                       "explore less, e.g. \"less time in ",
                                       TheRegionName(*sub), "\"");
              }
              continue;
            }
            const double weight = wide->weight;
            *wide = *sub;
            wide->weight = weight;
            for (auto& m : weighted) {
              if (m.first == wider) m.first = wide->name;
            }
            continue;
          }
          const size_t k = static_cast<size_t>(at - stages.begin());
          stages.insert(stages.begin() + static_cast<long>(k), PreferenceStage{{*sub}});
          shift_stage_indices(k);
          continue;
        }
      }
      std::vector<Region>& into = avoiding ? p.avoid : stages.back().regions;
      if (part_of && part_of_avoiding == avoiding && *part_of < into.size()) {
        // "the left half of the top half": the part of the second that the first names.
        absl::StatusOr<Region> sub = PartOf(into[*part_of], *region);
        if (!sub.ok()) {
          if (refusal.empty()) refusal = std::string(sub.status().message());
        } else {
          into.erase(into.begin() + static_cast<long>(*part_of));
          region = *sub;
        }
      }
      part_of.reset();
      add(*region);
      // "… of [the] <region>" next: remember where this one is.
      size_t k = i + 1;
      if (k < t.size() && t[k] == "of") {
        ++k;
        while (k < t.size() && (t[k] == "the" || t[k] == "a")) ++k;
        if (k < t.size() && (DirectionOf(t[k]).axis != 0 || t[k].rfind("@r", 0) == 0)) {
          std::vector<Region>& list = avoiding ? p.avoid : stages.back().regions;
          for (size_t j = 0; j < list.size(); ++j) {
            if (list[j].name == region->name) part_of = j;
          }
          part_of_avoiding = avoiding;
          i = k - 1;
        }
      }
      continue;
    }
    static const std::set<std::string> kWhichOne = {"corner", "corners", "quadrant", "quadrants",
                                                    "half",   "halves",  "side",     "sides",
                                                    "wing",   "wings"};
    if (kWhichOne.count(w)) {
      // "finally the corners", "the other half": a part of the map no direction names (a region
      // word takes its filler with it, so this one stands alone). Said after any other reason.
      if (which_one.empty()) which_one = w;
      continue;
    }
    if (w == "," || IsStopword(w) || IsFiller(w)) continue;
    if (w == "or" && avoiding) continue;  // "avoid the left half or the top-right corner": both
    note_unused(w, i);
  }
  end_clause();
  close_after();
  if (refusal.empty() && !which_one.empty()) {
    refusal = absl::StrCat("\"", which_one, "\" does not say which; name ",
                           which_one.back() == 's' ? "them" : "it",
                           ", e.g. \"the top-left corner\", \"the right half\"");
  }
  if (!before_later.empty()) {
    // "before the left half, explore the right half": the left half after what followed.
    PreferenceStage later;
    later.regions = std::move(before_later);
    const bool any = std::any_of(stages.begin(), stages.end(),
                                 [](const PreferenceStage& st) { return !st.regions.empty(); });
    if (!any) {
      stages = {std::move(later)};
      rest_first_word = "before";
    } else {
      auto first = std::find_if(stages.begin(), stages.end(),
                                [](const PreferenceStage& st) { return !st.regions.empty(); });
      stages.insert(first + 1, std::move(later));
    }
  }
  if (rest_stage && *rest_stage < stages.size() && stages[*rest_stage].regions.empty()) {
    PreferenceStage named;
    for (size_t k = 0; k < stages.size(); ++k) {
      if (k != *rest_stage) {
        named.regions.insert(named.regions.end(), stages[k].regions.begin(),
                             stages[k].regions.end());
      }
    }
    named.regions.insert(named.regions.end(), p.avoid.begin(), p.avoid.end());
    absl::StatusOr<PreferenceStage> rest = named.regions.empty()
                                               ? absl::StatusOr<PreferenceStage>(PreferenceStage{})
                                               : RestOfTheMap(named);
    const bool last = std::all_of(stages.begin() + static_cast<long>(*rest_stage) + 1, stages.end(),
                                  [](const PreferenceStage& st) { return st.regions.empty(); });
    if (!rest.ok() && last) {
      // "the centre, then the rest": what the robot does after the stages anyway.
    } else if (!rest.ok()) {
      if (refusal.empty() && !named.regions.empty()) {
        refusal = absl::StrCat("\"the rest\" of the map is not a region I can name here (",
                               rest.status().message(), "); name it, e.g. \"the right half\"");
      }
    } else {
      stages[*rest_stage] = std::move(*rest);
    }
  }
  if (!exceptions.empty() && p.avoid.empty()) {
    // "the left half is fine now": nothing was kept out of, so it is just a place to explore.
    for (Region& r : exceptions) stages.front().regions.push_back(std::move(r));
    exceptions.clear();
  }
  if (!exceptions.empty() && refusal.empty()) {
    // "avoid the left half except the top-left corner": the avoided quadrants but that one.
    absl::StatusOr<std::vector<Region>> left = AvoidExcept(p.avoid, exceptions);
    if (!left.ok()) {
      refusal = std::string(left.status().message());
    } else {
      p.avoid = std::move(*left);
    }
  }
  if (less_rest_stage && *less_rest_stage < stages.size() && refusal.empty()) {
    PreferenceStage& st = stages[*less_rest_stage];
    absl::StatusOr<PreferenceStage> rest = RestOfTheMap(st);
    if (!rest.ok()) {
      refusal = absl::StrCat("\"a bit of the rest\": ", rest.status().message(),
                             "; name it, e.g. \"mostly the left half, a bit of the right half\"");
    } else {
      for (Region& r : rest->regions) {
        r.weight = kLessWeight;
        weighted.emplace_back(r.name, "a_bit_of");
        st.regions.push_back(std::move(r));
      }
    }
  }
  for (PreferenceStage& st : stages) {
    if (!st.regions.empty()) p.stages.push_back(std::move(st));
  }
  if (!refusal.empty()) {
    return Refused(text, absl::StrCat(refusal));
  }
  if (!rest_first_word.empty() && p.stages.size() == 1 && !later_names.empty()) {
    // "don't go to the right half first; start on the left": the others first, then those.
    PreferenceStage now, later;
    for (Region& r : p.stages[0].regions) {
      const bool is_later =
          std::find(later_names.begin(), later_names.end(), r.name) != later_names.end();
      (is_later ? later : now).regions.push_back(std::move(r));
    }
    if (!now.regions.empty() && !later.regions.empty()) {
      p.stages = {std::move(now), std::move(later)};
      rest_first_word.clear();
    } else {
      p.stages[0].regions = now.regions.empty() ? std::move(later.regions) : std::move(now.regions);
    }
  }
  if (!rest_first_word.empty() && p.stages.size() > 1 && !later_names.empty()) {
    // "the left half last, especially the bottom": the narrowed part made a stage of its own; the
    // rest of the map still comes first where every stage lies inside what was said to come last.
    std::vector<Region> last;
    for (const PreferenceStage& st : p.stages) {
      for (const Region& r : st.regions) {
        if (std::find(later_names.begin(), later_names.end(), r.name) != later_names.end()) {
          last.push_back(r);
        }
      }
    }
    auto inside_last = [&](const Region& r) {
      return std::any_of(last.begin(), last.end(), [&](const Region& l) {
        return r.frame == l.frame && r.shape == Region::Shape::kBox &&
               l.shape == Region::Shape::kBox && r.x0 >= l.x0 && r.x1 <= l.x1 && r.y0 >= l.y0 &&
               r.y1 <= l.y1;
      });
    };
    const bool all_inside = std::all_of(p.stages.begin(), p.stages.end(), [&](const auto& st) {
      return std::all_of(st.regions.begin(), st.regions.end(), inside_last);
    });
    if (all_inside) {
      absl::StatusOr<PreferenceStage> rest = RestOfTheMap(PreferenceStage{last});
      if (rest.ok()) {
        p.stages.insert(p.stages.begin(), std::move(*rest));
        rest_first_word.clear();
      }
    } else {
      // "the left half is low priority, then the top half": what was said to wait comes after
      // the stages named with it (it came first).
      auto waits = [&](const PreferenceStage& st) {
        return std::all_of(st.regions.begin(), st.regions.end(), [&](const Region& r) {
          return std::find(later_names.begin(), later_names.end(), r.name) != later_names.end();
        });
      };
      std::stable_partition(p.stages.begin(), p.stages.end(),
                            [&](const PreferenceStage& st) { return !waits(st); });
      rest_first_word.clear();
    }
  }
  if (!rest_first_word.empty() && p.stages.size() == 1) {
    absl::StatusOr<PreferenceStage> rest = RestOfTheMap(p.stages[0]);
    if (!rest.ok()) {
      // ("later" also stands for "can wait", "is low priority", "less important".)
      return Refused(text,
                     absl::StrCat(TheRegionName(p.stages[0].regions[0]),
                                  " said to come last or later, with nothing before it, means the "
                                  "rest of the map first, but ",
                                  rest.status().message(),
                                  "; say what comes first, e.g. \"the right half first, then the "
                                  "left half\""));
    }
    p.stages.insert(p.stages.begin(), std::move(*rest));
  }
  if (!confined.empty()) {
    // "stay in the left half": explore it, and keep out of the rest of the map.
    PreferenceStage inside;
    inside.regions = confined;
    absl::StatusOr<PreferenceStage> rest = RestOfTheMap(inside);
    if (!rest.ok()) {
      return Refused(
          text,
          absl::StrCat("to stay in ", TheRegionName(confined[0]),
                       " I would keep out of the rest of the map, but ", rest.status().message(),
                       "; say what to keep out of, e.g. \"avoid the right half\""));
    }
    for (Region& r : rest->regions) {
      if (std::none_of(p.avoid.begin(), p.avoid.end(),
                       [&](const Region& a) { return a.name == r.name; })) {
        p.avoid.push_back(std::move(r));
      }
    }
  }
  // "the right half, but the bottom-right corner last": the corner comes out of the half.
  for (size_t i = 0; i < p.stages.size(); ++i) {
    for (size_t j = i + 1; j < p.stages.size(); ++j) {
      std::vector<Region> later_corners;
      for (const Region& q : p.stages[j].regions) {
        const bool last =
            std::find(marked_last.begin(), marked_last.end(), q.name) != marked_last.end();
        if (last && q.frame == Region::Frame::kExtent && q.shape == Region::Shape::kBox &&
            q.x1 - q.x0 == 0.5 && q.y1 - q.y0 == 0.5 && (q.x0 == 0.0 || q.x0 == 0.5) &&
            (q.y0 == 0.0 || q.y0 == 0.5)) {
          later_corners.push_back(q);
        }
      }
      std::vector<Region> kept;
      for (const Region& r : p.stages[i].regions) {
        std::vector<Region> inside;
        for (const Region& q : later_corners) {
          if (r.frame == q.frame && r.shape == Region::Shape::kBox && q.x0 >= r.x0 &&
              q.x1 <= r.x1 && q.y0 >= r.y0 && q.y1 <= r.y1 && r.name != q.name) {
            inside.push_back(q);
          }
        }
        absl::StatusOr<std::vector<Region>> cut =
            inside.empty() ? absl::StatusOr<std::vector<Region>>(std::vector<Region>{r})
                           : AvoidExcept({r}, inside);
        if (cut.ok()) {
          for (Region& piece : *cut) piece.weight = r.weight;  // a bit of it stays a bit
          kept.insert(kept.end(), cut->begin(), cut->end());
        } else {
          kept.push_back(r);
        }
      }
      p.stages[i].regions = std::move(kept);
    }
  }
  // Weights within each stage: beside a region said with "mostly", the others count less; where
  // all of a stage's regions weigh the same, the words changed nothing (and are reported unused).
  auto marker_of = [&](const std::string& name) -> std::string {
    for (const auto& [n, words] : weighted) {
      if (n == name) return words;
    }
    return "";
  };
  auto weights_differ = [](const PreferenceStage& st) {
    return std::any_of(st.regions.begin(), st.regions.end(),
                       [&](const Region& r) { return r.weight != st.regions.front().weight; });
  };
  for (PreferenceStage& st : p.stages) {
    // "less of the right half" alone: the rest of the map is what there is more of.
    bool all_less_of = !st.regions.empty() &&
                       std::all_of(st.regions.begin(), st.regions.end(), [&](const Region& r) {
                         // "the left half only briefly" alone, too.
                         return marker_of(r.name) == "less_of" || briefly_after.count(r.name) > 0;
                       });
    // "the left half only briefly, then the right half": the rest beside it would be the next
    // stage; a brief look first (the word unused), as it was.
    const bool brief_only =
        std::none_of(st.regions.begin(), st.regions.end(),
                     [&](const Region& r) { return marker_of(r.name) == "less_of"; });
    if (all_less_of && brief_only) {
      absl::StatusOr<PreferenceStage> rest = RestOfTheMap(st);
      const bool collides =
          rest.ok() && std::any_of(p.stages.begin(), p.stages.end(), [&](const auto& other) {
            return &other != &st &&
                   std::any_of(other.regions.begin(), other.regions.end(), [&](const Region& o) {
                     return std::any_of(rest->regions.begin(), rest->regions.end(),
                                        [&](const Region& q) { return q.name == o.name; });
                   });
          });
      if (!rest.ok() || collides) all_less_of = false;
    }
    if (all_less_of) {
      absl::StatusOr<PreferenceStage> rest = RestOfTheMap(st);
      if (!rest.ok()) {
        return Refused(text,
                       absl::StrCat("less of ", TheRegionName(st.regions[0]),
                                    " needs what to explore more, and ", rest.status().message(),
                                    "; say e.g. \"mostly the left half, a bit of the centre\""));
      }
      st.regions.insert(st.regions.begin(), rest->regions.begin(), rest->regions.end());
    }
    const bool any_mostly = std::any_of(st.regions.begin(), st.regions.end(), [&](const Region& r) {
      const std::string m = marker_of(r.name);
      return !m.empty() && !IsLessMarker(m) && m != "less";
    });
    if (any_mostly) {
      for (Region& r : st.regions) {
        if (marker_of(r.name).empty()) r.weight = kLessWeight;
      }
    }
    // A lighter region inside a heavier one of the stage ("the left half, less time in the
    // bottom-left corner"): a cell counts its heaviest region, so the heavier one gives up that
    // part (the top-left corner, and the bottom-left at 0.3). Quadrants and halves only.
    auto on_grid = [](const Region& r) {
      auto g = [](double v) { return v == 0.0 || v == 0.5 || v == 1.0; };
      return r.frame == Region::Frame::kExtent && r.shape == Region::Shape::kBox && g(r.x0) &&
             g(r.x1) && g(r.y0) && g(r.y1);
    };
    for (bool carved = true; carved;) {
      carved = false;
      for (size_t h = 0; h < st.regions.size() && !carved; ++h) {
        for (size_t l = 0; l < st.regions.size() && !carved; ++l) {
          const Region& heavy = st.regions[h];
          const Region& light = st.regions[l];
          if (h == l || light.weight >= heavy.weight || !on_grid(heavy) || !on_grid(light) ||
              light.x0 < heavy.x0 || light.x1 > heavy.x1 || light.y0 < heavy.y0 ||
              light.y1 > heavy.y1) {
            continue;
          }
          // What is left of the heavier region: the quadrants that neither the lighter one nor
          // the outside of the heavier one holds.
          PreferenceStage taken{{light}};
          for (int c = 0; c < 2; ++c) {
            for (int row = 0; row < 2; ++row) {
              const bool in_heavy = heavy.x0 <= 0.5 * c && heavy.x1 >= 0.5 * (c + 1) &&
                                    heavy.y0 <= 0.5 * row && heavy.y1 >= 0.5 * (row + 1);
              if (!in_heavy) {
                taken.regions.push_back(
                    ExtentBox("outside", 0.5 * c, 0.5 * row, 0.5 * (c + 1), 0.5 * (row + 1)));
              }
            }
          }
          absl::StatusOr<PreferenceStage> left = RestOfTheMap(taken);
          if (!left.ok()) continue;  // the lighter region is all of it: nothing to carve
          const double weight = heavy.weight;
          std::vector<Region> pieces = std::move(left->regions);
          for (Region& q : pieces) q.weight = weight;
          st.regions.erase(st.regions.begin() + static_cast<long>(h));
          st.regions.insert(st.regions.begin() + static_cast<long>(h), pieces.begin(),
                            pieces.end());
          carved = true;
        }
      }
    }
    // The heavier regions first (in what was understood too): "more of the left half than the
    // right half" is `[left half + right half (weight 0.3)]` however it was said.
    std::stable_sort(st.regions.begin(), st.regions.end(),
                     [](const Region& a, const Region& b) { return a.weight > b.weight; });
    if (!weights_differ(st)) {
      for (Region& r : st.regions) {
        if (r.weight != 1.0 && !marker_of(r.name).empty()) {
          const std::string shown = absl::StrReplaceAll(marker_of(r.name), {{"_", " "}});
          if (std::find(unused.begin(), unused.end(), shown) == unused.end()) {
            unused.push_back(shown);
          }
        }
        r.weight = 1.0;
      }
    }
  }
  // A stage that is the whole map orders nothing: its regions in the order named ("left half,
  // right half"), said so in what was understood — unless their weights order them.
  {
    std::vector<PreferenceStage> split;
    for (PreferenceStage& st : p.stages) {
      absl::StatusOr<PreferenceStage> left = RestOfTheMap(st);
      if (!left.ok() && left.status().message() == "that is the whole map" &&
          st.regions.size() > 1 && !weights_differ(st)) {
        for (Region& r : st.regions) split.push_back(PreferenceStage{{std::move(r)}});
      } else {
        split.push_back(std::move(st));
      }
    }
    p.stages = std::move(split);
  }
  for (const PreferenceStage& st : p.stages) {
    absl::StatusOr<PreferenceStage> left = RestOfTheMap(st);
    if (!left.ok() && left.status().message() == "that is the whole map" && !weights_differ(st)) {
      return Refused(
          text,
          absl::StrCat(
              absl::StrJoin(
                  st.regions, " and ",
                  [](std::string* out, const Region& r) { out->append(TheRegionName(r)); }),
              " together are the whole map, which puts nothing first; say which comes first, e.g. "
              "\"the left half first, then the right half\""));
    }
  }
  // A soft avoid gives way to a region named to explore that it holds or is in ("there is a fire
  // in the east, search the east for survivors").
  for (const Region& soft : soft_avoided) {
    auto holds = [](const Region& outer, const Region& inner) {
      return outer.name == inner.name ||
             (outer.frame == inner.frame && outer.shape == Region::Shape::kBox &&
              inner.shape == Region::Shape::kBox && inner.x0 >= outer.x0 && inner.x1 <= outer.x1 &&
              inner.y0 >= outer.y0 && inner.y1 <= outer.y1);
    };
    const bool explored = std::any_of(p.stages.begin(), p.stages.end(), [&](const auto& st) {
      return std::any_of(st.regions.begin(), st.regions.end(),
                         [&](const Region& r) { return holds(soft, r) || holds(r, soft); });
    });
    if (explored) {
      p.avoid.erase(std::remove_if(p.avoid.begin(), p.avoid.end(),
                                   [&](const Region& a) { return a.name == soft.name; }),
                    p.avoid.end());
    }
  }
  // A region named in two stages, or avoids that leave nothing: said, not acted on. (A bit of a
  // region early and all of it later is no contradiction: "mostly the bottom half, a bit of the
  // top half, then the top-left corner".)
  for (size_t i = 0; i < p.stages.size(); ++i) {
    double heaviest = 0;
    for (const Region& q : p.stages[i].regions) heaviest = std::max(heaviest, q.weight);
    for (size_t j = i + 1; j < p.stages.size(); ++j) {
      for (const Region& r : p.stages[j].regions) {
        for (const Region& q : p.stages[i].regions) {
          if (r.name == q.name && q.weight >= heaviest) {
            return Refused(text,
                           absl::StrCat(TheRegionName(r), " is in stage ", i + 1, " and in stage ",
                                        j + 1, "; name each region in one stage only"));
          }
        }
      }
    }
  }
  if (!p.avoid.empty()) {
    PreferenceStage avoided;
    avoided.regions = p.avoid;
    absl::StatusOr<PreferenceStage> left = RestOfTheMap(avoided);
    if (!left.ok() && left.status().message() == "that is the whole map") {
      return Refused(
          text,
          absl::StrCat(
              "the regions to keep out of cover the whole map, which leaves nothing to explore; "
              "avoid a part of it, e.g. \"avoid the east side\""));
    }
  }
  p.unused = std::move(unused);
  if (p.stages.empty() && p.avoid.empty() && !p.avoid_revisit && !p.prioritize_unknown) {
    for (const std::string& u : p.unused) {
      static const std::regex kStorey(
          "^(?:(?:top|upper|bottom|lower|ground|first|second|third|fourth|next|other|main) "
          "(?:floor|storey|story)|basement|upstairs|downstairs|attic|rooftop)$");
      if (std::regex_match(u, kStorey)) {
        return Refused(text,
                       absl::StrCat("\"", u,
                                    "\" is a storey of the building; the robot maps the floor "
                                    "it is on, so name a part of that, e.g. \"the top half\" "
                                    "or \"the bottom-left corner\""));
      }
    }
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
  // What the words say must also make sense ("within 0 m of …", a box of no area): said in words
  // first, then the same check as for a structured form from a model or a client.
  std::vector<const Region*> all_regions;
  for (const PreferenceStage& st : p.stages) {
    for (const Region& r : st.regions) all_regions.push_back(&r);
  }
  for (const Region& r : p.avoid) all_regions.push_back(&r);
  for (const Region* r : all_regions) {
    if (r->frame != Region::Frame::kWorld) continue;
    if (r->shape == Region::Shape::kDisc && !(r->radius > 0)) {
      return Refused(text, absl::StrCat("a radius of ", Fmt(r->radius),
                                        " m holds nothing; give one above 0, e.g. \"within 10 m "
                                        "of (",
                                        Fmt(r->cx), ", ", Fmt(r->cy), ")\""));
    }
    if (r->shape == Region::Shape::kBox && (r->x0 == r->x1 || r->y0 == r->y1)) {
      return Refused(text, absl::StrCat("the box from (", Fmt(r->x0), ", ", Fmt(r->y0), ") to (",
                                        Fmt(r->x1), ", ", Fmt(r->y1),
                                        ") has no area (its corners share an x or a y); give two "
                                        "opposite corners, e.g. \"the box from (0, 0) to (20, "
                                        "10)\""));
    }
  }
  if (absl::Status valid = ValidatePreference(p); !valid.ok()) {
    return Refused(text, absl::StrCat(valid.message()));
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
// " (weight 0.3)" for a region that weighs less than the heaviest of its stage; "" otherwise.
std::string WeightNote(const PreferenceRegion& r, const std::vector<PreferenceRegion>& stage) {
  double most = 0;
  for (const PreferenceRegion& q : stage) most = std::max(most, q.weight);
  return r.weight < most ? absl::StrCat(" (weight ", Fmt(r.weight / most), ")") : "";
}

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
      if (r.weight != 1.0) absl::StrAppend(&n.back(), ", weight ", Fmt(r.weight));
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
  auto names = [](const std::vector<PreferenceRegion>& rs, bool weighed = true) {
    std::vector<std::string> n;
    for (const PreferenceRegion& r : rs) {
      n.push_back(absl::StrCat(r.name, weighed ? WeightNote(r, rs) : ""));
    }
    return absl::StrCat("[", absl::StrJoin(n, " + "), "]");
  };
  std::vector<std::string> parts;
  if (!stages.empty()) {
    std::vector<std::string> st;
    for (const PreferenceStage& s : stages) st.push_back(names(s.regions));
    parts.push_back(absl::StrCat("stages: ", absl::StrJoin(st, " then ")));
  }
  if (!avoid.empty()) parts.push_back(absl::StrCat("avoid: ", names(avoid, false)));
  if (avoid_revisit) parts.push_back("avoid_revisit");
  if (prioritize_unknown) parts.push_back("prioritize_unknown");
  return absl::StrJoin(parts, "; ");
}

std::string StructuredPreference::Understood() const {
  auto named = [](const PreferenceRegion& r) { return TheRegion(r); };
  std::vector<std::string> parts;
  for (size_t i = 0; i < stages.size(); ++i) {
    std::vector<std::string> n;
    for (const PreferenceRegion& r : stages[i].regions) {
      const std::string note = WeightNote(r, stages[i].regions);
      n.push_back(note.empty() ? named(r) : absl::StrCat("less of ", named(r), note));
    }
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
