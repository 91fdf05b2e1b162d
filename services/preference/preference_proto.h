// Proto <-> core conversions of the structured preference (helm.v1.StructuredPreference), shared
// by the adapters and client stubs of graph, llm_gateway and mission. The cores stay proto-free.
#ifndef HELM_SERVICES_PREFERENCE_PREFERENCE_PROTO_H_
#define HELM_SERVICES_PREFERENCE_PREFERENCE_PROTO_H_

#include <optional>
#include <string>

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

// A request's optional structured preference: `out` gets FromProto(p, field) when `present`,
// nothing otherwise.
absl::Status ReadOptionalPreference(bool present, const v1::StructuredPreference& p,
                                    const char* field, std::optional<StructuredPreference>* out);

// A request's optional `preference_regions` (a preference resolved to world metres, see
// InWorldFrame): `out` gets it, with the request's words `text`, when `present`, nothing
// otherwise. INVALID_ARGUMENT naming the field ("preference_regions.stages[0].regions[1]: …") when
// it fails ValidatePreference or a region is not in the world frame, and when `text` fails
// CheckPreferenceText (over 4,000 bytes, not UTF-8, only whitespace: what no mission sends).
absl::Status ReadPreferenceRegions(bool present, const v1::StructuredPreference& p,
                                   const std::string& text,
                                   std::optional<StructuredPreference>* out);

}  // namespace helm

#endif  // HELM_SERVICES_PREFERENCE_PREFERENCE_PROTO_H_
