#include "services/llm_gateway/answer.h"

#include <cmath>
#include <cstdlib>
#include <regex>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace helm {
namespace {

// strtod, not stod: an absurd number in a model's answer must not throw.
double Number(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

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
  static const std::string kNumber = R"(([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?))";
  static const std::regex kNext("\"next\"\\s*:\\s*\\[\\s*" + kNumber + "\\s*,\\s*" + kNumber +
                                "\\s*\\]");
  static const std::regex kPair("[\\[(]\\s*" + kNumber + "\\s*,\\s*" + kNumber + "\\s*[\\])]");
  std::smatch m;
  if (std::regex_search(answer, m, kNext)) {
    const Point2 p{Number(m[1].str()), Number(m[2].str())};
    if (std::isfinite(p.x) && std::isfinite(p.y)) return p;
  }
  std::optional<Point2> last;
  for (auto it = std::sregex_iterator(answer.begin(), answer.end(), kPair);
       it != std::sregex_iterator(); ++it) {
    const double x = Number((*it)[1].str());
    const double y = Number((*it)[2].str());
    if (std::isfinite(x) && std::isfinite(y)) last = Point2{x, y};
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
