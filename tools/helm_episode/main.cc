// helm-episode: runs one exploration episode in-process and shows it as it goes — one line per
// decision (or every Nth), the final figures, and a picture. See `helm-episode --help`.
#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "services/mission/episode.h"
#include "services/mission/episode_render.h"
#include "services/simulation/world.h"
#include "tools/cli_flags.h"

namespace {

constexpr char kUsage[] = R"(helm-episode — one exploration episode, step by step

Usage: helm-episode [--map FILE.png | --generate SEED] [--planner NAME] [--seed S]
                    [--max-moves M] [--every N] [--render FILE.png] [--preference TEXT]

  --map FILE.png   a DARE-format map
  --generate SEED  a procedural dungeon with this seed (without --map or --generate: seed 1)
  --planner NAME   nearest, greedy, tare_local, optimal or compiled (default tare_local)
  --seed S         planner seed for the randomised planners (default 1)
  --max-moves M    move cap (default 512)
  --every N        print every Nth step (default 10; 1 = every decision)
  --render FILE    write the episode picture (belief, trajectory, nodes; +y up)
  --preference T   the person's preference for the compiled planner, e.g. "explore the
                   bottom-left corner first" (an unusable text is an error)

Each option at most once; a value may not be empty or start with "--".

Exit status: 0 when the coverage test was reached; 3 when the episode ended without it (the move
cap, or the utility test first; said on stderr); 1 when the map could not be loaded, the episode
failed or the picture could not be written; 2 for bad arguments (also a --render file that cannot
be created, checked before the episode runs).
)";

int Fail(const std::string& msg, int code = 2) {
  return helm::cli::Fail("helm-episode", msg, code);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace helm;
  std::string map_file, planner_name = "tare_local", render, preference;
  long long generate = 1, seed = 1, max_moves = kDefaultMoveCap, every = 10;
  bool generate_given = false;
  std::vector<std::string> given;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    }
    if (const std::string why =
            helm::cli::ArgumentProblem(a, i + 1 < argc ? argv[i + 1] : nullptr,
                                       {"--map", "--planner", "--render", "--preference",
                                        "--generate", "--seed", "--max-moves", "--every"});
        !why.empty()) {
      return Fail(why);
    }
    // The second one would silently win.
    if (std::find(given.begin(), given.end(), a) != given.end()) {
      return Fail("option " + a + " given twice");
    }
    given.push_back(a);
    const std::string v = argv[++i];
    if (a == "--map" || a == "--generate") {
      if (a == "--map" ? generate_given : !map_file.empty()) {
        return Fail("give --map FILE or --generate SEED, not both");
      }
      generate_given = generate_given || a == "--generate";
    }
    if (a == "--map") {
      map_file = v;
    } else if (a == "--planner") {
      planner_name = v;
    } else if (a == "--render") {
      render = v;
    } else if (a == "--preference") {
      preference = v;
    } else if (a == "--generate" || a == "--seed") {
      if (!helm::cli::ParseInt(v, 0, 1LL << 62, a == "--seed" ? &seed : &generate)) {
        return Fail("option " + a + " expects a non-negative integer, got '" + v + "'");
      }
    } else if (a == "--max-moves" || a == "--every") {
      if (!helm::cli::ParseInt(v, 1, 100000, a == "--every" ? &every : &max_moves)) {
        return Fail("option " + a + " expects an integer in [1, 100000], got '" + v + "'");
      }
    } else {
      return Fail("unknown option '" + a + "' (see --help)");
    }
  }
  // The arguments first (exit 2), then the map (exit 1); the picture's path before the episode.
  std::shared_ptr<const StructuredPreference> compiled;
  if (!preference.empty()) {
    if (planner_name != "compiled") {
      return Fail("--preference steers the compiled planner only (got --planner " + planner_name +
                  ")");
    }
    absl::StatusOr<StructuredPreference> p = CompilePreference(preference);
    if (!p.ok()) return Fail("--preference: " + std::string(p.status().message()));
    std::cout << "preference understood as: " << p->Understood() << "\n";
    compiled = std::make_shared<const StructuredPreference>(std::move(*p));
  }
  absl::StatusOr<std::unique_ptr<PlannerInterface>> planner =
      CreatePlanner(planner_name, {.seed = static_cast<uint64_t>(seed), .preference = compiled});
  if (!planner.ok()) return Fail(std::string(planner.status().message()));
  if (!render.empty()) {
    if (const std::string why = helm::cli::OutputFileProblem("--render", render); !why.empty()) {
      return Fail(why);
    }
  }
  absl::StatusOr<World> world = map_file.empty() ? GenerateWorld(generate) : LoadDareMap(map_file);
  if (!world.ok()) return Fail(std::string(world.status().message()), 1);

  std::cout << absl::StrFormat("world %s: %d free cells (%.0f m²), start at (0, 0); planner %s\n",
                               world->name, world->free_cells,
                               world->free_cells * kCellSize * kCellSize, planner_name);
  EpisodeOptions options;
  options.max_moves = static_cast<int>(max_moves);
  options.keep_final_snapshot = !render.empty();
  absl::StatusOr<EpisodeResult> result = RunEpisode(*world, **planner, options, seed);
  if (!result.ok()) return Fail(std::string(result.status().message()), 1);

  std::cout << " step        pose      travel  explored  nodes  Σutility  decision  reason\n";
  for (const StepRecord& r : result->steps) {
    const StepState& s = r.state;
    const bool last = &r == &result->steps.back();
    if (s.step % every != 0 && !last) continue;
    std::cout << absl::StrFormat("%5d  (%5.1f,%6.1f)  %8.1f m  %6.1f %%  %5d  %8d  %6.2f ms  %s\n",
                                 s.step, s.pose.x, s.pose.y, s.travel_distance,
                                 100 * s.explored_ratio, s.totals.nodes, s.totals.utility_sum,
                                 r.decision_ms, r.reason);
  }
  const EpisodeResult& e = *result;
  std::cout << "\n";
  if (e.coverage_done) {
    std::cout << absl::StrFormat("coverage test (≤ %d free cells unknown): %.2f m after %d moves\n",
                                 kCoverageDoneRemaining, e.coverage_done->distance,
                                 e.coverage_done->moves);
  } else {
    std::cout << "coverage test: not reached\n";
  }
  if (e.utility_done) {
    std::cout << absl::StrFormat("utility test (Σu = 0): %.2f m after %d moves\n",
                                 e.utility_done->distance, e.utility_done->moves);
  } else {
    std::cout << "utility test: not reached\n";
  }
  std::cout << absl::StrFormat(
      "stopped after %d moves, %.2f m, %.2f %% explored, %d free cells "
      "unknown%s\n",
      e.moves, e.distance, 100 * e.final_explored_ratio, e.final_remaining,
      e.hit_move_cap ? " (move cap)" : "");
  if (!render.empty()) {
    EpisodeRenderInput in;
    in.belief = &*e.final_belief;
    in.trajectory = e.trajectory;
    in.nodes = e.final_nodes;
    in.title =
        absl::StrFormat("%s  %s  %.1f m  %d moves", e.map, planner_name, e.distance, e.moves);
    if (absl::Status s = WriteRgbPng(render, RenderEpisode(in)); !s.ok()) {
      return Fail(std::string(s.message()), 1);
    }
    std::cout << "picture: " << render << "\n";
  }
  if (!e.coverage_done) {
    // Exit 3 is not an error of the tool, but a script should not have to parse stdout for it.
    return Fail(e.hit_move_cap
                    ? absl::StrFormat("coverage test not reached within --max-moves %d (%d free "
                                      "cells still unknown)",
                                      max_moves, e.final_remaining)
                    : absl::StrFormat("coverage test not reached: the episode ended after %d moves "
                                      "(utility test) with %d free cells still unknown",
                                      e.moves, e.final_remaining),
                3);
  }
  return 0;
}
