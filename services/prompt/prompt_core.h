// The prompt service's core: the HELM paper's Graph Describer and Task Prompts Questioner
// templates, loaded from files and checked at load, rendered for one decision with a token
// budget. No gRPC. Thread-safe after construction (Compose is const).
#ifndef HELM_SERVICES_PROMPT_PROMPT_CORE_H_
#define HELM_SERVICES_PROMPT_PROMPT_CORE_H_

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/grid.h"
#include "services/preference/preference.h"

namespace helm {

struct PromptNode {
  int id = 0;
  Point2 position;
  int utility = 0;
  bool visited = false;
};

struct PromptEdge {
  int a = 0;  // node ids
  int b = 0;
  double length_m = 0;
};

struct PromptInput {
  Point2 robot;
  std::vector<PromptNode> nodes;  // the sparse graph, robot's node included
  std::vector<PromptEdge> edges;
  std::string preference;
  // The preference as the rule compiler understood it, regions in world metres (InWorldFrame):
  // the prompt then names the regions with their extents after the words. Absent: the words alone.
  std::optional<StructuredPreference> preference_regions;
  std::vector<Point2> path_history;
  double explored_ratio = 0;
  int step = 0;
  int token_budget = 0;  // 0 = the composer's default
};

struct ChatTurn {
  std::string role;
  std::string content;
};

struct PromptCandidate {
  Point2 position;
  int utility = 0;
  double distance_m = 0;  // graph distance from the robot
  bool visited = false;
};

struct ComposedPrompt {
  std::vector<ChatTurn> messages;
  std::vector<PromptCandidate> candidates;
  int token_estimate = 0;
  std::string trimmed;  // empty if nothing was left out
};

// A template with {placeholders}; "{{" and "}}" stand for literal braces.
class PromptTemplate {
 public:
  // INVALID_ARGUMENT naming `source` and the placeholder if it uses one not in `allowed`, or has
  // an unclosed brace.
  static absl::StatusOr<PromptTemplate> Parse(const std::string& text, const std::string& source,
                                              const std::set<std::string>& allowed);
  // NOT_FOUND / INVALID_ARGUMENT naming the file.
  static absl::StatusOr<PromptTemplate> Load(const std::string& path,
                                             const std::set<std::string>& allowed);
  std::string Render(const std::map<std::string, std::string>& values) const;
  const std::set<std::string>& placeholders() const { return used_; }

 private:
  std::vector<std::pair<bool, std::string>> parts_;  // (is placeholder, text or name)
  std::set<std::string> used_;
};

inline constexpr int kDefaultTokenBudget = 3000;

class PromptComposer {
 public:
  // Loads graph_describer.txt and task_questioner.txt from `template_dir`.
  static absl::StatusOr<PromptComposer> FromDirectory(const std::string& template_dir,
                                                      int default_budget = kDefaultTokenBudget);
  PromptComposer(PromptTemplate describer, PromptTemplate questioner, int default_budget)
      : describer_(std::move(describer)),
        questioner_(std::move(questioner)),
        default_budget_(default_budget) {}

  // INVALID_ARGUMENT if the robot is not on a node, an edge names an unknown node, or the budget
  // is negative.
  absl::StatusOr<ComposedPrompt> Compose(const PromptInput& input) const;

  static const std::set<std::string>& DescriberPlaceholders();
  static const std::set<std::string>& QuestionerPlaceholders();

 private:
  PromptTemplate describer_;
  PromptTemplate questioner_;
  int default_budget_;
};

// ~4 characters per token (a common estimate for English and numbers).
int EstimateTokens(const std::string& text);

}  // namespace helm

#endif  // HELM_SERVICES_PROMPT_PROMPT_CORE_H_
