// helm-mission-bench: the cost of the microservice split. Runs the same missions through the
// mission manager twice — with in-process ports, and over gRPC to simulation/mapping/graph
// servers on loopback — and prints the wall times, their ratio, and whether the trajectories match.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>

#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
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

Usage: helm-mission-bench [--generate N] [--seed S] [--maps DIR] [--planner LIST]
                          [--motion jump|continuous] [--backend grid|octomap] [--repeat R]
  --generate N   N missions per planner (default 5): procedural dungeons with seeds S..S+N-1,
                 or with --maps the DARE maps DIR/S.png .. DIR/(S+N-1).png
  --seed S       first seed / map number (default 1)
  --maps DIR     run on DARE maps instead of generated dungeons
  --planner LIST comma-separated: nearest, greedy, tare_local, optimal (default tare_local)
  --motion M     jump (the protocol's, default) or continuous
  --backend B    mapping backend: grid (default) or octomap
  --repeat R     rounds per planner, in-process and gRPC alternating (default 3); the table
                 shows medians and the range of the ratio
)";

struct Run {
  double wall_s = 0;
  std::vector<double> distances;
  std::vector<int> steps;
};

struct Workload {
  int n = 5;
  long long seed = 1;
  std::string maps_dir;
  helm::MotionMode motion = helm::MotionMode::kGraphJump;
  std::string backend = "grid";
};

Run RunMissions(helm::MissionManager& manager, const Workload& w, const std::string& planner) {
  Run run;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < w.n; ++i) {
    helm::MissionSpec spec;
    if (w.maps_dir.empty()) {
      spec.world.seed = w.seed + i;
    } else {
      spec.world.map_path = w.maps_dir + "/" + std::to_string(w.seed + i) + ".png";
    }
    spec.planner = planner;
    spec.motion = w.motion;
    spec.mapping_backend = w.backend;
    absl::StatusOr<std::string> id = manager.Start(spec);
    if (!id.ok() || !manager.WaitUntilEnded(*id, 600000)) {
      std::cerr << "mission failed to run: " << (id.ok() ? "timeout" : id.status().ToString())
                << "\n";
      std::exit(1);
    }
    absl::StatusOr<helm::MissionSnapshot> s = manager.Get(*id);
    // A mission that could not run (a map that does not load, a service error) has nothing to
    // compare; one that met the move cap still has its distance.
    if (s->state != helm::MissionState::kSucceeded &&
        (s->step == 0 || s->message.find("move cap") == std::string::npos)) {
      std::cerr << "mission " << *id << " on " << s->world << " ended "
                << helm::MissionStateName(s->state) << ": " << s->message << "\n";
      std::exit(1);
    }
    run.distances.push_back(s->travel_distance);
    run.steps.push_back(s->step);
  }
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace helm;
  Workload w;
  long long n = 5, repeat_flag = 3;
  std::vector<std::string> planners = {"tare_local"};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (const std::string why = cli::ArgumentProblem(
            a, i + 1 < argc,
            {"--planner", "--maps", "--motion", "--backend", "--generate", "--seed", "--repeat"});
        !why.empty()) {
      return cli::Fail("helm-mission-bench", why);
    }
    const std::string v = argv[++i];
    if (a == "--planner") {
      planners = absl::StrSplit(v, ',', absl::SkipEmpty());
      for (const std::string& p : planners) {
        if (p != "nearest" && p != "greedy" && p != "tare_local" && p != "optimal") {
          return cli::Fail("helm-mission-bench", "--planner: unknown planner '" + p +
                                                     "' (nearest, greedy, tare_local, optimal)");
        }
      }
      if (planners.empty()) return cli::Fail("helm-mission-bench", "--planner: empty list");
    } else if (a == "--maps") {
      w.maps_dir = v;
    } else if (a == "--motion" && (v == "jump" || v == "continuous")) {
      w.motion = v == "jump" ? MotionMode::kGraphJump : MotionMode::kContinuous;
    } else if (a == "--backend" && (v == "grid" || v == "octomap")) {
      w.backend = v;
    } else if ((a == "--generate" && cli::ParseInt(v, 1, 1000, &n)) ||
               (a == "--seed" && cli::ParseInt(v, 0, 1LL << 62, &w.seed)) ||
               (a == "--repeat" && cli::ParseInt(v, 1, 100, &repeat_flag))) {
    } else {
      return cli::Fail("helm-mission-bench", "bad option or value: " + a + " " + v);
    }
  }
  w.n = static_cast<int>(n);
  const int repeat = static_cast<int>(repeat_flag);
  if (!w.maps_dir.empty()) {
    for (int i = 0; i < w.n; ++i) {
      const std::string path = w.maps_dir + "/" + std::to_string(w.seed + i) + ".png";
      if (!std::filesystem::exists(path)) {
        return cli::Fail("helm-mission-bench", "--maps: no map " + path);
      }
    }
  }
  spdlog::set_level(spdlog::level::warn);

  SimulationCore sim_core;
  MappingCore map_core;
  GraphCore graph_core;
  auto sim_local = InProcessSimulation(&sim_core);
  auto map_local = InProcessMapping(&map_core);
  auto graph_local = InProcessGraph(&graph_core);
  MissionManager local_manager({sim_local.get(), map_local.get(), graph_local.get()});

  SimulationService sim_service(&sim_core);
  MappingService map_service(&map_core);
  GraphService graph_service(&graph_core);
  auto metrics = std::make_shared<rpc::Metrics>("bench");
  std::vector<std::unique_ptr<rpc::RpcServer>> servers;
  for (grpc::Service* s : std::vector<grpc::Service*>{&sim_service, &map_service, &graph_service}) {
    absl::StatusOr<std::unique_ptr<rpc::RpcServer>> server = rpc::RpcServer::Start(
        {.name = "bench", .host = "127.0.0.1", .port = 0, .metrics_port = -1}, {s}, metrics);
    if (!server.ok()) {
      return cli::Fail("helm-mission-bench", std::string(server.status().message()), 1);
    }
    servers.push_back(std::move(*server));
  }
  auto channel = [&](int i) {
    return grpc::CreateChannel(servers[i]->address(), grpc::InsecureChannelCredentials());
  };
  auto sim_remote = GrpcSimulation(channel(0), 10000);
  auto map_remote = GrpcMapping(channel(1), 10000);
  auto graph_remote = GrpcGraph(channel(2), 10000);
  MissionManager remote_manager({sim_remote.get(), map_remote.get(), graph_remote.get()});

  std::cout << absl::StrFormat(
      "%d missions per planner on %s %lld..%lld, %s motion, %s mapping; simulation, mapping and "
      "graph servers on loopback\n\n",
      w.n, w.maps_dir.empty() ? "dungeon seeds" : "maps " + w.maps_dir + "/", w.seed,
      w.seed + w.n - 1, w.motion == MotionMode::kGraphJump ? "jump" : "continuous", w.backend);
  std::cout << absl::StrFormat("%-11s %9s %14s %14s %16s %7s  %10s %s\n", "planner", "decisions",
                               "in-process ms", "gRPC ms", "gRPC cost us", "ratio", "range",
                               "same");
  bool all_same = true;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
  };
  for (const std::string& planner : planners) {
    // Rounds alternate in-process and gRPC so that a slow spell of the machine hits both.
    std::vector<double> local_s, remote_s, ratios;
    int steps = 0;
    bool same = true;
    for (int round = 0; round < repeat; ++round) {
      const Run local = RunMissions(local_manager, w, planner);
      const Run remote = RunMissions(remote_manager, w, planner);
      steps = 0;
      for (size_t i = 0; i < local.distances.size(); ++i) {
        steps += local.steps[i];
        same =
            same && local.distances[i] == remote.distances[i] && local.steps[i] == remote.steps[i];
      }
      local_s.push_back(local.wall_s);
      remote_s.push_back(remote.wall_s);
      ratios.push_back(remote.wall_s / local.wall_s);
    }
    all_same = all_same && same;
    const double local_ms = 1000 * median(local_s) / std::max(steps, 1);
    const double remote_ms = 1000 * median(remote_s) / std::max(steps, 1);
    std::cout << absl::StrFormat("%-11s %9d %14.3f %14.3f %16.0f %6.2fx  %5.2f-%.2fx %s\n", planner,
                                 steps, local_ms, remote_ms, 1000 * (remote_ms - local_ms),
                                 median(ratios), *std::min_element(ratios.begin(), ratios.end()),
                                 *std::max_element(ratios.begin(), ratios.end()),
                                 same ? "yes" : "NO");
  }
  std::cout << absl::StrFormat(
      "\nms columns: wall time per decision (whole missions, start to end, divided by the "
      "decisions), median of %d rounds; gRPC cost: the difference, per decision; ratio: median "
      "and range of the rounds' gRPC / in-process; same: identical trajectories both ways\n",
      repeat);
  return all_same ? 0 : 1;
}
