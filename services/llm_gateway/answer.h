// Reading a model's answer: <think> blocks apart from the answer, the chosen coordinate out of
// free text or JSON, and the candidate it names. Pure functions, no I/O.
#ifndef HELM_SERVICES_LLM_GATEWAY_ANSWER_H_
#define HELM_SERVICES_LLM_GATEWAY_ANSWER_H_

#include <optional>
#include <string>
#include <vector>

#include "common/grid.h"
#include "services/prompt/prompt_core.h"

namespace helm {

struct SplitAnswer {
  std::string reasoning;  // the text of every <think>…</think> block, joined by blank lines
  std::string answer;     // the rest, trimmed
};
// An unclosed <think> swallows the rest of the text (the model ran out of tokens while thinking).
SplitAnswer SplitThink(const std::string& content);

// The coordinate an answer names: `{"next": [x, y]}` if the text holds such a key, otherwise the
// last pair written `[x, y]` or `(x, y)` (numbers in metres, signs and decimals allowed).
std::optional<Point2> ExtractCoordinate(const std::string& answer);

// The index of the candidate within `tolerance_m` of `p` (the nearest if several), or -1.
int MatchCandidate(const Point2& p, const std::vector<PromptCandidate>& candidates,
                   double tolerance_m = 0.05);

}  // namespace helm

#endif  // HELM_SERVICES_LLM_GATEWAY_ANSWER_H_
