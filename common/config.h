// Process configuration: built-in defaults < YAML file < HELM_* environment variables < flags.
//
// Keys are flat snake_case names ("port", "metrics_port", "simulation_address"). A YAML file
// (--config FILE or HELM_CONFIG) may hold them at the top level and, per program, in a section
// named after it (`mission: {port: 50051}`), which wins over the top level. The environment
// variable of key "metrics_port" is HELM_METRICS_PORT; the flag is --metrics_port=9101 (or
// --metrics-port 9101). An empty environment variable counts as unset. Only known keys (those
// with a default) are accepted.
#ifndef HELM_COMMON_CONFIG_H_
#define HELM_COMMON_CONFIG_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace helm {

class Config {
 public:
  // Builds the configuration of `program` from `defaults` and the sources above. Errors
  // (INVALID_ARGUMENT, naming the key, file or flag): an unreadable or malformed YAML file, an
  // unknown key anywhere, a flag without a value.
  static absl::StatusOr<Config> Load(const std::string& program,
                                     const std::map<std::string, std::string>& defaults, int argc,
                                     const char* const* argv);

  const std::string& Get(const std::string& key) const;  // "" for an unknown key
  // INVALID_ARGUMENT naming the key if the value is not an integer in [lo, hi].
  absl::StatusOr<int> GetInt(const std::string& key, int lo, int hi) const;
  absl::StatusOr<double> GetDouble(const std::string& key) const;
  // true/false, yes/no, on/off, 1/0 (any case); INVALID_ARGUMENT naming the key otherwise.
  absl::StatusOr<bool> GetBool(const std::string& key) const;
  // Where each value came from: "default", "file", "env" or "flag".
  const std::string& SourceOf(const std::string& key) const;
  // "key=value (source)" lines; values of keys that look secret (a snake_case word key, apikey,
  // token, secret or password, and not ending in _file) are redacted.
  std::string Dump() const;
  // True for the secret-looking keys Dump redacts.
  static bool IsSecretKey(const std::string& key);

 private:
  std::map<std::string, std::string> values_;
  std::map<std::string, std::string> sources_;
};

}  // namespace helm

#endif  // HELM_COMMON_CONFIG_H_
