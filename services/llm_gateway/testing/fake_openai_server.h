// Test helper: a real HTTP/1.1 server on loopback that plays an OpenAI-compatible endpoint from a
// script — one reply per request, in order (the last one repeats) — and records what it was sent.
// Each reply may be delayed or be a connection closed without an answer. Header-only; for tests.
#ifndef HELM_SERVICES_LLM_GATEWAY_TESTING_FAKE_OPENAI_SERVER_H_
#define HELM_SERVICES_LLM_GATEWAY_TESTING_FAKE_OPENAI_SERVER_H_

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace helm::test_support {

struct FakeReply {
  int status = 200;
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
  int delay_ms = 0;      // before answering
  bool hang_up = false;  // close the connection without an answer
};

// A chat completion whose message has `content` (and `reasoning_content` if not empty).
inline FakeReply Completion(const std::string& content, const std::string& reasoning = "",
                            int prompt_tokens = 120, int completion_tokens = 30) {
  auto quote = [](const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (c == '\n') {
        out += "\\n";
      } else {
        out += c;
      }
    }
    return out + "\"";
  };
  std::string message = absl::StrCat("{\"role\":\"assistant\",\"content\":", quote(content));
  if (!reasoning.empty()) absl::StrAppend(&message, ",\"reasoning_content\":", quote(reasoning));
  message += "}";
  return {200,
          absl::StrCat("{\"id\":\"fake\",\"object\":\"chat.completion\",\"choices\":[{\"index\":0,"
                       "\"message\":",
                       message, ",\"finish_reason\":\"stop\"}],\"usage\":{\"prompt_tokens\":",
                       prompt_tokens, ",\"completion_tokens\":", completion_tokens,
                       ",\"total_tokens\":", prompt_tokens + completion_tokens, "}}")};
}

class FakeOpenAiServer {
 public:
  struct Request {
    std::string head;  // request line and headers
    std::string body;
  };

  using Responder = std::function<FakeReply(const Request&)>;

  explicit FakeOpenAiServer(std::vector<FakeReply> script) : script_(std::move(script)) {
    Listen();
  }
  // Every request answered by `responder` (a model stand-in that reads the prompt).
  explicit FakeOpenAiServer(Responder responder) : responder_(std::move(responder)) { Listen(); }

 private:
  void Listen() {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    int one = 1;
    setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    if (bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(fd_, 16) != 0) {
      std::abort();
    }
    socklen_t len = sizeof a;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { Serve(); });
  }

 public:
  ~FakeOpenAiServer() {
    stop_ = true;
    thread_.join();
    close(fd_);
  }

  int port() const { return port_; }
  std::string base_url() const { return absl::StrCat("http://127.0.0.1:", port_, "/v1"); }
  std::vector<Request> requests() const {
    std::lock_guard<std::mutex> l(mu_);
    return requests_;
  }

 private:
  void Serve() {
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 20) <= 0) continue;
      const int c = accept(fd_, nullptr, nullptr);
      if (c < 0) continue;
      Handle(c);
      close(c);
    }
  }

  // Reads one request; answers it from the script.
  void Handle(int c) {
    std::string data;
    size_t header_end = std::string::npos;
    size_t content_length = 0;
    char buf[65536];
    while (!stop_) {
      if (header_end != std::string::npos && data.size() >= header_end + 4 + content_length) break;
      pollfd p{c, POLLIN, 0};
      if (poll(&p, 1, 20) <= 0) continue;
      const ssize_t n = read(c, buf, sizeof buf);
      if (n <= 0) return;
      data.append(buf, n);
      if (header_end == std::string::npos &&
          (header_end = data.find("\r\n\r\n")) != std::string::npos) {
        for (absl::string_view line : absl::StrSplit(data.substr(0, header_end), "\r\n")) {
          if (absl::StartsWithIgnoreCase(line, "content-length:")) {
            (void)absl::SimpleAtoi(absl::StripAsciiWhitespace(line.substr(15)), &content_length);
          }
        }
      }
    }
    if (header_end == std::string::npos) return;
    FakeReply reply;
    {
      std::lock_guard<std::mutex> l(mu_);
      requests_.push_back({data.substr(0, header_end), data.substr(header_end + 4)});
      if (responder_) {
        reply = responder_(requests_.back());
      } else {
        reply =
            script_.empty() ? FakeReply{500, "{}"} : script_[std::min(next_++, script_.size() - 1)];
      }
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(reply.delay_ms);
    while (!stop_ && std::chrono::steady_clock::now() < until) {
      // A client that gave up (timed out) closes its end: stop waiting for it.
      pollfd p{c, POLLIN, 0};
      char peek;
      if (poll(&p, 1, 5) > 0 && recv(c, &peek, 1, MSG_PEEK | MSG_DONTWAIT) == 0) return;
    }
    if (reply.hang_up || stop_) return;
    std::string out =
        absl::StrCat("HTTP/1.1 ", reply.status, " Scripted\r\n",
                     "Content-Type: application/json\r\nContent-Length: ", reply.body.size(),
                     "\r\nConnection: close\r\n");
    for (const auto& [k, v] : reply.headers) absl::StrAppend(&out, k, ": ", v, "\r\n");
    absl::StrAppend(&out, "\r\n", reply.body);
    size_t sent = 0;
    while (sent < out.size() && !stop_) {
      const ssize_t n = send(c, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return;  // the client went away (e.g. it stopped reading a huge body)
      sent += n;
    }
  }

  std::vector<FakeReply> script_;
  Responder responder_;
  size_t next_ = 0;
  mutable std::mutex mu_;
  std::vector<Request> requests_;
  int fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace helm::test_support

#endif  // HELM_SERVICES_LLM_GATEWAY_TESTING_FAKE_OPENAI_SERVER_H_
