// A real service process is killed (SIGKILL) mid-mission and started again on the same port: the
// mission goes DEGRADED with the reason, does not spin, rebuilds the new process's session from
// its history when it is back, and finishes.
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>
#include <thread>

#include "common/rpc/server.h"
#include "gtest/gtest.h"
#include "services/mapping/mapping_service.h"
#include "services/mission/grpc_ports.h"
#include "services/mission/mission_manager.h"
#include "services/simulation/simulation_service.h"

namespace helm {
namespace {

int FreePort() {
  // Bind port 0 through a throwaway gRPC server and read the port back.
  SimulationCore core;
  SimulationService svc(&core);
  auto s = rpc::RpcServer::Start(
      {.name = "probe", .host = "127.0.0.1", .port = 0, .metrics_port = -1}, {&svc}, nullptr);
  return s.ok() ? (*s)->port() : 0;
}

// Kills (SIGKILL) and reaps the child on the way out, so that a failed assertion leaves no
// helm-graph process behind.
struct Child {
  pid_t pid = -1;
  ~Child() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

// Whether `channel` connects within 30 s (the child process starting up).
bool Connects(const std::shared_ptr<grpc::Channel>& channel) {
  return channel->WaitForConnected(std::chrono::system_clock::now() + std::chrono::seconds(30));
}

// Whether `done` holds within 30 s (polled every 10 ms).
template <typename F>
bool Eventually(F&& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

pid_t StartGraph(int port) {
  const std::string bin = std::string(HELM_BIN_DIR) + "/helm-graph";
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string p = std::to_string(port);
    execl(bin.c_str(), bin.c_str(), "--port", p.c_str(), "--metrics_port", "-1", "--log_level",
          "warn", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

TEST(ProcessRestartTest, KilledGraphServiceIsRebuiltAndTheMissionFinishes) {
  const int port = FreePort();
  ASSERT_GT(port, 0);
  Child graph{StartGraph(port)};
  ASSERT_GT(graph.pid, 0);

  SimulationCore sim_core;
  MappingCore map_core;
  SimulationService sim_service(&sim_core);
  MappingService map_service(&map_core);
  auto sim_server = rpc::RpcServer::Start(
      {.name = "simulation", .host = "127.0.0.1", .port = 0, .metrics_port = -1}, {&sim_service},
      nullptr);
  auto map_server =
      rpc::RpcServer::Start({.name = "mapping", .host = "127.0.0.1", .port = 0, .metrics_port = -1},
                            {&map_service}, nullptr);
  ASSERT_TRUE(sim_server.ok() && map_server.ok());
  auto channel = [](const std::string& a) {
    return grpc::CreateChannel(a, grpc::InsecureChannelCredentials());
  };
  auto sim = GrpcSimulation(channel((*sim_server)->address()), 5000);
  auto map = GrpcMapping(channel((*map_server)->address()), 5000);
  const std::shared_ptr<grpc::Channel> graph_channel = channel("127.0.0.1:" + std::to_string(port));
  ASSERT_TRUE(Connects(graph_channel)) << "helm-graph did not start listening on " << port;
  auto graph_port = GrpcGraph(graph_channel, 10000);
  MissionManager manager({sim.get(), map.get(), graph_port.get()}, {.retry_ms = 50});

  MissionSpec spec;
  spec.world.seed = 12;
  spec.planner = "nearest";
  spec.step_interval_ms = 10;  // the kill lands mid-mission
  absl::StatusOr<std::string> id = manager.Start(spec);
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(Eventually([&] { return manager.Get(*id)->step >= 20; }))
      << manager.Get(*id)->message;

  ASSERT_EQ(kill(graph.pid, SIGKILL), 0);
  waitpid(graph.pid, nullptr, 0);
  graph.pid = -1;
  ASSERT_TRUE(Eventually([&] { return manager.Get(*id)->state == MissionState::kDegraded; }));
  EXPECT_NE(manager.Get(*id)->message.find("graph unreachable"), std::string::npos)
      << manager.Get(*id)->message;
  const int step_down = manager.Get(*id)->step;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(manager.Get(*id)->step, step_down);  // waits, does not spin through steps

  graph.pid = StartGraph(port);  // a fresh process: it knows nothing of the mission
  ASSERT_GT(graph.pid, 0);
  ASSERT_TRUE(manager.WaitUntilEnded(*id, 120000));
  const MissionSnapshot done = *manager.Get(*id);
  EXPECT_EQ(done.state, MissionState::kSucceeded) << done.message;
  EXPECT_GT(done.step, step_down);
  bool ended = false;
  auto events = manager.Events(*id, 0, &ended);
  bool rebuilt = false;
  for (const MissionEvent& e : *events) {
    rebuilt |= e.message.find("graph lost the mission's session") != std::string::npos;
  }
  EXPECT_TRUE(rebuilt);
  kill(graph.pid, SIGTERM);
  int status = 0;
  waitpid(graph.pid, &status, 0);
  graph.pid = -1;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "graceful shutdown on SIGTERM";
}

}  // namespace
}  // namespace helm
