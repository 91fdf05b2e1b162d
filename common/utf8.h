// Text from bytes of unknown origin (an endpoint's reply, a model's answer) for a proto `string`
// field, which must hold valid UTF-8: a receiver refuses the whole message otherwise.
#ifndef HELM_COMMON_UTF8_H_
#define HELM_COMMON_UTF8_H_

#include <cstddef>
#include <string>
#include <string_view>

namespace helm {

// At most `max_bytes` bytes of `s`, cut before a character rather than inside it; every byte that
// is not part of a well-formed UTF-8 sequence (RFC 3629: no overlong forms, surrogates or code
// points above U+10FFFF) becomes '?'.
std::string Utf8Prefix(std::string_view s, size_t max_bytes = std::string_view::npos);

// `s` for a message that quotes what a caller sent: Utf8Prefix(s, max_bytes), with "…" where it
// was cut (a 9,000-character name would otherwise fill the message, and a status message over
// about 8 KB does not fit gRPC's metadata: the caller would get RESOURCE_EXHAUSTED instead).
std::string Utf8Abbrev(std::string_view s, size_t max_bytes = 60);

// `s` for a log line or a status message that quotes text from outside (an endpoint's reply): as
// Utf8Prefix(s, max_bytes), with every control character (C0, DEL) written as an escape ("\\n",
// "\\x1b"), so that the text cannot start a line of its own in a log or move a terminal's cursor.
std::string Printable(std::string_view s, size_t max_bytes = std::string_view::npos);

}  // namespace helm

#endif  // HELM_COMMON_UTF8_H_
