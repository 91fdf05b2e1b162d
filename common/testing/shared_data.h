// Test helpers for the shared data folder beside the repository (../shared: the DARE maps and
// the reference traces). Tests that need it skip cleanly when HELM_SHARED_DIR is unset or the
// folder lacks the data. Header-only; for tests.
#ifndef HELM_COMMON_TESTING_SHARED_DATA_H_
#define HELM_COMMON_TESTING_SHARED_DATA_H_

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "gtest/gtest.h"

namespace helm::shared_data {

// The shared folder (HELM_SHARED_DIR) if it is set and holds spec/reference and maps/dare_train.
inline std::optional<std::filesystem::path> SharedDir() {
  const char* dir = std::getenv("HELM_SHARED_DIR");
  if (dir == nullptr || *dir == '\0') return std::nullopt;
  const std::filesystem::path p(dir);
  std::error_code ec;
  if (!std::filesystem::is_directory(p / "spec" / "reference", ec) ||
      !std::filesystem::is_directory(p / "maps" / "dare_train", ec)) {
    return std::nullopt;
  }
  return p;
}

// A CSV file as rows of fields; '\r' (the reference files use CRLF) is stripped, blank lines
// skipped. No quoting: the reference files have none.
inline std::vector<std::vector<std::string>> ReadCsv(const std::filesystem::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    rows.push_back(absl::StrSplit(line, ','));
  }
  return rows;
}

}  // namespace helm::shared_data

// Declares `var` (a std::filesystem::path) or skips the test when the shared data is absent.
#define HELM_REQUIRE_SHARED(var)                                                     \
  const std::optional<std::filesystem::path> var = ::helm::shared_data::SharedDir(); \
  if (!var) {                                                                        \
    GTEST_SKIP() << "HELM_SHARED_DIR unset or without spec/reference and maps";      \
  }

#endif  // HELM_COMMON_TESTING_SHARED_DATA_H_
