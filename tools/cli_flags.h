// Small helpers shared by the command-line tools: strict integer flags and error exits.
#ifndef HELM_TOOLS_CLI_FLAGS_H_
#define HELM_TOOLS_CLI_FLAGS_H_

#include <algorithm>
#include <charconv>
#include <initializer_list>
#include <iostream>
#include <string>
#include <string_view>

namespace helm::cli {

// Parses all of `s` as an integer in [lo, hi]; false (and *out untouched) otherwise.
inline bool ParseInt(const std::string& s, long long lo, long long hi, long long* out) {
  long long v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || v < lo || v > hi) return false;
  *out = v;
  return true;
}

// Why argument `a` cannot be taken where an option was expected: "" when it is one of
// `with_values` and a value follows (`has_value`), else what is wrong — a stray word, an option
// not known, or a known one missing its value.
inline std::string ArgumentProblem(const std::string& a, bool has_value,
                                   std::initializer_list<std::string_view> with_values) {
  if (a.rfind("--", 0) != 0) {
    return "unexpected argument '" + a + "' (options start with --; see --help)";
  }
  if (std::find(with_values.begin(), with_values.end(), a) == with_values.end()) {
    return "unknown option '" + a + "' (see --help)";
  }
  if (!has_value) return "option " + a + " needs a value (see --help)";
  return "";
}

// Prints "PROGRAM: message" on stderr and returns `code` (2 = bad arguments, 1 = runtime error).
inline int Fail(const char* program, const std::string& message, int code = 2) {
  std::cerr << program << ": " << message << "\n";
  return code;
}

}  // namespace helm::cli

#endif  // HELM_TOOLS_CLI_FLAGS_H_
