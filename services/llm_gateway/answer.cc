#include "services/llm_gateway/answer.h"

#include <cmath>
#include <cstdlib>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace helm {
namespace {

// Reads "[x, y]"-like text by hand, left to right: std::regex recurses per character and a long
// run of spaces or digits in a model's answer (which may be megabytes) overflowed the stack.
class Scanner {
 public:
  Scanner(const std::string& s, size_t at) : s_(s), i_(at) {}
  size_t at() const { return i_; }
  void SkipSpace() {
    while (i_ < s_.size() && (s_[i_] == ' ' || (s_[i_] >= '\t' && s_[i_] <= '\r'))) ++i_;
  }
  bool Eat(char c) {
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  bool EatOneOf(const char* chars) {
    for (const char* c = chars; *c; ++c) {
      if (Eat(*c)) return true;
    }
    return false;
  }
  // [-+]?(digits[.digits?] | .digits)([eE][-+]?digits)?
  std::optional<double> Number() {
    size_t j = i_;
    if (j < s_.size() && (s_[j] == '+' || s_[j] == '-')) ++j;
    const size_t int0 = j;
    j = Digits(j);
    const bool whole = j > int0;
    if (j < s_.size() && s_[j] == '.') {
      const size_t frac = Digits(j + 1);
      if (whole || frac > j + 1) j = frac;
    }
    if (!whole && j == int0) return std::nullopt;
    if (j < s_.size() && (s_[j] == 'e' || s_[j] == 'E')) {
      size_t k = j + 1;
      if (k < s_.size() && (s_[k] == '+' || s_[k] == '-')) ++k;
      const size_t exp = Digits(k);
      if (exp > k) j = exp;
    }
    // strtod, not stod: an absurd number in a model's answer must not throw.
    const double v = std::strtod(s_.substr(i_, j - i_).c_str(), nullptr);
    i_ = j;
    return v;
  }
  // "x , y" followed by one of `close`, with spaces anywhere between.
  std::optional<Point2> PairThen(const char* close) {
    SkipSpace();
    const std::optional<double> x = Number();
    if (!x) return std::nullopt;
    SkipSpace();
    if (!Eat(',')) return std::nullopt;
    SkipSpace();
    const std::optional<double> y = Number();
    if (!y) return std::nullopt;
    SkipSpace();
    if (!EatOneOf(close)) return std::nullopt;
    return Point2{*x, *y};
  }

 private:
  size_t Digits(size_t j) const {
    while (j < s_.size() && s_[j] >= '0' && s_[j] <= '9') ++j;
    return j;
  }
  const std::string& s_;
  size_t i_;
};

bool Finite(const Point2& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

}  // namespace

SplitAnswer SplitThink(const std::string& content) {
  static constexpr std::string_view kOpen = "<think>", kClose = "</think>";
  SplitAnswer out;
  std::string rest;
  size_t pos = 0;
  while (pos < content.size()) {
    const size_t open = content.find(kOpen, pos);
    if (open == std::string::npos) {
      rest.append(content, pos, std::string::npos);
      break;
    }
    rest.append(content, pos, open - pos);
    const size_t body = open + kOpen.size();
    const size_t close = content.find(kClose, body);
    const std::string thought(absl::StripAsciiWhitespace(
        content.substr(body, close == std::string::npos ? std::string::npos : close - body)));
    if (!thought.empty()) {
      if (!out.reasoning.empty()) out.reasoning += "\n\n";
      out.reasoning += thought;
    }
    if (close == std::string::npos) break;
    pos = close + kClose.size();
  }
  out.answer = std::string(absl::StripAsciiWhitespace(rest));
  return out;
}

std::optional<Point2> ExtractCoordinate(const std::string& answer) {
  // {"next": [x, y]} wins, the first that reads as one.
  static constexpr std::string_view kNext = "\"next\"";
  for (size_t at = answer.find(kNext); at != std::string::npos; at = answer.find(kNext, at + 1)) {
    Scanner sc(answer, at + kNext.size());
    sc.SkipSpace();
    if (!sc.Eat(':')) continue;
    sc.SkipSpace();
    if (!sc.Eat('[')) continue;
    if (std::optional<Point2> p = sc.PairThen("]"); p && Finite(*p)) return p;
  }
  // Otherwise the last "[x, y]" or "(x, y)" pair.
  std::optional<Point2> last;
  for (size_t at = 0; at < answer.size();) {
    if (answer[at] != '[' && answer[at] != '(') {
      ++at;
      continue;
    }
    Scanner sc(answer, at + 1);
    if (std::optional<Point2> p = sc.PairThen("])")) {
      if (Finite(*p)) last = p;
      at = sc.at();
    } else {
      ++at;
    }
  }
  return last;
}

int MatchCandidate(const Point2& p, const std::vector<PromptCandidate>& candidates,
                   double tolerance_m) {
  int best = -1;
  double best_d = tolerance_m;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const double d = std::hypot(candidates[i].position.x - p.x, candidates[i].position.y - p.y);
    if (d <= best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace helm
