#include "common/config.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "gtest/gtest.h"

namespace helm {
namespace {

TEST(ConfigTest, DefaultsFileEnvironmentAndFlagsInRisingPrecedence) {
  const std::string file =
      (std::filesystem::temp_directory_path() / "helm_config_test.yaml").string();
  std::ofstream(file) << "model: from-file\nretries: 5\nprog:\n  retries: 6\n";
  setenv("HELM_MODEL", "from-env", 1);
  setenv("HELM_TIMEOUT_MS", "", 1);  // empty counts as unset
  const char* argv[] = {"prog", "--config", file.c_str(), "--timeout-ms", "99"};
  absl::StatusOr<Config> c = Config::Load(
      "prog", {{"model", "m0"}, {"retries", "3"}, {"timeout_ms", "1"}, {"base_url", "u"}}, 5, argv);
  unsetenv("HELM_MODEL");
  unsetenv("HELM_TIMEOUT_MS");
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(c->Get("base_url"), "u");
  EXPECT_EQ(c->SourceOf("base_url"), "default");
  EXPECT_EQ(c->Get("retries"), "6");  // the program's section beats the top level
  EXPECT_EQ(c->Get("model"), "from-env");
  EXPECT_EQ(c->Get("timeout_ms"), "99");
  EXPECT_EQ(c->SourceOf("timeout_ms"), "flag");
  std::filesystem::remove(file);
}

TEST(ConfigTest, UnknownKeysAndBadNumbersAreErrorsNamingThem) {
  const char* argv[] = {"prog", "--colour=blue"};
  absl::StatusOr<Config> c = Config::Load("prog", {{"retries", "3"}}, 2, argv);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("colour"), std::string::npos) << c.status();
  const char* ok[] = {"prog", "--retries=many"};
  c = Config::Load("prog", {{"retries", "3"}}, 2, ok);
  ASSERT_TRUE(c.ok());
  EXPECT_NE(c->GetInt("retries", 0, 10).status().message().find("retries"), std::string::npos);
}

TEST(ConfigTest, BooleansReadTheUsualWordsAndRefuseOthers) {
  const char* argv[] = {"prog", "--a=TRUE", "--b=off", "--c=1", "--d=maybe"};
  absl::StatusOr<Config> c =
      Config::Load("prog", {{"a", "false"}, {"b", "true"}, {"c", "0"}, {"d", "no"}}, 5, argv);
  ASSERT_TRUE(c.ok()) << c.status();
  EXPECT_EQ(*c->GetBool("a"), true);
  EXPECT_EQ(*c->GetBool("b"), false);
  EXPECT_EQ(*c->GetBool("c"), true);
  absl::StatusOr<bool> d = c->GetBool("d");
  ASSERT_FALSE(d.ok());
  EXPECT_EQ(d.status().message(), "setting 'd' (flag) must be true or false, got 'maybe'");
}

TEST(ConfigTest, AConfigPathThatIsAFolderIsAnErrorNotAnAbort) {
  const std::string dir = ::testing::TempDir();
  const std::string flag = "--config=" + dir;
  const char* argv[] = {"prog", flag.c_str()};
  absl::StatusOr<Config> c = Config::Load("prog", {{"retries", "3"}}, 2, argv);
  ASSERT_EQ(c.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(c.status().message().find("not a regular file"), std::string::npos) << c.status();
}

TEST(ConfigTest, SecretsAreRedactedInTheDumpByWholeWords) {
  for (const char* k : {"llm_api_key", "auth_token", "password", "client_secret", "apikey"}) {
    EXPECT_TRUE(Config::IsSecretKey(k)) << k;
  }
  for (const char* k : {"max_tokens", "llm_api_key_file", "keyboard", "monkey_count", "model"}) {
    EXPECT_FALSE(Config::IsSecretKey(k)) << k;
  }
  const char* argv[] = {"prog", "--llm_api_key=sk-123456", "--max_tokens=77"};
  absl::StatusOr<Config> c =
      Config::Load("prog", {{"llm_api_key", ""}, {"max_tokens", "1"}}, 3, argv);
  ASSERT_TRUE(c.ok());
  const std::string dump = c->Dump();
  EXPECT_EQ(dump.find("sk-123456"), std::string::npos) << dump;
  EXPECT_NE(dump.find("llm_api_key=<redacted>"), std::string::npos) << dump;
  EXPECT_NE(dump.find("max_tokens=77"), std::string::npos) << dump;
}

TEST(ConfigTest, APasswordInAUrlIsRedactedInTheDump) {
  const char* argv[] = {"prog", "--base_url=https://bob:hunter2@llm.example/v1",
                        "--other=http://host/a@b", "--plain=me@example.org"};
  absl::StatusOr<Config> c =
      Config::Load("prog", {{"base_url", ""}, {"other", ""}, {"plain", ""}}, 4, argv);
  ASSERT_TRUE(c.ok()) << c.status();
  const std::string dump = c->Dump();
  EXPECT_EQ(dump.find("hunter2"), std::string::npos) << dump;
  EXPECT_NE(dump.find("base_url=https://<redacted>@llm.example/v1"), std::string::npos) << dump;
  EXPECT_NE(dump.find("other=http://host/a@b"), std::string::npos) << dump;  // '@' in the path
  EXPECT_NE(dump.find("plain=me@example.org"), std::string::npos) << dump;   // not a URL
}

}  // namespace
}  // namespace helm
