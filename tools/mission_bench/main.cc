// helm-mission-bench: the cost of the microservice split. Runs the same missions through the
// mission manager twice — with in-process ports, and over gRPC to simulation/mapping/graph
// servers on loopback — and prints the wall times, their ratio, and whether the trajectories match.
#include <chrono>
#include <iostream>

#include "absl/strings/str_format.h"
#include "common/rpc/server.h"
#include "services/graph/graph_service.h"
#include "services/mapping/mapping_service.h"
#include "services/mission/grpc_ports.h"
#include "services/mission/mission_manager.h"
#include "services/simulation/simulation_service.h"
#include "spdlog/spdlog.h"
#include "tools/cli_flags.h"

namespace {

constexpr char kUsage[] = R"(helm-mission-bench — in-process vs gRPC mission wall time

Usage: helm-mission-bench [--generate N] [--seed S] [--planner NAME]
  --generate N   missions on N procedural dungeons, seeds S..S+N-1 (default 5)
  --seed S       first dungeon seed (default 1)
  --planner P    nearest, greedy, tare_local or optimal (default tare_local)
)";

struct Run {
  double wall_s = 0;
  std::vector<double> distances;
  std::vector<int> steps;
};

Run RunMissions(helm::MissionManager& manager, int n, uint64_t seed, const std::string& planner) {
  Run run;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    helm::MissionSpec spec;
    spec.world.seed = seed + i;
    spec.planner = planner;
    absl::StatusOr<std::string> id = manager.Start(spec);
    if (!id.ok() || !manager.WaitUntilEnded(*id, 600000)) {
      std::cerr << "mission failed to run: " << (id.ok() ? "timeout" : id.status().ToString())
                << "\n";
      std::exit(1);
    }
    absl::StatusOr<helm::MissionSnapshot> s = manager.Get(*id);
    run.distances.push_back(s->travel_distance);
    run.steps.push_back(s->step);
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace helm;
  long long n = 5, seed = 1;
  std::string planner = "tare_local";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (i + 1 >= argc) return cli::Fail("helm-mission-bench", "option " + a + " needs a value");
    const std::string v = argv[++i];
    if (a == "--planner") {
      planner = v;
    } else if ((a == "--generate" && cli::ParseInt(v, 1, 1000, &n)) ||
               (a == "--seed" && cli::ParseInt(v, 0, 1LL << 62, &seed))) {
    } else {
      return cli::Fail("helm-mission-bench", "bad option or value: " + a + " " + v);
    }
  }
  spdlog::set_level(spdlog::level::warn);

  SimulationCore sim_core;
  MappingCore map_core;
  GraphCore graph_core;
  Run local;
  {
    auto sim = InProcessSimulation(&sim_core);
    auto map = InProcessMapping(&map_core);
    auto graph = InProcessGraph(&graph_core);
    MissionManager manager({sim.get(), map.get(), graph.get()});
    local = RunMissions(manager, static_cast<int>(n), seed, planner);
  }
  Run remote;
  {
    SimulationService sim_service(&sim_core);
    MappingService map_service(&map_core);
    GraphService graph_service(&graph_core);
    auto metrics = std::make_shared<rpc::Metrics>("bench");
    std::vector<std::unique_ptr<rpc::RpcServer>> servers;
    for (grpc::Service* s :
         std::vector<grpc::Service*>{&sim_service, &map_service, &graph_service}) {
      absl::StatusOr<std::unique_ptr<rpc::RpcServer>> server = rpc::RpcServer::Start(
          {.name = "bench", .host = "127.0.0.1", .port = 0, .metrics_port = -1}, {s}, metrics);
      if (!server.ok())
        return cli::Fail("helm-mission-bench", std::string(server.status().message()), 1);
      servers.push_back(std::move(*server));
    }
    auto channel = [&](int i) {
      return grpc::CreateChannel(servers[i]->address(), grpc::InsecureChannelCredentials());
    };
    auto sim = GrpcSimulation(channel(0), 10000);
    auto map = GrpcMapping(channel(1), 10000);
    auto graph = GrpcGraph(channel(2), 10000);
    MissionManager manager({sim.get(), map.get(), graph.get()});
    remote = RunMissions(manager, static_cast<int>(n), seed, planner);
  }
  int steps = 0;
  bool same = true;
  for (size_t i = 0; i < local.distances.size(); ++i) {
    steps += local.steps[i];
    same = same && local.distances[i] == remote.distances[i] && local.steps[i] == remote.steps[i];
  }
  std::cout << absl::StrFormat(
      "%lld missions (%s, dungeon seeds %lld..%lld), %d decisions in all\n"
      "  in-process ports : %8.3f s  (%.2f ms per decision)\n"
      "  gRPC on loopback : %8.3f s  (%.2f ms per decision)\n"
      "  ratio gRPC / in-process: %.2fx\n"
      "  trajectories identical: %s\n",
      n, planner, seed, seed + n - 1, steps, local.wall_s, 1000 * local.wall_s / steps,
      remote.wall_s, 1000 * remote.wall_s / steps, remote.wall_s / local.wall_s,
      same ? "yes" : "NO");
  return same ? 0 : 1;
}
