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
  pid_t graph = StartGraph(port);
  ASSERT_GT(graph, 0);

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
  auto graph_port = GrpcGraph(channel("127.0.0.1:" + std::to_string(port)), 1000);
  MissionManager manager({sim.get(), map.get(), graph_port.get()}, {.retry_ms = 50});

  MissionSpec spec;
  spec.world.seed = 12;
  spec.planner = "nearest";
  spec.step_interval_ms = 10;  // the kill lands mid-mission
  absl::StatusOr<std::string> id = manager.Start(spec);
  ASSERT_TRUE(id.ok());
  for (int i = 0; i < 1000 && manager.Get(*id)->step < 20; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GE(manager.Get(*id)->step, 20) << manager.Get(*id)->message;

  ASSERT_EQ(kill(graph, SIGKILL), 0);
  waitpid(graph, nullptr, 0);
  bool degraded = false;
  for (int i = 0; i < 300 && !degraded; ++i) {
    const MissionSnapshot s = *manager.Get(*id);
    degraded = s.state == MissionState::kDegraded;
    if (degraded) {
      EXPECT_NE(s.message.find("graph unreachable"), std::string::npos) << s.message;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_TRUE(degraded);
  const int step_down = manager.Get(*id)->step;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_EQ(manager.Get(*id)->step, step_down);  // waits, does not spin through steps

  graph = StartGraph(port);  // a fresh process: it knows nothing of the mission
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
  kill(graph, SIGTERM);
  int status = 0;
  waitpid(graph, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "graceful shutdown on SIGTERM";
}

}  // namespace
}  // namespace helm
