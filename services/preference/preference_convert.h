// Proto ⇄ core for a preference resolved to the world frame (helm.v1.WorldPreference), shared by
// the prompt and llm_gateway adapters and the mission's client stubs.
#ifndef HELM_SERVICES_PREFERENCE_PREFERENCE_CONVERT_H_
#define HELM_SERVICES_PREFERENCE_PREFERENCE_CONVERT_H_

#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "helm/v1/types.pb.h"
#include "services/preference/preference.h"

namespace helm {

// `world` has its regions in the world frame (InWorldFrame); the text is not part of the message
// (the requests carry it beside it).
void ToProto(const StructuredPreference& world, v1::WorldPreference* out);
// Every region comes back in the world frame. INVALID_ARGUMENT naming the field (under `field`)
// for a region without a box or disc, a box with x0 > x1 or y0 > y1, a disc without a positive
// radius, a coordinate that is not finite, or a stage without regions.
absl::StatusOr<StructuredPreference> FromProto(const v1::WorldPreference& p,
                                               const std::string& field);
// A request's optional `preference_regions` field: `out` gets them (their text `text`, the
// request's words) when `present`, nothing otherwise. The errors of FromProto.
absl::Status ReadPreferenceRegions(bool present, const v1::WorldPreference& p,
                                   const std::string& text,
                                   std::optional<StructuredPreference>* out);

}  // namespace helm

#endif  // HELM_SERVICES_PREFERENCE_PREFERENCE_CONVERT_H_
