#include "common/config.h"

#include <cstdlib>
#include <filesystem>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "yaml-cpp/yaml.h"

namespace helm {
namespace {

const std::string kEmpty;

absl::Status ApplyYamlMap(const YAML::Node& node, const std::string& where,
                          const std::map<std::string, std::string>& defaults,
                          const std::string& program, std::map<std::string, std::string>* values,
                          std::map<std::string, std::string>* sources) {
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (kv.second.IsMap()) continue;  // a section; handled by the caller
    if (!defaults.count(key)) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": unknown key '", key, "' for ", program));
    }
    if (!kv.second.IsScalar()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": key '", key, "' must be a single value"));
    }
    (*values)[key] = kv.second.as<std::string>();
    (*sources)[key] = "file";
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<Config> Config::Load(const std::string& program,
                                    const std::map<std::string, std::string>& defaults, int argc,
                                    const char* const* argv) {
  Config c;
  c.values_ = defaults;
  for (const auto& [k, v] : defaults) c.sources_[k] = "default";

  // Flags first pass: find --config.
  std::string file;
  if (const char* env = std::getenv("HELM_CONFIG")) file = env;
  std::vector<std::pair<std::string, std::string>> flags;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (!absl::StartsWith(a, "--")) {
      return absl::InvalidArgumentError(
          absl::StrCat("unexpected argument '", a, "'; flags look like --key=value"));
    }
    a = a.substr(2);
    std::string value;
    if (const size_t eq = a.find('='); eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      return absl::InvalidArgumentError(absl::StrCat("flag --", a, " needs a value"));
    }
    a = absl::StrReplaceAll(a, {{"-", "_"}});
    if (a == "config") {
      file = value;
      continue;
    }
    flags.emplace_back(a, value);
  }

  if (!file.empty()) {
    YAML::Node root;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(file, ec) && std::filesystem::exists(file, ec)) {
      return absl::InvalidArgumentError(
          absl::StrCat("cannot read config file '", file, "': not a regular file"));
    }
    try {
      root = YAML::LoadFile(file);
    } catch (const YAML::Exception& e) {
      return absl::InvalidArgumentError(
          absl::StrCat("cannot read config file '", file, "': ", e.what()));
    } catch (const std::exception& e) {  // an I/O error under the parser (std::ios_base::failure)
      return absl::InvalidArgumentError(
          absl::StrCat("cannot read config file '", file, "': ", e.what()));
    }
    if (root && !root.IsNull()) {
      if (!root.IsMap()) {
        return absl::InvalidArgumentError(
            absl::StrCat("config file '", file, "' must be a YAML mapping of key: value"));
      }
      try {
        if (absl::Status s = ApplyYamlMap(root, file, defaults, program, &c.values_, &c.sources_);
            !s.ok()) {
          return s;
        }
        if (root[program] && root[program].IsMap()) {
          if (absl::Status s = ApplyYamlMap(root[program], absl::StrCat(file, " [", program, "]"),
                                            defaults, program, &c.values_, &c.sources_);
              !s.ok()) {
            return s;
          }
        }
      } catch (const YAML::Exception& e) {
        return absl::InvalidArgumentError(absl::StrCat("config file '", file, "': ", e.what()));
      }
    }
  }

  for (const auto& [key, v] : defaults) {
    const std::string name = absl::StrCat("HELM_", absl::AsciiStrToUpper(key));
    // A variable that is set but empty counts as unset (compose passes "${X:-}" through).
    if (const char* env = std::getenv(name.c_str()); env != nullptr && *env != '\0') {
      c.values_[key] = env;
      c.sources_[key] = "env";
    }
  }
  for (const auto& [key, value] : flags) {
    if (!defaults.count(key)) {
      std::string known;
      for (const auto& [k, v] : defaults) absl::StrAppend(&known, known.empty() ? "" : ", ", k);
      return absl::InvalidArgumentError(
          absl::StrCat("unknown flag --", key, " for ", program, "; known: ", known, ", config"));
    }
    c.values_[key] = value;
    c.sources_[key] = "flag";
  }
  return c;
}

const std::string& Config::Get(const std::string& key) const {
  auto it = values_.find(key);
  return it == values_.end() ? kEmpty : it->second;
}

absl::StatusOr<int> Config::GetInt(const std::string& key, int lo, int hi) const {
  int v = 0;
  if (!absl::SimpleAtoi(Get(key), &v) || v < lo || v > hi) {
    return absl::InvalidArgumentError(absl::StrCat("setting '", key, "' (", SourceOf(key),
                                                   ") must be an integer in [", lo, ", ", hi,
                                                   "], got '", Get(key), "'"));
  }
  return v;
}

absl::StatusOr<double> Config::GetDouble(const std::string& key) const {
  double v = 0;
  if (!absl::SimpleAtod(Get(key), &v)) {
    return absl::InvalidArgumentError(absl::StrCat("setting '", key, "' (", SourceOf(key),
                                                   ") must be a number, got '", Get(key), "'"));
  }
  return v;
}

absl::StatusOr<bool> Config::GetBool(const std::string& key) const {
  const std::string v = absl::AsciiStrToLower(Get(key));
  if (v == "true" || v == "yes" || v == "on" || v == "1") return true;
  if (v == "false" || v == "no" || v == "off" || v == "0") return false;
  return absl::InvalidArgumentError(absl::StrCat("setting '", key, "' (", SourceOf(key),
                                                 ") must be true or false, got '", Get(key), "'"));
}

const std::string& Config::SourceOf(const std::string& key) const {
  auto it = sources_.find(key);
  return it == sources_.end() ? kEmpty : it->second;
}

bool Config::IsSecretKey(const std::string& key) {
  // By whole snake_case words: "llm_api_key" and "auth_token" are secret, "max_tokens" is not,
  // and a "..._file" key names where a secret is, which is not one.
  const std::vector<std::string> words = absl::StrSplit(absl::AsciiStrToLower(key), '_');
  if (words.empty() || words.back() == "file") return false;
  for (const std::string& w : words) {
    if (w == "key" || w == "apikey" || w == "token" || w == "secret" || w == "password") {
      return true;
    }
  }
  return false;
}

namespace {

// "scheme://user:password@host/…" → "scheme://<redacted>@host/…" (a password in a URL value).
std::string WithoutUrlCredentials(const std::string& v) {
  const size_t scheme = v.find("://");
  if (scheme == std::string::npos) return v;
  const size_t host = scheme + 3;
  const size_t end = v.find_first_of("/?#", host);
  const size_t at = v.rfind('@', end == std::string::npos ? std::string::npos : end - 1);
  if (at == std::string::npos || at < host) return v;
  return absl::StrCat(v.substr(0, host), "<redacted>", v.substr(at));
}

}  // namespace

std::string Config::Dump() const {
  std::string out;
  for (const auto& [k, v] : values_) {
    absl::StrAppend(&out, k, "=",
                    IsSecretKey(k) && !v.empty() ? "<redacted>" : WithoutUrlCredentials(v), " (",
                    SourceOf(k), ")\n");
  }
  return out;
}

}  // namespace helm
