// Small helpers shared by the command-line tools: strict integer flags and error exits.
#ifndef HELM_TOOLS_CLI_FLAGS_H_
#define HELM_TOOLS_CLI_FLAGS_H_

#include <charconv>
#include <iostream>
#include <string>

namespace helm::cli {

// Parses all of `s` as an integer in [lo, hi]; false (and *out untouched) otherwise.
inline bool ParseInt(const std::string& s, long long lo, long long hi, long long* out) {
  long long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || v < lo || v > hi) return false;
  *out = v;
  return true;
}

// Prints "PROGRAM: message" on stderr and returns `code` (2 = bad arguments, 1 = runtime error).
inline int Fail(const char* program, const std::string& message, int code = 2) {
  std::cerr << program << ": " << message << "\n";
  return code;
}

}  // namespace helm::cli

#endif  // HELM_TOOLS_CLI_FLAGS_H_
