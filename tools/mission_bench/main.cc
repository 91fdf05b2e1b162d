// helm-mission-bench: the cost of the microservice split. Runs the same missions through the
// mission manager twice — with in-process ports, and over gRPC to simulation/mapping/graph
// servers on loopback — and prints the wall times, their ratio, and whether the trajectories match.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_split.h"
#include "common/rpc/server.h"
#include "services/graph/graph_service.h"
#include "services/mapping/mapping_service.h"
#include "services/mission/grpc_ports.h"
#include "services/mission/mission_manager.h"
#include "services/simulation/simulation_service.h"
#include "spdlog/sinks/stdout_color_sinks.h"
#include "spdlog/spdlog.h"
#include "tools/cli_flags.h"

namespace {

constexpr char kUsage[] = R"(helm-mission-bench — in-process vs gRPC mission wall time

Usage: helm-mission-bench [--generate N] [--seed S] [--maps DIR] [--planner LIST]
                          [--motion jump|continuous] [--backend grid|octomap] [--repeat R]
  --generate N   N missions per planner, 1..1000 (default 5): procedural dungeons with seeds
                 S..S+N-1, or with --maps the DARE maps DIR/S.png .. DIR/(S+N-1).png
  --seed S       first seed / map number (default 1)
  --maps DIR     run on DARE maps instead of generated dungeons
  --planner LIST comma-separated, each once: nearest, greedy, tare_local, optimal (default
                 tare_local)
  --motion M     jump (the protocol's, default) or continuous
  --backend B    mapping backend: grid (default) or octomap
  --repeat R     rounds per planner, 1..100, in-process and gRPC alternating (default 3); the
                 table shows medians and the range of the ratio

Each option at most once; a value may not be empty or start with "--". Exit status: 0 when every
row had identical trajectories both ways, 1 when one did not or a mission failed to run, 2 for
bad arguments (also a --maps map that does not exist).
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

int Fail(const std::string& msg, int code = 2) {
  return helm::cli::Fail("helm-mission-bench", msg, code);
}

// The missions of one round; the first that cannot run ends the bench (nothing to compare).
absl::StatusOr<Run> RunMissions(helm::MissionManager& manager, const Workload& w,
                                const std::string& planner) {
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
    if (!id.ok()) {
      return absl::Status(id.status().code(),
                          absl::StrFormat("%s mission %d could not start: %s", planner, i + 1,
                                          id.status().message()));
    }
    if (!manager.WaitUntilEnded(*id, 600000)) {
      return absl::DeadlineExceededError(
          absl::StrFormat("%s mission %s did not end within 600 s", planner, *id));
    }
    absl::StatusOr<helm::MissionSnapshot> s = manager.Get(*id);
    if (!s.ok()) return s.status();
    // A mission that could not run (a map that does not load, a service error) has nothing to
    // compare; one that met the move cap still has its distance.
    if (s->state != helm::MissionState::kSucceeded &&
        (s->step == 0 || s->message.find("move cap") == std::string::npos)) {
      return absl::AbortedError(absl::StrFormat("%s mission %s on %s ended %s: %s", planner, *id,
                                                s->world, helm::MissionStateName(s->state),
                                                s->message));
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
  std::vector<std::string> given;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (const std::string why = cli::ArgumentProblem(
            a, i + 1 < argc ? argv[i + 1] : nullptr,
            {"--planner", "--maps", "--motion", "--backend", "--generate", "--seed", "--repeat"});
        !why.empty()) {
      return Fail(why);
    }
    // The second one would silently win.
    if (std::find(given.begin(), given.end(), a) != given.end()) {
      return Fail("option " + a + " given twice");
    }
    given.push_back(a);
    const std::string v = argv[++i];
    if (a == "--planner") {
      planners = absl::StrSplit(v, ',', absl::SkipEmpty());
      for (size_t p = 0; p < planners.size(); ++p) {
        if (planners[p] != "nearest" && planners[p] != "greedy" && planners[p] != "tare_local" &&
            planners[p] != "optimal") {
          return Fail("--planner: unknown planner '" + planners[p] +
                      "' (nearest, greedy, tare_local, optimal)");
        }
        if (std::find(planners.begin(), planners.begin() + p, planners[p]) !=
            planners.begin() + p) {
          return Fail("planner '" + planners[p] + "' named twice in --planner");
        }
      }
      if (planners.empty()) return Fail("--planner needs at least one name");
    } else if (a == "--maps") {
      w.maps_dir = v;
    } else if (a == "--motion") {
      if (v != "jump" && v != "continuous") {
        return Fail("option --motion expects jump or continuous, got '" + v + "'");
      }
      w.motion = v == "jump" ? MotionMode::kGraphJump : MotionMode::kContinuous;
    } else if (a == "--backend") {
      if (v != "grid" && v != "octomap") {
        return Fail("option --backend expects grid or octomap, got '" + v + "'");
      }
      w.backend = v;
    } else {
      // --generate, --seed, --repeat.
      const long long lo = a == "--seed" ? 0 : 1;
      const long long hi = a == "--seed" ? (1LL << 62) : a == "--generate" ? 1000 : 100;
      long long* out = a == "--seed" ? &w.seed : a == "--generate" ? &n : &repeat_flag;
      if (!cli::ParseInt(v, lo, hi, out)) {
        return Fail("option " + a + " expects an integer in [" + std::to_string(lo) + ", " +
                    std::to_string(hi) + "], got '" + v + "'");
      }
    }
  }
  w.n = static_cast<int>(n);
  const int repeat = static_cast<int>(repeat_flag);
  if (!w.maps_dir.empty()) {
    for (int i = 0; i < w.n; ++i) {
      const std::string path = w.maps_dir + "/" + std::to_string(w.seed + i) + ".png";
      if (!std::filesystem::exists(path)) return Fail("--maps: no map " + path);
    }
  }
  // The log on stderr: stdout is the table.
  spdlog::set_default_logger(spdlog::stderr_color_mt("helm-mission-bench"));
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
    if (!server.ok()) return Fail(std::string(server.status().message()), 1);
    servers.push_back(std::move(*server));
  }
  auto channel = [&](int i) {
    return grpc::CreateChannel(servers[i]->address(), grpc::InsecureChannelCredentials());
  };
  auto sim_remote = GrpcSimulation(channel(0), 10000);
  auto map_remote = GrpcMapping(channel(1), 10000);
  auto graph_remote = GrpcGraph(channel(2), 10000);
  MissionManager remote_manager({sim_remote.get(), map_remote.get(), graph_remote.get()});

  bool all_same = true;
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
  };
  // The rows are printed once all have run: a mission that fails stops the bench with its
  // message alone, not below a half-printed table.
  std::vector<std::string> rows;
  for (const std::string& planner : planners) {
    // Rounds alternate in-process and gRPC so that a slow spell of the machine hits both.
    std::vector<double> local_s, remote_s, ratios;
    int steps = 0;
    bool same = true;
    for (int round = 0; round < repeat; ++round) {
      const absl::StatusOr<Run> local = RunMissions(local_manager, w, planner);
      if (!local.ok()) return Fail("in-process: " + std::string(local.status().message()), 1);
      const absl::StatusOr<Run> remote = RunMissions(remote_manager, w, planner);
      if (!remote.ok()) return Fail("gRPC: " + std::string(remote.status().message()), 1);
      steps = 0;
      for (size_t i = 0; i < local->distances.size(); ++i) {
        steps += local->steps[i];
        same = same && local->distances[i] == remote->distances[i] &&
               local->steps[i] == remote->steps[i];
      }
      local_s.push_back(local->wall_s);
      remote_s.push_back(remote->wall_s);
      ratios.push_back(remote->wall_s / local->wall_s);
    }
    all_same = all_same && same;
    const double local_ms = 1000 * median(local_s) / std::max(steps, 1);
    const double remote_ms = 1000 * median(remote_s) / std::max(steps, 1);
    rows.push_back(
        absl::StrFormat("%-11s %9d %14.3f %14.3f %16.0f %6.2fx  %5.2f-%.2fx %s\n", planner, steps,
                        local_ms, remote_ms, 1000 * (remote_ms - local_ms), median(ratios),
                        *std::min_element(ratios.begin(), ratios.end()),
                        *std::max_element(ratios.begin(), ratios.end()), same ? "yes" : "NO"));
  }
  std::cout << absl::StrFormat(
      "%d missions per planner on %s %lld..%lld, %s motion, %s mapping; simulation, mapping and "
      "graph servers on loopback\n\n",
      w.n, w.maps_dir.empty() ? "dungeon seeds" : "maps " + w.maps_dir + "/", w.seed,
      w.seed + w.n - 1, w.motion == MotionMode::kGraphJump ? "jump" : "continuous", w.backend);
  std::cout << absl::StrFormat("%-11s %9s %14s %14s %16s %7s  %10s %s\n", "planner", "decisions",
                               "in-process ms", "gRPC ms", "gRPC cost us", "ratio", "range",
                               "same");
  for (const std::string& row : rows) std::cout << row;
  std::cout << absl::StrFormat(
      "\nms columns: wall time per decision (whole missions, start to end, divided by the "
      "decisions), median of %d rounds; gRPC cost: the difference, per decision; ratio: median "
      "and range of the rounds' gRPC / in-process; same: identical trajectories both ways\n",
      repeat);
  return all_same ? 0 : 1;
}
