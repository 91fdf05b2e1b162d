// Small helpers shared by the command-line tools: strict integer flags and error exits.
#ifndef HELM_TOOLS_CLI_FLAGS_H_
#define HELM_TOOLS_CLI_FLAGS_H_

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <string>
#include <string_view>
#include <system_error>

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
// `with_values` and a value follows (`next`, the argument after it; nullptr at the end), else what
// is wrong — a stray word, an option not known, or a known one missing its value. A value that is
// empty or starts with "--" counts as missing: `--json --quiet` would otherwise write a file named
// "--quiet", and `--json ""` would quietly mean no file (a negative number, "-1", is a value).
inline std::string ArgumentProblem(const std::string& a, const char* next,
                                   std::initializer_list<std::string_view> with_values) {
  if (a.rfind("--", 0) != 0) {
    return "unexpected argument '" + a + "' (options start with --; see --help)";
  }
  if (std::find(with_values.begin(), with_values.end(), a) == with_values.end()) {
    return "unknown option '" + a + "' (see --help)";
  }
  if (next == nullptr) return "option " + a + " needs a value (see --help)";
  const std::string_view v = next;
  if (v.empty()) return "option " + a + " needs a value, got an empty one (see --help)";
  if (v.rfind("--", 0) == 0) {
    return "option " + a + " needs a value, got the option '" + std::string(v) + "' (see --help)";
  }
  return "";
}

// Why `path` (the value of option `flag`) cannot take an output file: "" when it can, else that it
// is a folder or cannot be created, with the system's reason. Checked before the work that the
// file is written after, so that a typo does not cost the run; leaves no file that was not there.
inline std::string OutputFileProblem(const std::string& flag, const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return flag + ": '" + path + "' is a folder; give a file name";
  }
  const bool existed = std::filesystem::exists(path, ec);
  {
    std::ofstream probe(path, std::ios::app);  // app: an existing file stays as it is
    if (!probe) return flag + ": cannot write '" + path + "': " + std::strerror(errno);
  }
  if (!existed) std::filesystem::remove(path, ec);
  return "";
}

// Prints "PROGRAM: message" on stderr and returns `code` (2 = bad arguments, 1 = runtime error).
inline int Fail(const char* program, const std::string& message, int code = 2) {
  std::cerr << program << ": " << message << "\n";
  return code;
}

}  // namespace helm::cli

#endif  // HELM_TOOLS_CLI_FLAGS_H_
