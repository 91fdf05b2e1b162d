// Asking a model for a structured preference and reading its answer: the system prompt (the frame
// and the region vocabulary), the JSON Schema of the answer, the request's response_format for
// each mode, and a strict reader of the answer. Pure functions, no I/O.
#ifndef HELM_SERVICES_LLM_GATEWAY_PREFERENCE_ANSWER_H_
#define HELM_SERVICES_LLM_GATEWAY_PREFERENCE_ANSWER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/preference/preference.h"
#include "services/prompt/prompt_core.h"

namespace helm {

// The JSON Schema of the answer (compact JSON text): {"stages": [{"regions": [region, ...]}, ...],
// "avoid": [region, ...], "avoid_revisit": bool, "prioritize_unknown": bool, "unused": [string]},
// every key required, no others; a region is {"name", "shape": "box", "frame": "extent" | "world",
// "x0", "y0", "x1", "y1"} or {"name", "shape": "disc", "cx", "cy", "radius"} (metres). Written
// for OpenAI's strict mode (no $ref, no numeric bounds: the reader checks those).
const std::string& PreferenceJsonSchema();

// The request's response_format for `mode` as JSON text: "json_schema" → {"type":
// "json_schema", "json_schema": {"name": "structured_preference", "schema": …, "strict": true}},
// "json_object" → {"type": "json_object"}, "none" → "" (no response_format).
std::string PreferenceResponseFormat(const std::string& mode);

// System prompt and the person's words. Unless `mode` is "json_schema", the system prompt also
// carries the schema itself.
std::vector<ChatTurn> PreferenceMessages(const std::string& text, const std::string& mode);

// Reads the model's answer (`content`, <think> blocks already removed; one ```json fence around it
// is allowed) for the preference `text`. INVALID_ARGUMENT whose message starts with what failed:
// "the answer is not JSON: …", "the answer does not fit the schema: <path>: …" (a missing,
// unknown or mistyped key, an unknown shape or frame) or "the answer's content is invalid: …"
// (ValidatePreference: ranges, empty stages, nothing named).
absl::StatusOr<StructuredPreference> ReadPreferenceAnswer(const std::string& content,
                                                          const std::string& text);

}  // namespace helm

#endif  // HELM_SERVICES_LLM_GATEWAY_PREFERENCE_ANSWER_H_
