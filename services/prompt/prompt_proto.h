// Proto <-> core conversions of the prompt's pieces (chat turns, candidates, graph nodes), shared
// by the adapters of prompt, llm_gateway and mission. The cores stay proto-free.
#ifndef HELM_SERVICES_PROMPT_PROMPT_PROTO_H_
#define HELM_SERVICES_PROMPT_PROMPT_PROTO_H_

#include <vector>

#include "absl/status/status.h"
#include "helm/v1/types.pb.h"
#include "services/prompt/prompt_core.h"

namespace helm {

void ToProto(const ChatTurn& m, v1::ChatMessage* out);
ChatTurn FromProto(const v1::ChatMessage& m);
void ToProto(const PromptCandidate& c, v1::Candidate* out);
PromptCandidate FromProto(const v1::Candidate& c);
void ToProto(const PromptNode& n, v1::GraphNode* out);
PromptNode FromProto(const v1::GraphNode& n);
// The robot and the graph's nodes of a Compose or Decide request, each position checked
// (rpc::CheckPoint: "robot", "nodes[i]").
absl::Status ReadRobotAndNodes(const v1::Point2& robot,
                               const google::protobuf::RepeatedPtrField<v1::GraphNode>& nodes,
                               Point2* robot_out, std::vector<PromptNode>* nodes_out);

}  // namespace helm

#endif  // HELM_SERVICES_PROMPT_PROMPT_PROTO_H_
