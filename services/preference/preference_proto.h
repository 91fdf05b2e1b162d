// Proto <-> core conversions of the structured preference (helm.v1.StructuredPreference), shared
// by the adapters and client stubs of graph, llm_gateway and mission. The cores stay proto-free.
#ifndef HELM_SERVICES_PREFERENCE_PREFERENCE_PROTO_H_
#define HELM_SERVICES_PREFERENCE_PREFERENCE_PROTO_H_

#include "absl/status/statusor.h"
#include "helm/v1/types.pb.h"
#include "services/preference/preference.h"

namespace helm {

void ToProto(const StructuredPreference& p, v1::StructuredPreference* out);
// Converts only: UNSPECIFIED frame and shape read as extent and box, weight 0 as 1.
// INVALID_ARGUMENT naming `field` for a frame or shape value this version does not know. The
// content is checked by ValidatePreference in the core that takes it.
absl::StatusOr<StructuredPreference> FromProto(const v1::StructuredPreference& p,
                                               const char* field);

}  // namespace helm

#endif  // HELM_SERVICES_PREFERENCE_PREFERENCE_PROTO_H_
