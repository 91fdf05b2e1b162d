#include "services/prompt/prompt_proto.h"

#include "absl/strings/str_cat.h"
#include "common/rpc/convert.h"

namespace helm {

void ToProto(const ChatTurn& m, v1::ChatMessage* out) {
  out->set_role(m.role);
  out->set_content(m.content);
}

ChatTurn FromProto(const v1::ChatMessage& m) { return {m.role(), m.content()}; }

void ToProto(const PromptCandidate& c, v1::Candidate* out) {
  *out->mutable_position() = rpc::ToProto(c.position);
  out->set_utility(c.utility);
  out->set_distance_m(c.distance_m);
  out->set_visited(c.visited);
}

PromptCandidate FromProto(const v1::Candidate& c) {
  return {rpc::FromProto(c.position()), c.utility(), c.distance_m(), c.visited()};
}

void ToProto(const PromptNode& n, v1::GraphNode* out) {
  out->set_id(n.id);
  *out->mutable_position() = rpc::ToProto(n.position);
  out->set_utility(n.utility);
  out->set_visited(n.visited);
}

PromptNode FromProto(const v1::GraphNode& n) {
  return {n.id(), rpc::FromProto(n.position()), n.utility(), n.visited()};
}

absl::Status ReadRobotAndNodes(const v1::Point2& robot,
                               const google::protobuf::RepeatedPtrField<v1::GraphNode>& nodes,
                               Point2* robot_out, std::vector<PromptNode>* nodes_out) {
  *robot_out = rpc::FromProto(robot);
  if (absl::Status s = rpc::CheckPoint(*robot_out, "robot"); !s.ok()) return s;
  for (int k = 0; k < nodes.size(); ++k) {
    // A count of observable frontier points (types.proto).
    if (nodes[k].utility() < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("nodes[", k, "].utility: ", nodes[k].utility(), " is negative"));
    }
    nodes_out->push_back(FromProto(nodes[k]));
  }
  return rpc::CheckPoints(
      *nodes_out, [](const PromptNode& n) { return n.position; }, "nodes");
}

}  // namespace helm
